// A command run by every rank of an MPI job (`mpirun -np K tra montecarlo|
// optimize|pareto ...`), or by one process when no MPI launcher started tra.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

#include "cli/command_line.hpp"
#include "parallel/comm.hpp"

namespace tra::cli {

/// The body of a command that runs on every rank; `out` and `err` are the
/// command's streams on rank 0 and a sink elsewhere (only rank 0 speaks).
using RankBody = std::function<int(parallel::Comm& comm, std::ostream& out, std::ostream& err)>;

/// Runs body with the world (parallel::Comm::World(); a refusal to start
/// becomes a UsageError). A failure is reported by ReportFailure("COMMAND")
/// on rank 0; one other than bad input (which every rank finds alike) or a
/// gnuplot failure ends every rank of the job (Comm::Abort), so that no rank
/// waits for a failed one.
/// @return the exit code.
int RunOnRanks(const std::string& command, std::ostream& out, std::ostream& err, const RankBody& body);

/// The stop request an optimiser asks after each evaluation (optimize and
/// pareto): the signal StopSignals caught, or SIGINT once --interrupt-after N
/// evaluations are done (a testing hook); with ranks, any rank's, so that all
/// stop at the same evaluation.
/// @throws UsageError if --interrupt-after is not an integer >= 1.
std::function<int(long)> StopRequest(const Invocation& inv, parallel::Comm& comm);

}  // namespace tra::cli
