// The one way an option is declared: its dotted name, unit, help, choices,
// rule, and how it reads, writes and checks its field. Every option of every
// command (the model's, [optimize], [pareto], [mc], ...) is one entry of an
// OptionTable next to the struct it fills; --help, the study files, the
// command line, the validation messages, the INI echoes (study.ini,
// optimize.ini) and the JSON outputs all come from these entries.
//
// Adding an option is one line in its table, e.g.
//   Real<Params>("actuator.tau", "s", "first-order lag of the actuator", &Params::actuator,
//                &ActuatorParams::tau, Bounds::NonNegative()),
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/number.hpp"
#include "base/text.hpp"

namespace tra::config {

/// A rule broken by a value: the message is "NAME must RULE, is VALUE" and
/// `option()` is NAME, so that a command can say where the value came from.
class InvalidOption : public std::invalid_argument {
 public:
  InvalidOption(std::string option, const std::string& message)
      : std::invalid_argument(message), option_(std::move(option)) {}
  const std::string& option() const { return option_; }

 private:
  std::string option_;
};

/// Throws InvalidOption "NAME must RULE, is VALUE".
[[noreturn]] void Fail(const std::string& name, const std::string& rule, const std::string& value);
[[noreturn]] void Fail(const std::string& name, const std::string& rule, double value);

/// The range of a number beyond being finite: [lo, hi], either end open or absent.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Bounds Any() { return {}; }
  static Bounds Positive() { return {0, std::numeric_limits<double>::infinity(), true, false}; }
  static Bounds NonNegative() { return {0, std::numeric_limits<double>::infinity(), false, false}; }
  static Bounds AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Bounds Closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// Further bounds: Bounds::Positive().Below(1e-2) is (0, 1e-2).
  Bounds Below(double h) const { return {lo, h, lo_open, true}; }
  Bounds AtMost(double h) const { return {lo, h, lo_open, false}; }

  /// "> 0", ">= 0", "in (0, 1)", "< 0.01"; empty when any finite number goes.
  std::string Text() const;
  /// The rule `v` breaks, as "be > 0" (empty when it breaks none).
  std::string Broken(double v) const;
};

/// Whether an option names files (see Option::path).
enum class PathKind { kNone, kFile, kFileList };

/// One option of a struct T.
template <class T>
struct Option {
  std::string name;     ///< dotted, "controller.Gamma": INI [controller] Gamma = ..., --controller.Gamma=...
  std::string unit;     ///< "rad/s", "-" for none
  std::string help;
  std::string choices;  ///< "pid|aismc" for an enumeration, else empty
  std::string rule;     ///< the rule as shown by --help ("> 0"), empty for none
  std::function<void(T&, const std::string&)> set;  ///< parses; throws std::invalid_argument naming the option
  std::function<std::string(const T&)> get;         ///< text that reads back to the same value
  std::function<nlohmann::json(const T&)> json;     ///< the value in the JSON outputs
  std::function<void(const T&)> check;              ///< the rule; throws InvalidOption; may be empty
  std::function<bool(const T&)> in_ini;             ///< written by Ini()? empty: always
  std::function<bool(const T&)> in_json;            ///< written by Json()? empty: always
  std::string default_text;  ///< the default --help shows, when not the value of a default-constructed T
  /// A file name (or a list of them): relative ones given in a study file are
  /// taken relative to the study file's folder.
  PathKind path = PathKind::kNone;
};

/// The options of one struct, in the order --help and the INI echo show them.
template <class T>
class OptionTable {
 public:
  explicit OptionTable(std::vector<Option<T>> options) : options_(std::move(options)) {}

  const std::vector<Option<T>>& options() const { return options_; }

  const Option<T>* Find(const std::string& name) const {
    for (const auto& o : options_)
      if (o.name == name) return &o;
    return nullptr;
  }

  /// @throws std::invalid_argument "NAME: unknown option" or the option's parse error.
  void Set(T& target, const std::string& name, const std::string& value) const {
    const Option<T>* o = Find(name);
    if (!o) throw std::invalid_argument(name + ": unknown option");
    o->set(target, value);
  }

  /// Every option's own rule, in table order.
  /// @throws InvalidOption for the first one broken.
  void Check(const T& target) const {
    for (const auto& o : options_)
      if (o.check) o.check(target);
  }

  /// {"section": {"key": value, ...}, ...} with the section of each name
  /// (the text before the first dot; "optimize.lower.k1" gives {"optimize": {"lower.k1": ...}}).
  nlohmann::json Json(const T& target) const {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& o : options_) {
      if (o.in_json && !o.in_json(target)) continue;
      const size_t dot = o.name.find('.');
      out[o.name.substr(0, dot)][o.name.substr(dot + 1)] = o.json(target);
    }
    return out;
  }

  /// The options as INI sections ("[section]\nkey = value\n"), a blank line
  /// between sections, leaving out those whose in_ini says no, those whose
  /// name is in `skip`, and (when `only` is given) those of other sections.
  std::string Ini(const T& target, const std::vector<std::string>& skip = {}, const std::string& only = "") const {
    std::ostringstream os;
    std::string section;
    for (const auto& o : options_) {
      if (o.in_ini && !o.in_ini(target)) continue;
      bool skipped = false;
      for (const auto& s : skip) skipped = skipped || s == o.name;
      if (skipped) continue;
      const size_t dot = o.name.find('.');
      const std::string sec = o.name.substr(0, dot);
      if (!only.empty() && sec != only) continue;
      if (sec != section) {
        os << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
        section = sec;
      }
      os << o.name.substr(dot + 1) << " = " << o.get(target) << "\n";
    }
    return os.str();
  }

 private:
  std::vector<Option<T>> options_;
};

// ---- Builders: one call declares one option. `field` is a member pointer
// of T, or a pair (section member of T, field member of the section).

template <class T, class V>
using FieldRef = std::function<V&(T&)>;

template <class T, class V>
FieldRef<T, V> Field(V T::*field) {
  return [field](T& t) -> V& { return t.*field; };
}
template <class T, class S, class V>
FieldRef<T, V> Field(S T::*section, V S::*field) {
  return [section, field](T& t) -> V& { return (t.*section).*field; };
}

/// Reads a const T's field through a FieldRef.
template <class T, class V>
const V& Read(const FieldRef<T, V>& ref, const T& t) {
  return ref(const_cast<T&>(t));
}

/// An option with its name, unit, help and rule text set (the rest is the builder's).
template <class T>
Option<T> Named(std::string name, std::string unit, std::string help, std::string rule = "") {
  Option<T> o;
  o.name = std::move(name);
  o.unit = std::move(unit);
  o.help = std::move(help);
  o.rule = std::move(rule);
  return o;
}

template <class T>
Option<T> Real(std::string name, std::string unit, std::string help, FieldRef<T, double> ref,
               Bounds bounds = Bounds::Any()) {
  Option<T> o = Named<T>(name, std::move(unit), std::move(help), bounds.Text());
  o.set = [name, ref](T& t, const std::string& v) { ref(t) = ParseDouble(name, v); };
  o.get = [ref](const T& t) { return FormatDouble(Read(ref, t)); };
  o.json = [ref](const T& t) { return nlohmann::json(Read(ref, t)); };
  o.check = [name, ref, bounds](const T& t) {
    const double v = Read(ref, t);
    if (!std::isfinite(v)) Fail(name, "be a finite number", v);
    const std::string broken = bounds.Broken(v);
    if (!broken.empty()) Fail(name, broken, v);
  };
  return o;
}

/// A real that may be unset ("none").
template <class T>
Option<T> OptionalReal(std::string name, std::string unit, std::string help, FieldRef<T, std::optional<double>> ref,
                       Bounds bounds = Bounds::Any()) {
  Option<T> o =
      Named<T>(name, std::move(unit), std::move(help), bounds.Text().empty() ? "or none" : bounds.Text() + ", or none");
  o.set = [name, ref](T& t, const std::string& v) {
    if (Trim(v) == "none" || Trim(v).empty())
      ref(t).reset();
    else
      ref(t) = ParseDouble(name, v);
  };
  o.get = [ref](const T& t) { return Read(ref, t) ? FormatDouble(*Read(ref, t)) : std::string("none"); };
  o.json = [ref](const T& t) { return Read(ref, t) ? nlohmann::json(*Read(ref, t)) : nlohmann::json(nullptr); };
  o.check = [name, ref, bounds](const T& t) {
    if (!Read(ref, t)) return;
    const double v = *Read(ref, t);
    const std::string broken = bounds.Broken(v);
    if (!broken.empty()) Fail(name, broken + " (or none)", v);
  };
  return o;
}

/// A whole number of type V (long, int, std::uint64_t) within `bounds`.
template <class T, class V>
Option<T> Integer(std::string name, std::string unit, std::string help, FieldRef<T, V> ref,
                  Bounds bounds = Bounds::Any()) {
  Option<T> o = Named<T>(name, std::move(unit), std::move(help), bounds.Text());
  o.set = [name, ref](T& t, const std::string& v) {
    if constexpr (std::is_unsigned_v<V>) {
      ref(t) = static_cast<V>(ParseUnsigned(name, v));
    } else {
      const long n = ParseLong(name, v);
      if (n < static_cast<long>(std::numeric_limits<V>::min()) || n > static_cast<long>(std::numeric_limits<V>::max()))
        throw std::invalid_argument(name + " is out of range: '" + v + "'");
      ref(t) = static_cast<V>(n);
    }
  };
  o.get = [ref](const T& t) { return std::to_string(Read(ref, t)); };
  o.json = [ref](const T& t) { return nlohmann::json(Read(ref, t)); };
  o.check = [name, ref, bounds](const T& t) {
    const double v = static_cast<double>(Read(ref, t));
    const std::string broken = bounds.Broken(v);
    if (!broken.empty()) Fail(name, broken, std::to_string(Read(ref, t)));
  };
  return o;
}

/// One of a fixed set of words.
template <class T, class E>
Option<T> Choice(std::string name, std::string help, FieldRef<T, E> ref, std::vector<std::pair<std::string, E>> names) {
  Option<T> o = Named<T>(name, "-", std::move(help));
  for (size_t i = 0; i < names.size(); ++i) o.choices += (i ? "|" : "") + names[i].first;
  const std::string choices = o.choices;
  o.set = [name, ref, names, choices](T& t, const std::string& v) {
    const std::string w = Trim(v);
    for (const auto& [text, value] : names) {
      if (w == text) {
        ref(t) = value;
        return;
      }
    }
    throw std::invalid_argument(name + " must be one of " + choices + ", is '" + v + "'");
  };
  o.get = [ref, names](const T& t) {
    for (const auto& [text, value] : names)
      if (Read(ref, t) == value) return text;
    return std::string("?");
  };
  auto get = o.get;
  o.json = [get](const T& t) { return nlohmann::json(get(t)); };
  return o;
}

/// Free text (trimmed); `check`, if given, states its rule.
template <class T>
Option<T> Text(std::string name, std::string unit, std::string help, FieldRef<T, std::string> ref) {
  Option<T> o = Named<T>(std::move(name), std::move(unit), std::move(help));
  o.set = [ref](T& t, const std::string& v) { ref(t) = Trim(v); };
  o.get = [ref](const T& t) { return Read(ref, t); };
  o.json = [ref](const T& t) { return nlohmann::json(Read(ref, t)); };
  return o;
}

/// A comma-separated list of words.
template <class T>
Option<T> List(std::string name, std::string unit, std::string help, FieldRef<T, std::vector<std::string>> ref) {
  Option<T> o = Named<T>(std::move(name), std::move(unit), std::move(help));
  o.set = [ref](T& t, const std::string& v) { ref(t) = SplitList(v); };
  o.get = [ref](const T& t) { return Join(Read(ref, t)); };
  o.json = [ref](const T& t) { return nlohmann::json(Read(ref, t)); };
  return o;
}

/// true|false.
template <class T>
Option<T> Switch(std::string name, std::string help, FieldRef<T, bool> ref) {
  return Choice<T, bool>(std::move(name), std::move(help), ref, {{"true", true}, {"false", false}});
}

}  // namespace tra::config
