#include "config/settings.hpp"

#include <filesystem>

#include "base/errors.hpp"
#include "base/text.hpp"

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

}  // namespace

Group* Owner(const std::vector<Group*>& groups, const std::string& key) {
  for (Group* g : groups)
    if (g->Takes(key)) return g;
  return nullptr;
}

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

const Setting* Settings::Find(const std::string& key) const {
  const auto it = given_.find(key);
  return it == given_.end() ? nullptr : &it->second;
}

std::string Settings::SourceOf(const std::string& key) const {
  const Setting* s = Find(key);
  return s ? s->source : std::string();
}

void Settings::Apply(const std::vector<Group*>& groups, const Setting& setting, bool from_file) {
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

void Settings::Load(const std::vector<Group*>& groups) {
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

}  // namespace tra::config
