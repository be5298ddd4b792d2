// `tra montecarlo` as one library call: a new study, the resume of an
// interrupted one, the replay of one run or the report of a finished study,
// with a typed result the command prints.
#pragma once

#include <cstdint>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "base/progress.hpp"
#include "config/settings.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/replay.hpp"
#include "montecarlo/study.hpp"
#include "parallel/comm.hpp"

namespace tra::montecarlo {

/// What `tra montecarlo` is asked to do, its command line read.
struct CommandRequest {
  enum class Mode { kStudy, kResume, kReplay, kReport, kMerge };
  Mode mode = Mode::kStudy;
  /// The study folder: --out of a new study or a merge, the folder of --resume, --replay or --report.
  std::string dir;
  std::vector<std::string> merge;  ///< --merge DIR_1 ... DIR_N: the shard folders
  std::string replay_out;          ///< --replay: --out DIR2
  std::uint64_t replay_run = 0;    ///< --replay: --run I
  std::uint64_t interrupt_after = 0;  ///< testing: EngineOptions::interrupt_after
  bool report = true;   ///< write report.md and report.html at the end of a study (--no-report: false)
  bool figures = true;  ///< with figures (--no-figures: false)
  Progress::Mode progress = Progress::Mode::kOff;
  std::ostream* progress_stream = &std::cerr;
  std::string gnuplot = "gnuplot";
};

struct CommandResult {
  /// How the command ended, for its exit code.
  enum class Verdict {
    kDone,
    kInterrupted,       ///< a signal (or the testing hook): the finished runs saved for --resume
    kReplayDiffers,     ///< the replayed rows differ from those recorded
    kCrosscheckFailed,  ///< the study differs from CVODE beyond the accuracy contract
  };
  Verdict verdict = Verdict::kDone;
  int signal = 0;  ///< kInterrupted: the signal, SIGINT for the testing hook
  /// A study or resume: its runs, the summary written (with the cross-check) or the interruption.
  std::optional<EngineResult> study;
  std::optional<ReplayResult> replay;  ///< --replay
  /// What the command prints on stdout (the summary, the files written) and
  /// on stderr (why it did not end in kDone); rank 0 only.
  std::string out, err;
};

/// The study file of a request for --resume, --replay or --report DIR:
/// DIR/study.ini as it is, so that no study file may be given and of the
/// settings only those that do not change the result (mc.threads,
/// mc.checkpoint_runs, mc.checkpoint_s).
/// @throws UsageError naming the flag and the rule.
std::string FolderStudyFile(const CommandRequest& request, const std::string& study_file,
                            const std::vector<config::Setting>& command_line);

/// Runs the request on every rank (a replay, a report and a merge on rank 0 alone).
/// @throws UsageError for bad input (an unusable folder or checkpoint),
///         ToolError when gnuplot is needed and missing (checked before the
///         runs), SimulationFailure, std::runtime_error for I/O failures.
CommandResult RunCommand(const Study& study, const CommandRequest& request, parallel::Comm& comm);

/// The terminal summary of a finished study: throughput, the table of
/// failures and RMSE per controller, loss of control, the paired RMSE
/// difference, the most influential input and the cross-check.
std::string ConsoleSummary(const Study& study, const StudySummary& summary);

/// What a replay of run `run` of the study in `dir` prints on stdout: the
/// replayed rows, the files written and whether they equal the recorded rows.
std::string ReplayText(const ReplayResult& replay, std::uint64_t run, const std::string& dir);

/// The message of a replay that differs from its recorded rows (for stderr).
std::string ReplayMismatchText(const ReplayResult& replay, std::uint64_t run);

/// What a finished shard prints on stdout: its runs and how to merge the shards.
std::string ShardText(const Study& study, const EngineResult& result, const std::string& dir);

/// The message of an interrupted study (for stderr).
std::string InterruptionText(const Study& study, const EngineResult& result, const std::string& dir);

}  // namespace tra::montecarlo
