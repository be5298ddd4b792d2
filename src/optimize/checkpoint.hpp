// The checkpoint of an interrupted (or running) `tra optimize` or `tra pareto`
// (DIR/checkpoint.json): the command, the study it belongs to and, per
// optimisation of the command (one for tra optimize, one per controller for
// tra pareto), every simulated evaluation: the gains as their exact bits with
// their samples. The same command with --resume runs the same deterministic
// optimiser again and answers the evaluations it finds here, so the resumed
// result is the uninterrupted one.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "optimize/driver.hpp"
#include "optimize/objective.hpp"
#include "optimize/setup.hpp"

namespace tra::optimize {

inline constexpr const char* kCheckpointJson = "checkpoint.json";
/// A running command saves its checkpoint every this many evaluations or
/// seconds, whichever comes first, so that a SIGKILL loses at most one interval.
inline constexpr long kCheckpointEvaluations = 100;
inline constexpr double kCheckpointSeconds = 30;

/// What makes two optimisations the same: the resolved set-up (optimize.ini
/// without optimize.threads, which changes nothing) and every scenario as resolved.
std::string StudyFingerprint(const Study& study);

/// The evaluation histories of a command's optimisations, by name ("optimize"; a controller's name).
using Histories = std::vector<std::pair<std::string, const std::vector<Evaluation>*>>;

/// Writes DIR/checkpoint.json atomically with the checksum of its content: the command (`tool`, "tra optimize"
/// or "tra pareto"), the fingerprint and, per history, every evaluation that
/// was simulated (not cached), the start included.
/// @throws std::runtime_error if it cannot be written.
void WriteCheckpoint(const std::string& dir, const std::string& tool, const std::string& fingerprint,
                     const Histories& runs);

/// The answers per history name of DIR/checkpoint.json.
/// @throws UsageError if it is missing or unreadable, does not match its
///         checksum (FNV-1a of its content: damaged or edited), is not a checkpoint of
///         `tool`, or was written for another study (not `fingerprint`).
std::map<std::string, Answers> ReadCheckpoint(const std::string& dir, const std::string& tool,
                                              const std::string& fingerprint);

/// The checkpoint of one run of a command into its folder: the answers of
/// --resume, the checkpoint written when the run is interrupted, and its
/// removal once the results are in place. Only the writing rank writes.
class CommandCheckpoint {
 public:
  /// Reads the checkpoint with `resume`. Without it, a checkpoint in `dir` is
  /// refused unless `discard` (--discard-checkpoint), which removes it.
  /// @throws UsageError as ReadCheckpoint; a fresh run into a folder with a
  ///         checkpoint, without `discard`; `resume` with `discard`.
  CommandCheckpoint(std::string tool, std::string dir, std::string fingerprint, bool resume, bool discard,
                    bool writes);

  /// The checkpoint's answers of the history `name`, or null.
  const Answers* AnswersOf(const std::string& name) const;

  /// Interrupted by `signal`: writes `runs` into the checkpoint and returns the
  /// line for stderr ("tra optimize: interrupted by signal 2: ... saved in DIR/checkpoint.json; ...").
  std::string Interrupted(int signal, const Histories& runs) const;

  /// After an evaluation: writes `runs` into the checkpoint when
  /// kCheckpointEvaluations evaluations or kCheckpointSeconds seconds have
  /// passed since the last write (or the start of the run).
  void Periodic(const Histories& runs);

  /// The results are in place: the checkpoint, if any, goes.
  void Done() const;

 private:
  std::string tool_, dir_, fingerprint_;
  bool writes_;
  std::map<std::string, Answers> answers_;
  long saved_evaluations_ = 0;  // the evaluations at the last periodic write
  std::chrono::steady_clock::time_point saved_time_ = std::chrono::steady_clock::now();
};

}  // namespace tra::optimize
