// A whole fit: every combination of the enumerated values, each from every
// start, the best start of each analysed at its optimum, and the best
// combination chosen by its cost.
#pragma once

#include <functional>
#include <vector>

#include "fit/analysis.hpp"
#include "fit/solve.hpp"

namespace tra::fit {

/// The fit of one combination of enumerated values.
struct CombinationFit {
  Assignment assignment;
  std::vector<StartResult> starts;
  long best = -1;      ///< the start with the lowest cost; -1 when none could be evaluated
  Evaluation at_start; ///< at the problem's start
  Evaluation at_best;  ///< at the optimum
  Jacobian jacobian;
  Analysis analysis;

  bool ok() const { return best >= 0; }
  const std::vector<double>& x() const { return starts.at(static_cast<size_t>(best)).x; }
  double cost() const { return ok() ? at_best.cost : kUnset; }
};

struct FitOutcome {
  std::vector<CombinationFit> combinations;
  long best = -1;         ///< the combination with the lowest cost
  int threads = 1;
  long evaluations = 0;   ///< cost evaluations, the Jacobians' included
  long simulations = 0;   ///< evaluations x runs per evaluation
  double wall_s = 0;

  const CombinationFit& Best() const { return combinations.at(static_cast<size_t>(best)); }
};

/// Called after each local fit with the number done and the total.
using FitProgress = std::function<void(long done, long total)>;

/// Fits every combination from every start (independent local fits, run
/// `options.threads` at a time; the results do not depend on the thread
/// count), then analyses each combination's best point.
/// @throws SimulationFailure when no start of any combination can be simulated.
FitOutcome RunFit(const Problem& problem, const FitOptions& options, const FitProgress& progress = {});

}  // namespace tra::fit
