// From settings to option structs: the values of a study file and of the
// command line, each applied to the struct whose table declares it, file
// first, then the command line; and where every value came from, for
// messages. The words of the command line are read into settings by
// cli/command_line.hpp; a study file alone is read by Settings::Load with
// no command line.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "base/errors.hpp"
#include "config/ini.hpp"
#include "config/option.hpp"

namespace tra::config {

/// The longest value an option takes (a longer one is refused without being echoed).
constexpr std::size_t kMaxValueChars = 4096;

/// One value given for an option, and where it came from.
struct Setting {
  std::string key;
  std::string value;
  std::string source;             ///< "FILE:LINE" or "--key"
  int line = 0;                   ///< line in the study file; 0 on the command line
  std::vector<std::string> note;  ///< the comment lines above it in the study file
  bool from_file() const { return line > 0; }
};

/// The options one part of a command takes: a table bound to its struct, or a
/// section whose keys are kept as they are ([uncertain]).
class Group {
 public:
  virtual ~Group() = default;
  /// Every key it takes (each is registered as --key on the command line).
  virtual std::vector<std::string> Keys() const = 0;
  virtual bool Takes(const std::string& key) const = 0;
  /// @throws std::invalid_argument naming the option and the rule.
  virtual void Apply(const Setting& setting) = 0;
  /// Whether the key names files: relative ones in a study file are relative to its folder.
  virtual PathKind PathOf(const std::string& /*key*/) const { return PathKind::kNone; }
};

/// The options of `table`, set on `target`.
template <class T>
class TableGroup : public Group {
 public:
  TableGroup(const OptionTable<T>& table, T& target) : table_(table), target_(target) {}
  std::vector<std::string> Keys() const override {
    std::vector<std::string> keys;
    for (const auto& o : table_.options()) keys.push_back(o.name);
    return keys;
  }
  bool Takes(const std::string& key) const override { return table_.Find(key) != nullptr; }
  void Apply(const Setting& s) override { table_.Set(target_, s.key, s.value); }
  PathKind PathOf(const std::string& key) const override {
    const Option<T>* o = table_.Find(key);
    return o ? o->path : PathKind::kNone;
  }

 private:
  const OptionTable<T>& table_;
  T& target_;
};

/// Keys `prefix` + one of `names`, kept as given: a later setting of a key
/// replaces the earlier one in place (value and source; the note stays).
class RawGroup : public Group {
 public:
  RawGroup(std::string prefix, std::vector<std::string> names) : prefix_(std::move(prefix)), names_(std::move(names)) {}
  std::vector<std::string> Keys() const override;
  bool Takes(const std::string& key) const override;
  void Apply(const Setting& s) override;
  const std::vector<Setting>& settings() const { return settings_; }
  const std::string& prefix() const { return prefix_; }

 private:
  std::string prefix_;
  std::vector<std::string> names_;
  std::vector<Setting> settings_;
};

/// The settings of one command: an optional study file and the command
/// line's --key=value settings, then (Load) both applied to their groups.
class Settings {
 public:
  std::string study_file;             ///< "" for none
  std::vector<Setting> command_line;  ///< --key=value settings, in order
  std::optional<IniFile> ini;         ///< the study file as read by Load

  /// Reads study_file (if any) and applies its settings, then the command
  /// line's, each to the group that takes it.
  /// @throws UsageError "FILE:LINE: unknown key 'K'", "FILE:LINE: RULE" or "--RULE".
  void Load(const std::vector<Group*>& groups);

  /// Where `key` got its value ("FILE:LINE" or "--key"); "" if it kept its default.
  std::string SourceOf(const std::string& key) const;
  /// The setting that gave `key` its value, or null.
  const Setting* Find(const std::string& key) const;

  /// Runs a validation (`fn`, e.g. [&] { params.Validate(); }) and turns a
  /// rule it finds broken into a UsageError, prefixed with "FILE:LINE: " when
  /// the option's value came from the study file.
  template <class Fn>
  void Check(Fn&& fn) const {
    try {
      fn();
    } catch (const InvalidOption& e) {
      const Setting* s = Find(e.option());
      throw UsageError((s && s->from_file() ? s->source + ": " : std::string()) + e.what());
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }

 private:
  void Apply(const std::vector<Group*>& groups, const Setting& setting, bool from_file);
  std::map<std::string, Setting> given_;
};

/// The group of `groups` that takes `key`, or null.
Group* Owner(const std::vector<Group*>& groups, const std::string& key);

}  // namespace tra::config
