// What one simulation produces: trajectory rows (through an observer),
// mass events, metrics, solver statistics and a termination status.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace tra {

/// One row of trajectory.csv: the state at t and the command computed there.
struct TrajectoryRow {
  double t = 0, phi = 0, phi_dot = 0, l_m = 0, l_m_dot = 0;
  double phi_ref = 0, phi_meas = 0, u_cmd = 0, u = 0, s = 0, f_hat = 0, f_r = 0;
  int mass_mode = 0;  ///< +1 slipping toward +l, -1 toward -l, 0 stuck
};

enum class EventKind { kStick, kReverse, kBreakPlus, kBreakMinus, kStopPlus, kStopMinus };
/// Name used in summary.json: stick, reverse, break+, break-, stop+, stop-.
const char* EventName(EventKind kind);

struct MassEvent {
  double t = 0;
  EventKind kind = EventKind::kStick;
};

/// Counters of the integrator, summed over all restarts.
struct SolverStats {
  long steps = 0;
  long rhs_evals = 0;       ///< including those for difference-quotient Jacobians
  long root_evals = 0;
  long reinits = 0;
  long err_test_fails = 0;
  long nonlin_conv_fails = 0;
};

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

/// MODEL.md section 6. Fields start as NaN so that a metric never computed is
/// never reported as a number.
struct Metrics {
  double rmse_rad = kUnset;
  double rmse_deg = kUnset;
  double effort = kUnset;
  double tv_u = kUnset;
  double max_abs_u = kUnset;
  double saturated_fraction = kUnset;
  std::optional<double> overshoot_pct;  ///< constant reference only
  std::optional<double> settling_time;  ///< constant reference only
};

enum class Status {
  kOk,
  kSolverFailure,  ///< the integrator failed (a CVODE call, or dopri5's step control)
  kNonFinite,      ///< the state or the command became NaN or infinite
};
const char* StatusName(Status status);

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
