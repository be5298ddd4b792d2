// One optimisation: the start, the main algorithm, the polish, and what they did.
#pragma once

#include <vector>

#include "optimize/driver.hpp"
#include "optimize/objective.hpp"
#include "optimize/problem.hpp"

namespace tra::optimize {

struct OptimizationOutcome {
  std::vector<StageResult> stages;
  std::vector<Evaluation> history;  ///< [0] is the start
  long best = -1;                   ///< index into history
  Normalizers normalizers;
  double wall_s = 0;                ///< the whole optimisation, start included
  double compute_s = 0;             ///< of which in the simulations of the evaluations
  long computed = 0;                ///< evaluations simulated (not cached), start included
  int threads = 1;
  const Evaluation& start() const { return history.front(); }
  const Evaluation& best_evaluation() const { return history.at(static_cast<size_t>(best)); }
};

/// Runs plan.main from the start, then (if plan.polish) plan.polish_stage from the best point.
/// @param samples the sample function; empty: simulations of the problem.
/// @throws StartFailure if the start fails; UsageError for an unusable normaliser.
OptimizationOutcome RunOptimization(const Problem& problem, const ObjectiveSpec& spec, const DriverPlan& plan,
                                    int threads, const ProgressFn& progress = {}, SampleFunction samples = {});

}  // namespace tra::optimize
