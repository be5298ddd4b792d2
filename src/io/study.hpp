// Reading a study: an optional INI file (`[section]` then `key = value`)
// and `--section.key=value` overrides on the command line, both parsed by
// Boost.Program_options against the one list of options (io/options.hpp).
#pragma once

#include <boost/program_options.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/params.hpp"

namespace tra {

/// Bad input on the command line or in a study file: exit code 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct StudyArgs {
  Params params;                                   ///< defaults, then the file, then the command line
  boost::program_options::variables_map command;   ///< the subcommand's own options
  std::string study_file;                          ///< empty when none was given
  /// Keys of the pass-through sections (e.g. "uncertain.mass.m") with values, file order.
  std::vector<std::pair<std::string, std::string>> passthrough;
};

/// Parses the arguments that follow the subcommand name.
/// @param command_options the subcommand's own options (e.g. --out, --help).
/// @param passthrough_sections INI sections whose keys are returned as they
///        are instead of being checked against the model options.
/// @throws UsageError naming the option, or the file and line, and the rule.
StudyArgs ParseStudyArgs(const std::vector<std::string>& args,
                         const boost::program_options::options_description& command_options,
                         const std::vector<std::string>& passthrough_sections = {});

/// Reads only a study file (no command line) into params, on top of `base`.
Params LoadStudyFile(const std::string& path, const Params& base = Params{});

/// The description of every model option, for --help: "--name arg  [unit] help (default: x)".
boost::program_options::options_description ModelOptionsDescription();

}  // namespace tra
