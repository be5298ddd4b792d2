#include "cli/suggestions.hpp"

#include "base/text.hpp"

namespace po = boost::program_options;

namespace tra::cli {

using config::Group;

// Every long option name a command takes: its own flags and its groups' keys (for suggestions).
std::vector<std::string> KnownNames(const po::options_description& flags, const std::vector<Group*>& groups) {
  std::vector<std::string> names;
  for (const auto& d : flags.options())
    if (!d->long_name().empty()) names.push_back(d->long_name());
  for (const Group* g : groups)
    for (const std::string& k : g->Keys()) names.push_back(k);
  return names;
}

// "unrecognised option '--KEY'", with the nearest known names ("did you mean --out?") or, for a key of
// a section, the options of that section.
std::string Unrecognised(const std::string& key, const std::vector<std::string>& known) {
  std::string message = "unrecognised option '--" + key + "'";
  // Within a section the options have, the last part is compared alone (a short name is then not
  // near everything the section's long prefix makes alike); otherwise the whole key.
  const size_t last_dot = key.rfind('.');
  const std::string section = last_dot == std::string::npos ? "" : key.substr(0, last_dot + 1);
  std::vector<std::string> in_section;
  for (const std::string& k : known)
    if (!section.empty() && k.rfind(section, 0) == 0 && k.find('.', section.size()) == std::string::npos)
      in_section.push_back(k.substr(section.size()));
  std::vector<std::string> near = in_section.empty() ? Nearest(key, known) : Nearest(key.substr(section.size()), in_section);
  if (!in_section.empty())
    for (std::string& n : near) n = section + n;
  if (!near.empty()) {
    for (std::string& n : near) n = "--" + n;
    return message + " (did you mean " + Join(near, " or ") + "?)";
  }
  const size_t dot = key.rfind('.');
  if (dot != std::string::npos) {
    const std::string prefix = key.substr(0, dot + 1);
    std::vector<std::string> alike;
    for (const std::string& k : known)
      if (k.rfind(prefix, 0) == 0) alike.push_back(k);
    if (!alike.empty() && alike.size() <= 16) message += " (options of " + prefix + "*: " + Join(alike) + ")";
  }
  return message;
}

}  // namespace tra::cli
