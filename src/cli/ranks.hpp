// A command run by every rank of an MPI job (`mpirun -np K tra montecarlo|
// optimize|pareto ...`), or by one process when no MPI launcher started tra.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

#include "montecarlo/comm.hpp"

namespace tra::cli {

/// The body of a command that runs on every rank; `out` and `err` are the
/// command's streams on rank 0 and a sink elsewhere (only rank 0 speaks).
using RankBody = std::function<int(montecarlo::Comm& comm, std::ostream& out, std::ostream& err)>;

/// Runs body with the world (montecarlo::Comm::World(); a refusal to start
/// becomes a UsageError). A failure is reported by ReportFailure("COMMAND")
/// on rank 0; one other than bad input (which every rank finds alike) or a
/// gnuplot failure ends every rank of the job (Comm::Abort), so that no rank
/// waits for a failed one.
/// @return the exit code.
int RunOnRanks(const std::string& command, std::ostream& out, std::ostream& err, const RankBody& body);

}  // namespace tra::cli
