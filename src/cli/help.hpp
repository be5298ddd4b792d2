// The --help text of the commands' options, from the option tables: one
// line per option with its unit, help, choices, rule and default.
#pragma once

#include <string>

#include <boost/program_options.hpp>

#include "config/option.hpp"

namespace tra::cli {

/// The width --help is wrapped to: the terminal's (between 60 and 200 columns) when standard output is
/// one, else 80.
unsigned HelpWidth();

/// The help line of one option (without the name); a help text that states its own default
/// ("(default: ...)") gets no second one.
std::string HelpText(const std::string& unit, const std::string& help, const std::string& choices,
                     const std::string& rule, const std::string& default_value);

/// The options of `table` for --help: "--name X  [unit] help (choices) (rule; default: value)".
template <class T>
boost::program_options::options_description Describe(const std::string& caption, const config::OptionTable<T>& table,
                                                      const T& defaults = T{}) {
  namespace po = boost::program_options;
  po::options_description d(caption, HelpWidth(), HelpWidth() / 2);
  for (const auto& o : table.options()) {
    const std::string help =
        HelpText(o.unit, o.help, o.choices, o.rule, o.default_text.empty() ? o.get(defaults) : o.default_text);
    d.add_options()(o.name.c_str(), po::value<std::string>()->value_name("X"), help.c_str());
  }
  return d;
}

/// The short form of the requirements' grammar for --help (tra simulate,
/// tra montecarlo), ending in a blank line; the whole is docs/model.md section 12.
extern const char* const kRequirementsHelp;

/// The prefix of the help of a flag that exists for the tests (--interrupt-after): the flag is taken
/// but not shown by --help.
inline constexpr const char* kTestingFlag = "testing: ";

/// A command's own flags (`caption`: their heading) for --help: all but those whose help starts with kTestingFlag.
boost::program_options::options_description Visible(const std::string& caption,
                                                     const boost::program_options::options_description& flags);

/// The --help section of the [fit] options: the table, then the open-ended families.
boost::program_options::options_description DescribeFitOptions();

}  // namespace tra::cli
