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

/// How a run ended: one vocabulary for every command (summary.json,
/// runs.csv, result.json, history.csv). The simulator itself ends a run with
/// the first three; the studies add why a run was not simulated or not used.
enum class Status {
  kOk,
  kSolverFailure,      ///< the integrator failed (a CVODE call, or dopri5's step control)
  kNonFinite,          ///< the state or the command became NaN or infinite
  kInvalidParameters,  ///< the parameters were refused (Params::Validate): not simulated
  kNonFiniteMetric,    ///< completed, but a metric the objective needs is not finite
  kOutOfBounds,        ///< an optimisation candidate outside its bounds: not simulated
  kError,              ///< an unexpected exception, recorded rather than lost (a bug)
  kNotRun,             ///< not computed (yet)
};
/// ok, solver_failure, non_finite, invalid_parameters, non_finite_metric, out_of_bounds, error, not_run.
const char* StatusName(Status status);
/// The status called `name`.
/// @throws std::invalid_argument for another name.
Status ParseStatus(const std::string& name);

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
