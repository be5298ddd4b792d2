// Synthetic problems for the optimiser tests: the real Problem, Objective,
// Driver and NLopt path, with a sample function whose metrics are known
// functions of the gains, so the minimiser is known by construction.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "optimize/objective.hpp"
#include "optimize/problem.hpp"

namespace tra::optimize::testing {

/// Two AISMC gains k1 in [0.5, 10] and k2 in [0.5, 20], start (5, 5), over
/// two scenarios (case-1 defaults, one with a cosine reference) x `seeds` seeds.
inline Problem TwoGainProblem(long seeds = 2) {
  Problem p;
  p.controller = ControllerType::kAismc;
  p.gains = {FindGain("k1"), FindGain("k2")};
  p.lower = {0.5, 0.5};
  p.upper = {10.0, 20.0};
  p.start = {5.0, 5.0};
  Scenario a, b;
  a.name = "a";
  a.file = "a.ini";
  b.name = "b";
  b.file = "b.ini";
  b.params.reference.type = ReferenceType::kCosine;
  p.scenarios = {a, b};
  p.seeds = seeds;
  return p;
}

/// A metric set: rmse = scale * (1 + (k1 - 3)^2 + (k2 - 7)^2 / 4), where the
/// scale depends on the scenario and the seed (it does not move the minimiser
/// of any statistic: every sample's normalised cost is the same function of
/// the gains up to a positive factor, and the minimiser (3, 7) is shared).
/// effort = 100 * scale * k1 (so a weight on effort pulls k1 down),
/// saturated_fraction = k1 / 10, tv_u = 1, max_abs_u = 10 k1, overshoot = k2.
inline SampleFunction Bowl(const Problem& problem) {
  const Problem* p = &problem;
  return [p](const std::vector<double>& x, long sample, int) {
    SampleOutcome o;
    o.status = Status::kOk;
    const double scale = 1.0 + 0.5 * static_cast<double>(p->ScenarioOf(sample)) + 0.1 * static_cast<double>(sample % p->seeds);
    const double k1 = x[0], k2 = x[1];
    o.metrics.rmse_rad = scale * (1.0 + (k1 - 3.0) * (k1 - 3.0) + (k2 - 7.0) * (k2 - 7.0) / 4.0);
    o.metrics.rmse_deg = o.metrics.rmse_rad * 180.0 / kPi;
    o.metrics.effort = 100.0 * scale * k1;
    o.metrics.tv_u = 1.0;
    o.metrics.max_abs_u = 10.0 * k1;
    o.metrics.saturated_fraction = k1 / 10.0;
    o.metrics.overshoot_pct = k2;
    return o;
  };
}

/// Counts calls of an inner sample function (thread-safe enough for tests on one thread).
struct Counting {
  SampleFunction inner;
  long* calls;
  SampleOutcome operator()(const std::vector<double>& x, long sample, int worker) const {
    ++*calls;
    return inner(x, sample, worker);
  }
};

}  // namespace tra::optimize::testing
