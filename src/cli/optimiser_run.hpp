// What the command line of `tra optimize` and `tra pareto` asks of a run and says of it in --help:
// the folder, the figures, --resume or --discard-checkpoint, the stop request (signals and
// --interrupt-after, agreed over the ranks) and the writing rank.
#pragma once

#include <ostream>
#include <string>

#include "base/number.hpp"
#include "cli/command_line.hpp"
#include "cli/exit_codes.hpp"
#include "cli/ranks.hpp"
#include "optimize/checkpoint.hpp"
#include "optimize/commands.hpp"
#include "parallel/comm.hpp"

namespace tra::cli {

/// The lines of the --help of tra optimize and tra pareto on their progress,
/// interruption and checkpoint (Progress::Auto, CommandCheckpoint).
inline std::string RunHelp() {
  return "Progress goes to stderr: on a terminal one line redrawn in place, otherwise (a pipe, a log)\n"
         "a line every 5 s (TRA_PROGRESS_INTERVAL_S changes it). SIGINT or SIGTERM stops after the\n"
         "evaluation in progress and saves every evaluation in DIR/checkpoint.json; the same command\n"
         "with --resume goes on to exactly the result of an uninterrupted run. The checkpoint is also\n"
         "saved every " + std::to_string(optimize::kCheckpointEvaluations) + " evaluations or " +
         FormatDouble(optimize::kCheckpointSeconds) +
         " s while the run goes on, so a SIGKILL loses at most that.\n"
         "A damaged or edited checkpoint is refused by its checksum, and so is a run without --resume\n"
         "into a folder with a checkpoint, unless --discard-checkpoint removes it.\n";
}

/// The run of --out DIR; its progress line goes to `err`.
/// @throws UsageError if --out is missing or --interrupt-after is not an integer >= 1.
inline optimize::CommandRun OptimiserRun(const Invocation& inv, parallel::Comm& comm, std::ostream& err) {
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  optimize::CommandRun run;
  run.dir = inv.Flag("out");
  run.figures = !inv.Switch("no-figures");
  run.gnuplot = inv.Flag("gnuplot");
  run.resume = inv.Switch("resume");
  run.discard_checkpoint = inv.Switch("discard-checkpoint");
  run.writes = comm.root();
  run.ranks = comm.size();
  run.progress = &err;
  run.stop = StopRequest(inv, comm);
  return run;
}

/// The exit of a run (an OptimizeResult or a ParetoCommandResult): interrupted,
/// its line on `err` and 128 + the signal; finished, on the writing rank, the
/// report on `out` and the warnings on `err`, and exit 1 for a failed cross-check with CVODE.
template <class Result>
int ExitOf(const Result& result, const parallel::Comm& comm, std::ostream& out, std::ostream& err) {
  if (result.interrupted()) {
    err << result.interruption;
    return 128 + result.interrupted();
  }
  if (!comm.root()) return kExitOk;
  out << result.FullReport();
  err << result.Warnings();
  return result.crosscheck_failed() ? kExitFailure : kExitOk;
}

}  // namespace tra::cli
