// What the command line of `tra optimize` and `tra pareto` asks of a run:
// the folder, the figures, --resume or --discard-checkpoint, the stop request (signals and
// --interrupt-after, agreed over the ranks) and the writing rank.
#pragma once

#include <ostream>

#include "cli/command_line.hpp"
#include "cli/exit_codes.hpp"
#include "cli/ranks.hpp"
#include "optimize/commands.hpp"
#include "parallel/comm.hpp"

namespace tra::cli {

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
