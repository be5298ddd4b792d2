// What one simulation produces: trajectory rows (through an observer),
// mass events, metrics, solver statistics (sim/integrator.hpp) and a
// termination status.
#pragma once

#include <string>
#include <vector>

#include "metrics/metrics.hpp"
#include "model/events.hpp"
#include "model/unset.hpp"
#include "sim/integrator.hpp"

namespace tra {

enum class Status {
  kOk,
  kSolverFailure,  ///< the integrator failed (a CVODE call, or dopri5's step control)
  kNonFinite,      ///< the state or the command became NaN or infinite
};
/// Name used in summary.json and runs.csv: ok, solver_failure, non_finite.
const char* StatusName(Status status);

/// One run's result; a default one is a run that never started.
struct SimResult {
  Status status = Status::kSolverFailure;
  std::string message;            ///< empty when status is kOk
  double t_fail = kUnset;         ///< time of the failure, when there is one
  long rows = 0;                  ///< grid rows produced (N + 1 when complete)
  Metrics metrics;                ///< over the rows produced
  std::vector<MassEvent> events;  ///< time-ordered
  SolverStats stats;
  bool ok() const { return status == Status::kOk; }
};

}  // namespace tra
