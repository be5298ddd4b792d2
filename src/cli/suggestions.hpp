// What to say about an option a command does not know: the nearest known
// names ("did you mean --out?") or the options of the section it names.
#pragma once

#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "config/settings.hpp"

namespace tra::cli {

/// Every long option name a command takes: its own flags and its groups' keys.
std::vector<std::string> KnownNames(const boost::program_options::options_description& flags,
                                    const std::vector<config::Group*>& groups);

/// "unrecognised option '--KEY'", with the nearest names of `known` or, for a
/// key of a section, the options of that section (at most 16).
std::string Unrecognised(const std::string& key, const std::vector<std::string>& known);

}  // namespace tra::cli
