#include "cli/help.hpp"

#include "fit/options.hpp"

namespace tra::cli {

std::string HelpText(const std::string& unit, const std::string& help, const std::string& choices,
                     const std::string& rule, const std::string& default_value) {
  std::string text = "[" + unit + "] " + help;
  if (!choices.empty()) text += " (" + choices + ")";
  if (!rule.empty()) text += " (" + rule + ")";
  return text + " (default: " + (default_value.empty() ? std::string("none") : default_value) + ")";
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
