// The kinds of failure a command reports, each with its own exit code
// (src/cli/exit_codes.hpp maps them):
//
//   UsageError         bad input: an option, a value, a study, data or noise
//                      file, an output folder (exit 2); nothing is written
//   SimulationFailure  a simulation the command needs failed (exit 3)
//   ToolError          an external program (gnuplot) is missing or failed,
//                      with what to do about it (exit 1)
//   Interrupted        SIGINT or SIGTERM stopped the computation (exit 128 +
//                      the signal: 130, 143); what it says was written stays
//   std::runtime_error I/O after the input was accepted (exit 1)
//
// Anything else, std::logic_error (and so std::invalid_argument) included,
// is a bug in tra: the commands convert every rule a user can break into a
// UsageError where the input enters, so an std::invalid_argument that reaches
// the top is reported as an internal error, not as bad input.
#pragma once

#include <stdexcept>
#include <string>

namespace tra {

/// Bad input. The message names the option (or the file and line) and the rule.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A simulation the command depends on failed (the integrator, or a non-finite state).
class SimulationFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An external program could not be run or failed; `hint` says what to do (e.g. "or pass --no-figures").
class ToolError : public std::runtime_error {
 public:
  explicit ToolError(const std::string& what, std::string hint = "")
      : std::runtime_error(what), hint_(std::move(hint)) {}
  const std::string& hint() const { return hint_; }

 private:
  std::string hint_;
};

/// A stop request (SIGINT, SIGTERM; src/base/stop_signal.hpp) ended the
/// computation before its result. The message says what was kept.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Runs `fn`; an std::invalid_argument it throws (a rule of a validator) becomes a
/// UsageError, its message prefixed with `prefix` when that is not empty.
template <class Fn>
auto AsUsage(const std::string& prefix, Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const std::invalid_argument& e) {
    throw UsageError(prefix.empty() ? std::string(e.what()) : prefix + e.what());
  }
}

}  // namespace tra
