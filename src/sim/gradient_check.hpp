// Central differences of a run with respect to one numeric option: the check
// of the exact derivatives (Simulator::Differentiate), with the event
// sequences of the two runs compared, so that a step across which the events
// change is reported instead of averaged over.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "sim/sensitivity.hpp"
#include "sim/simulator.hpp"

namespace tra {

/// The value of a differentiable metric by name (rmse_rad, rmse_deg, effort,
/// tv_u, max_abs_u, overshoot_pct); NaN if it has none.
double MetricByName(const Metrics& m, const std::string& name);

/// The metrics Sensitivity::gradient can hold.
const std::vector<std::string>& DifferentiableMetrics();

struct CentralDifferenceResult {
  /// "ok"; or why the quotient is not a derivative (the event sequences of
  /// the two runs differ: where and how; a run failed).
  std::string status = "ok";
  std::map<std::string, double> metrics;  ///< (m(p + h) - m(p - h)) / 2h
  /// Per grid row, the quotients of the kTangentColumns columns (when asked).
  std::vector<std::array<double, kTangentColumns>> rows;
  bool ok() const { return status == "ok"; }
};

/// The central difference of the run of `p` with respect to `option` (one of
/// DifferentiableOptions, in its own units) at step h.
/// @param with_rows also the trajectory columns' quotients.
CentralDifferenceResult CentralDifference(Simulator& sim, const Params& p, const std::string& option, double h,
                                          bool with_rows = false, const std::vector<NoiseSample>* noise = nullptr);

}  // namespace tra
