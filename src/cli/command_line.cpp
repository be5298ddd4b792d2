#include "cli/command_line.hpp"

#include "base/errors.hpp"
#include "base/text.hpp"
#include "cli/suggestions.hpp"

namespace po = boost::program_options;

namespace tra::cli {
namespace {

using config::Group;
using config::Owner;

// Refuses an unknown --KEY before anything else is read, so that a misspelt flag is named as such (and
// its value is not taken for a second study file).
void RefuseUnknownOptions(const std::vector<std::string>& args, const po::options_description& flags,
                          const std::vector<Group*>& groups) {
  const std::vector<std::string> known = KnownNames(flags, groups);
  for (const std::string& a : args) {
    if (a == "--") break;
    if (a.size() <= 2 || a.rfind("--", 0) != 0) continue;
    const std::string key = a.substr(2, a.find('=') == std::string::npos ? std::string::npos : a.find('=') - 2);
    if (key.empty() || key == "study" || flags.find_nothrow(key, false) || Owner(groups, key)) continue;
    throw UsageError(Unrecognised(key, known));
  }
}

// An option Boost does not know: a key of an open-ended group given as
// --key=value (e.g. --uncertain.OPTION=DIST for an OPTION to be checked
// later), or an error naming it and the known options that are like it.
void CheckUnregistered(const po::option& opt, const std::vector<Group*>& groups, const po::options_description& flags) {
  const std::string token = opt.original_tokens.empty() ? opt.string_key : opt.original_tokens.front();
  if (token.rfind("--", 0) != 0 || opt.string_key.empty())
    throw UsageError("unrecognised option '" + token + "'");
  if (Owner(groups, opt.string_key)) {
    if (opt.value.empty()) throw UsageError("--" + opt.string_key + " needs a value (--" + opt.string_key + "=VALUE)");
    return;
  }
  throw UsageError(Unrecognised(opt.string_key, KnownNames(flags, groups)));
}

}  // namespace

std::string Invocation::Flag(const std::string& flag) const {
  return flags.count(flag) ? flags[flag].as<std::string>() : std::string();
}

bool Invocation::Switch(const std::string& flag) const { return flags.count(flag) && flags[flag].as<bool>(); }

Invocation ParseArgs(const std::vector<std::string>& args, const po::options_description& flags,
                     const std::vector<Group*>& groups, bool allow_study) {
  RefuseUnknownOptions(args, flags, groups);
  po::options_description all;
  all.add(flags);
  po::options_description keys;
  for (const Group* g : groups)
    for (const std::string& k : g->Keys()) keys.add_options()(k.c_str(), po::value<std::string>(), "");
  all.add(keys);
  po::options_description hidden;
  hidden.add_options()("study", po::value<std::string>(), "study file");
  all.add(hidden);
  po::positional_options_description positional;
  if (allow_study) positional.add("study", 1);

  po::parsed_options parsed(&all);
  try {
    parsed = po::command_line_parser(args)
                 .options(all)
                 .positional(positional)
                 .style(po::command_line_style::unix_style & ~po::command_line_style::allow_guessing)
                 .allow_unregistered()
                 .run();
  } catch (const po::too_many_positional_options_error&) {
    throw UsageError(allow_study ? "only one study file may be given" : "this command takes no study file");
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  Invocation inv;
  po::parsed_options own(&all);
  for (const auto& opt : parsed.options) {
    const std::string value = opt.value.empty() ? "" : opt.value.front();
    if (opt.unregistered) CheckUnregistered(opt, groups, flags);
    if (value.rfind("--", 0) == 0 && opt.original_tokens.size() > 1)  // "--out --help", not "--out=--x"
      throw UsageError("--" + opt.string_key + " needs a value, found the option '" + config::Excerpt(value) +
                       "' (write --" + opt.string_key + "=VALUE for a value that starts with --)");
    if (opt.string_key == "study") {
      if (opt.position_key < 0)
        throw UsageError("unrecognised option '--study' (the study file is given without a flag)");
      inv.study_file = value;
    } else if (Owner(groups, opt.string_key)) {
      for (const config::Setting& s : inv.command_line)
        if (s.key == opt.string_key) throw UsageError("--" + opt.string_key + " is given more than once");
      inv.command_line.push_back({opt.string_key, value, "--" + opt.string_key, 0, {}});
    } else {
      own.options.push_back(opt);
    }
  }
  try {
    po::store(own, inv.flags);
    po::notify(inv.flags);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  return inv;
}

Invocation ParseSettings(const std::vector<std::string>& args, const std::vector<config::Group*>& groups) {
  return ParseArgs(args, boost::program_options::options_description(), groups);
}

}  // namespace tra::cli
