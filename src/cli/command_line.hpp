// From the words after a command's name to its settings: the command's own
// flags (--out, --help, ...), an optional study file, and --section.key=value
// options. Nothing else reads argv; the study file is read, and every value
// applied, by config::Settings::Load.
#pragma once

#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "config/settings.hpp"

namespace tra::cli {

/// A parsed command line: its settings (the study file and the --key=value
/// options, applied by Load) and the command's own flags.
class Invocation : public config::Settings {
 public:
  boost::program_options::variables_map flags;  ///< the command's own flags

  bool Has(const std::string& flag) const { return flags.count(flag) > 0; }
  /// A flag's value (flags declared with a std::string value).
  std::string Flag(const std::string& flag) const;
  bool Switch(const std::string& flag) const;
};

/// Parses `args`: the flags of `flags`, --KEY=VALUE / --KEY VALUE for every
/// key of `groups` (each at most once), and one positional study file (when
/// `allow_study`). The study file is not read yet (Invocation::Load).
/// @throws UsageError for an unknown option, a missing value, two study files.
Invocation ParseArgs(const std::vector<std::string>& args, const boost::program_options::options_description& flags,
                     const std::vector<config::Group*>& groups, bool allow_study = true);

/// ParseArgs without flags of a command: a study file and --KEY=VALUE options
/// alone (the Python module's functions).
Invocation ParseSettings(const std::vector<std::string>& args, const std::vector<config::Group*>& groups);

}  // namespace tra::cli
