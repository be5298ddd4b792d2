#include "metrics/metrics.hpp"

#include <cmath>

namespace tra {

MetricsAccumulator::MetricsAccumulator(const Params& p, double phi0)
    : p_(p),
      continuous_(p.continuous()),
      constant_ref_(p.reference.type == ReferenceType::kConstant),
      step_(p.GridStep()),
      phi0_(phi0),
      phi_d_const_(DegToRad(p.reference.value_deg)),
      lagged_(p.actuator.lagged()) {}

void MetricsAccumulator::Add(const TrajectoryRow& row) {
  const double err = row.phi - row.phi_ref;
  sum_sq_err_ += err * err;
  if (rows_ > 0) {
    tv_ += std::fabs(row.u - u_prev_);
    if (!continuous_) {
      // exact under the zero-order hold (the lagged actuator's from SetPendingEffort)
      effort_ += lagged_ ? pending_effort_ : pending_u_ * pending_u_ * step_;
      saturated_samples_ += pending_saturated_;
    }
  }
  max_abs_u_ = std::fmax(max_abs_u_, std::fabs(row.u));
  u_prev_ = row.u;
  pending_u_ = row.u;
  pending_saturated_ = std::fabs(row.u_cmd) >= p_.actuator.u_max;
  if (constant_ref_) {
    const double span = phi_d_const_ - phi0_;
    const double dir = (span > 0) - (span < 0);
    max_excursion_ = std::fmax(max_excursion_, dir * (row.phi - phi_d_const_));
    last_row_outside_ = std::fabs(err) > 0.02 * std::fabs(span);
    if (last_row_outside_) last_outside_ = row.t;
  }
  t_last_ = row.t;
  ++rows_;
}

Metrics MetricsAccumulator::Finish() const {
  Metrics m;
  if (rows_ == 0) return m;
  m.rmse_rad = std::sqrt(sum_sq_err_ / static_cast<double>(rows_));
  m.rmse_deg = RadToDeg(m.rmse_rad);
  m.effort = effort_;
  m.tv_u = tv_;
  m.max_abs_u = max_abs_u_;
  const double elapsed = continuous_ ? t_integrals_ : t_last_;
  if (elapsed > 0) {
    m.saturated_fraction = continuous_ ? saturated_time_ / elapsed
                                       : static_cast<double>(saturated_samples_) * step_ / elapsed;
  } else {
    m.saturated_fraction = 0.0;
  }
  if (constant_ref_) {
    const double span = std::fabs(phi_d_const_ - phi0_);
    if (span > 0) {
      m.overshoot_pct = 100.0 * max_excursion_ / span;
      m.settled = !last_row_outside_;
      if (*m.settled) m.settling_time = last_outside_;
    }
  }
  return m;
}

}  // namespace tra
