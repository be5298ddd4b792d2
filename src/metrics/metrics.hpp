// The metrics of docs/model.md section 6, accumulated in one pass over the grid
// rows, with no storage.
#pragma once

#include <optional>

#include "model/events.hpp"
#include "model/params.hpp"
#include "model/unset.hpp"

namespace tra {

/// docs/model.md section 6. Fields start as NaN so that a metric never computed is
/// never reported as a number.
struct Metrics {
  double rmse_rad = kUnset;
  double rmse_deg = kUnset;
  double effort = kUnset;
  double tv_u = kUnset;
  double max_abs_u = kUnset;
  double saturated_fraction = kUnset;
  std::optional<double> overshoot_pct;  ///< constant reference only
  /// constant reference only: the last time the error is outside 2 % of |phi_d - phi(0)|; empty also
  /// for a run that never settles (its error is outside the band at the end: see `settled`)
  std::optional<double> settling_time;
  /// constant reference only: whether the run ends inside the band (so that settling_time exists)
  std::optional<bool> settled;
};

class MetricsAccumulator {
 public:
  /// @param phi0 the initial true angle [rad] (for overshoot and settling).
  MetricsAccumulator(const Params& p, double phi0);

  /// Adds grid row k (k = 0, 1, ... in order).
  void Add(const TrajectoryRow& row);

  /// Continuous mode: the exact integrals the integrator computed,
  /// effort = integral of u_a^2 and the time with |u_cmd| >= u_max, up to t.
  void SetIntegrals(double effort, double saturated_time, double t) {
    effort_ = effort;
    saturated_time_ = saturated_time;
    t_integrals_ = t;
  }

  /// Sampled mode with a lagged actuator (actuator.tau > 0): the exact
  /// integral of u_a^2 over the interval that starts at the last row added,
  /// counted once a later row exists (instead of u_k^2 Ts).
  void SetPendingEffort(double effort) { pending_effort_ = effort; }

  /// The metrics over the rows added so far.
  Metrics Finish() const;

 private:
  const Params& p_;
  bool continuous_;
  bool constant_ref_;
  double step_;
  double phi0_, phi_d_const_;
  long rows_ = 0;
  double sum_sq_err_ = 0;
  double effort_ = 0;
  double saturated_time_ = 0;
  double t_integrals_ = 0;
  long saturated_samples_ = 0;
  double tv_ = 0, u_prev_ = 0, max_abs_u_ = 0;
  double max_excursion_ = 0;
  double last_outside_ = 0;
  bool last_row_outside_ = false;
  double t_last_ = 0;
  // Sampled mode: the last row's command, which acts on [t_k, t_k+1) and so
  // counts toward effort and saturation only once a later row exists.
  double pending_u_ = 0;
  bool pending_saturated_ = false;
  bool lagged_;
  double pending_effort_ = 0;
};

}  // namespace tra
