#include "config/command_line.hpp"

#include <algorithm>
#include <filesystem>

#include "base/errors.hpp"
#include "base/text.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace tra::config {
namespace {

// A relative file name (or each of a list of them) from a study file, taken
// relative to the study file's folder.
std::string BesideStudy(const std::string& study_file, const std::string& value, PathKind kind) {
  const fs::path dir = fs::path(study_file).parent_path();
  if (dir.empty()) return value;
  std::vector<std::string> items = kind == PathKind::kFile ? std::vector<std::string>{value} : SplitList(value);
  for (auto& item : items)
    if (!item.empty() && item.front() != '/') item = (dir / item).string();
  return Join(items);
}

Group* Owner(const std::vector<Group*>& groups, const std::string& key) {
  for (Group* g : groups)
    if (g->Takes(key)) return g;
  return nullptr;
}

// An option Boost does not know: a key of an open-ended group given as
// --key=value (e.g. --uncertain.OPTION=DIST for an OPTION to be checked
// later), or an error naming it and the known options that start alike.
void CheckUnregistered(const po::option& opt, const std::vector<Group*>& groups, const po::options_description& keys) {
  const std::string token = opt.original_tokens.empty() ? opt.string_key : opt.original_tokens.front();
  if (token.rfind("--", 0) != 0 || opt.string_key.empty())
    throw UsageError("unrecognised option '" + token + "'");
  if (Owner(groups, opt.string_key)) {
    if (opt.value.empty()) throw UsageError("--" + opt.string_key + " needs a value (--" + opt.string_key + "=VALUE)");
    return;
  }
  std::string message = "unrecognised option '--" + opt.string_key + "'";
  const size_t dot = opt.string_key.rfind('.');
  if (dot != std::string::npos) {
    const std::string prefix = opt.string_key.substr(0, dot + 1);
    std::vector<std::string> alike;
    for (const auto& d : keys.options())
      if (d->long_name().rfind(prefix, 0) == 0) alike.push_back(d->long_name());
    if (!alike.empty() && alike.size() <= 16) message += " (options of " + prefix + "*: " + Join(alike) + ")";
  }
  throw UsageError(message);
}

}  // namespace

std::vector<std::string> RawGroup::Keys() const {
  std::vector<std::string> keys;
  for (const auto& n : names_) keys.push_back(prefix_ + n);
  return keys;
}

bool RawGroup::Takes(const std::string& key) const { return key.size() > prefix_.size() && key.rfind(prefix_, 0) == 0; }

void RawGroup::Apply(const Setting& s) {
  for (Setting& old : settings_) {
    if (old.key != s.key) continue;
    old.value = s.value;
    old.source = s.source;
    old.line = s.line;
    return;
  }
  settings_.push_back(s);
}

const Setting* Invocation::Find(const std::string& key) const {
  const auto it = given_.find(key);
  return it == given_.end() ? nullptr : &it->second;
}

std::string Invocation::SourceOf(const std::string& key) const {
  const Setting* s = Find(key);
  return s ? s->source : std::string();
}

std::string Invocation::Flag(const std::string& flag) const {
  return flags.count(flag) ? flags[flag].as<std::string>() : std::string();
}

bool Invocation::Switch(const std::string& flag) const { return flags.count(flag) && flags[flag].as<bool>(); }

void Invocation::Apply(const std::vector<Group*>& groups, const Setting& setting, bool from_file) {
  Group* owner = Owner(groups, setting.key);
  if (!owner) throw UsageError(setting.source + ": unknown key '" + Excerpt(setting.key) + "'");
  if (setting.value.size() > kMaxValueChars)
    throw UsageError((from_file ? setting.source + ": " : std::string("--")) + setting.key + " must be at most " +
                     std::to_string(kMaxValueChars) + " characters long, is " + std::to_string(setting.value.size()) +
                     " ('" + Excerpt(setting.value) + "')");
  try {
    owner->Apply(setting);
  } catch (const std::invalid_argument& e) {
    throw UsageError(from_file ? setting.source + ": " + e.what() : std::string("--") + e.what());
  }
  given_[setting.key] = setting;
}

void Invocation::Load(const std::vector<Group*>& groups) {
  if (!study_file.empty()) {
    ini = ReadIni(study_file);
    for (const IniEntry& e : ini->entries) {
      Setting s{e.key, e.value, ini->Where(e.line), e.line, e.note};
      const Group* owner = Owner(groups, e.key);
      const PathKind kind = owner ? owner->PathOf(e.key) : PathKind::kNone;
      if (kind != PathKind::kNone && !e.value.empty()) s.value = BesideStudy(study_file, e.value, kind);
      Apply(groups, s, true);
    }
  }
  for (const Setting& s : command_line) Apply(groups, s, false);
}

Invocation ParseArgs(const std::vector<std::string>& args, const po::options_description& flags,
                     const std::vector<Group*>& groups, bool allow_study) {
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
    if (opt.unregistered) CheckUnregistered(opt, groups, keys);
    if (value.rfind("--", 0) == 0 && opt.original_tokens.size() > 1)  // "--out --help", not "--out=--x"
      throw UsageError("--" + opt.string_key + " needs a value, found the option '" + Excerpt(value) +
                       "' (write --" + opt.string_key + "=VALUE for a value that starts with --)");
    if (opt.string_key == "study") {
      if (opt.position_key < 0)
        throw UsageError("unrecognised option '--study' (the study file is given without a flag)");
      inv.study_file = value;
    } else if (Owner(groups, opt.string_key)) {
      for (const Setting& s : inv.command_line)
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

std::string HelpText(const std::string& unit, const std::string& help, const std::string& choices,
                     const std::string& rule, const std::string& default_value) {
  std::string text = "[" + unit + "] " + help;
  if (!choices.empty()) text += " (" + choices + ")";
  if (!rule.empty()) text += " (" + rule + ")";
  return text + " (default: " + (default_value.empty() ? std::string("none") : default_value) + ")";
}

}  // namespace tra::config
