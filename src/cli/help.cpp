#include "cli/help.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>

#include "fit/options.hpp"

namespace tra::cli {

unsigned HelpWidth() {
  struct winsize size;
  if (::isatty(STDOUT_FILENO) && ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0)
    return std::clamp<unsigned>(size.ws_col, 60, 200);
  return 80;
}

std::string HelpText(const std::string& unit, const std::string& help, const std::string& choices,
                     const std::string& rule, const std::string& default_value) {
  std::string text = "[" + unit + "] " + help;
  if (!choices.empty()) text += " (" + choices + ")";
  if (!rule.empty()) text += " (" + rule + ")";
  if (help.find("(default:") != std::string::npos) return text;
  return text + " (default: " + (default_value.empty() ? std::string("none") : default_value) + ")";
}

boost::program_options::options_description Visible(const std::string& caption,
                                                     const boost::program_options::options_description& flags) {
  boost::program_options::options_description visible(caption);  // the width of the commands' own
  for (const auto& o : flags.options())
    if (o->description().rfind(kTestingFlag, 0) != 0) visible.add(o);
  return visible;
}

boost::program_options::options_description DescribeFitOptions() {
  boost::program_options::options_description d = Describe("Fit options (also INI keys: [fit] key = value)",
                                                           fit::FitTable());
  for (const fit::Family& f : fit::FitFamilyHelp())
    d.add_options()(f.pattern.c_str(), boost::program_options::value<std::string>()->value_name("X"),
                    HelpText(f.unit, f.help, "", "", f.default_text).c_str());
  return d;
}

const char* const kRequirementsHelp =
    "Requirements (also INI: [requirements] NAME = FORMULA; --requirements.NAME=FORMULA),\n"
    "NAME [a-z][a-z0-9_]*, each a formula of signal temporal logic over the run's grid rows:\n"
    "  track  = always[2,] abs(e_deg) < 0.5\n"
    "  settle = eventually[0,3] always[0,] abs(e_deg) < 0.1\n"
    "Operators, loosest first: implies, or, and, F until[a,b] G, and the prefixes not,\n"
    "always[a,b], eventually[a,b]; windows [a,b] or [a,] (to the end) in seconds, relative to\n"
    "the row evaluated. Atoms: SIGNAL or abs(SIGNAL) compared (< <= > >=) with a number;\n"
    "signals: the columns of trajectory.csv and e, e_deg, phi_deg, phi_ref_deg.\n"
    "Robustness rho (Donze and Maler 2010): > 0 met, < 0 violated, in the units of the\n"
    "signals compared. Grammar and semantics: docs/model.md section 12.\n\n";

}  // namespace tra::cli
