// The cross-check of an optimisation integrated by a method other than CVODE
// (optimize.crosscheck): a few of the best gains' training samples simulated
// again with CVODE Adams at the same tolerances, their metrics compared. The
// contract is the simulator's (docs/model.md): phi within 1e-6 rad of CVODE's, so
// RMSE within 1e-6 rad (|RMSE_a - RMSE_b| <= max |phi_a - phi_b|), and the
// same status; the other metrics are reported, not held to it (u amplifies
// phi's differences by the gains).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "optimize/problem.hpp"

namespace tra::optimize {

inline constexpr double kCrosscheckRmseRad = 1e-6;

struct OptimizeCrosscheck {
  std::string method;                ///< the scenarios' sim.method
  std::vector<long> samples;         ///< the samples checked (indices of the training set)
  double rmse_rad = 0;               ///< max |rmse - rmse_cvode| over them
  double effort = 0, tv_u = 0, max_abs_u = 0, saturated_fraction = 0;  ///< max |difference| of each
  double largest_relative = 0;       ///< the largest relative difference of any of these metrics
  std::string largest_metric;        ///< and which
  int status_mismatches = 0;         ///< samples whose status differs
  bool passed() const { return status_mismatches == 0 && rmse_rad <= kCrosscheckRmseRad; }
};

/// True when a cross-check applies: n > 0 and a scenario is not integrated by CVODE.
bool NeedsCrosscheck(const Problem& problem, long n);

/// Simulates `n` of the problem's samples (spread evenly over them) with the
/// gains x, with the problem's methods and with CVODE Adams, on `threads` threads.
OptimizeCrosscheck CrosscheckGains(const Problem& problem, const std::vector<double>& x, long n, int threads);

/// Folds `c` (of other gains on the same samples) into `into`: the larger of each difference.
void MergeCrosscheck(OptimizeCrosscheck& into, const OptimizeCrosscheck& c);

nlohmann::ordered_json CrosscheckJson(const OptimizeCrosscheck& c);
/// One line: "cross-check of WHAT (sim.method=...) with CVODE Adams on N training samples: ...".
std::string CrosscheckText(const OptimizeCrosscheck& c, const std::string& what = "the best gains");

}  // namespace tra::optimize
