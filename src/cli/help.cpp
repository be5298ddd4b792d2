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

}  // namespace tra::cli
