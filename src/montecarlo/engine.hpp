// Running a study: the runs on threads (and MPI ranks), runs.csv streamed in
// run order, the statistics, SIGINT/SIGTERM checkpoints and --resume.
#pragma once

#include <cstdint>
#include <string>

#include <iostream>

#include <nlohmann/json.hpp>

#include "base/progress.hpp"

#include "parallel/comm.hpp"
#include "montecarlo/study.hpp"
#include "montecarlo/summary.hpp"

namespace tra::montecarlo {

/// Files of a study folder.
constexpr const char* kRunsCsv = "runs.csv";
constexpr const char* kSummaryJson = "summary.json";
constexpr const char* kEnvelopeCsv = "envelope.csv";
constexpr const char* kStudyIni = "study.ini";
constexpr const char* kCheckpointJson = "checkpoint.json";
constexpr const char* kRunsPartialCsv = "runs.partial.csv";
/// What marks a shard folder (mc.shard): which study, which runs, finished or not (ShardJson).
constexpr const char* kShardJson = "shard.json";
constexpr const char* kShardFormat = "tra-montecarlo-shard-1";

struct EngineOptions {
  std::string out_dir;
  bool resume = false;      ///< continue the interrupted study in out_dir
  int threads = 1;          ///< resolved thread count of this process (>= 1)
  Progress::Mode progress = Progress::Mode::kOff;  ///< progress of rank 0
  std::ostream* progress_stream = &std::cerr;      ///< where it goes
  /// Testing: act as if SIGINT arrived once the runs below this index are
  /// handed out (0: never). Deterministic, unlike a real signal.
  std::uint64_t interrupt_after = 0;
  /// Whether the command writes the report at the end; kept in checkpoint.json
  /// so that --resume does as the study was started (--no-report, --no-figures).
  bool report = true, figures = true;
};

struct EngineResult {
  bool interrupted = false;
  int signal = 0;                 ///< the signal that interrupted, 0 for interrupt_after
  std::uint64_t runs_done = 0;    ///< samples finished in total (all sessions)
  std::uint64_t dropped = 0;      ///< finished on another rank beyond the saved prefix (MPI only), redone on resume
  /// summary.json as written (rank 0, complete studies only), with the
  /// cross-check of mc.crosscheck samples against CVODE when the study is not run on CVODE.
  StudySummary summary;
};

/// Runs `study` (fresh, or resumed from out_dir), every rank calling it.
/// A shard (mc.shard = K/N) runs ShardRange(study) alone and writes, instead
/// of the results of a study, study.ini, the rows of its runs in runs.csv
/// (with the header) and shard.json: the study's hash and design (mc.runs,
/// mc.seed, mc.sampling, mc.sensitivity), K, N, the run range, whether it is
/// finished and, once it is, runs.csv's length and hash, the phi(t) envelope
/// state and the performance; `tra montecarlo --merge` (merge.hpp) joins the shards.
/// On completion rank 0 has written runs.csv, summary.json (with its
/// "performance" part and, for a study not run on CVODE, the cross-check of
/// mc.crosscheck samples against CVODE Adams), envelope.csv and study.ini into out_dir; on an
/// interruption it has written study.ini, runs.partial.csv (the finished
/// runs 0..P-1) and checkpoint.json, each atomically. A study being run is a
/// resumable study folder from its start: study.ini and an empty checkpoint
/// first, then a checkpoint every mc.checkpoint_runs runs or mc.checkpoint_s
/// seconds, so that a SIGKILL loses at most the runs since the last one.
/// @throws UsageError for an unusable folder or checkpoint,
///         std::runtime_error for I/O failures.
EngineResult RunStudy(const Study& study, const EngineOptions& options, parallel::Comm& comm);

/// What decides a study's runs besides its hash (StudyHash): mc.runs,
/// mc.seed, mc.sampling and mc.sensitivity, as shard.json's "design".
nlohmann::ordered_json ShardDesign(const Study& study);

/// The results of a finished study as one set (FileSet): study.ini,
/// envelope.csv, runs.csv (a copy of the file `runs_csv`) and summary.json,
/// which describes the others, removed first and renamed into place last,
/// so that a reader never sees it beside files of another study.
/// @throws std::runtime_error for I/O failures.
void WriteStudyResults(const Study& study, const std::string& dir, const std::string& envelope_csv,
                       const std::string& runs_csv, const StudySummary& summary);

/// A new study (or a merge) is not written over an interrupted one.
/// @throws UsageError "--out DIR holds an interrupted study (checkpoint.json): ..." if `dir` holds one.
void RefuseInterruptedStudy(const std::string& dir);

/// Checks that `dir` holds an interrupted study and returns its checkpoint.
/// @throws UsageError naming the file and what is wrong.
nlohmann::json ReadCheckpoint(const std::string& dir);

}  // namespace tra::montecarlo
