// One optimisation: the start, the main algorithm, the polish, the re-runs
// with widened bounds, and what they did.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "optimize/convergence.hpp"
#include "optimize/crosscheck.hpp"
#include "optimize/driver.hpp"
#include "optimize/margins.hpp"
#include "optimize/objective.hpp"
#include "optimize/problem.hpp"
#include "optimize/validation.hpp"

namespace tra::optimize {

/// A bound moved out by optimize.widen_bounds because the best gain was at it.
struct BoundChange {
  long round = 0;      ///< 1 = the first re-run
  std::string gain;
  BoundSide side = BoundSide::kNone;
  double from = 0, to = 0;
};

/// A local optimum the starts of the global phase reached (points within 1 %
/// of each gain's scaled range of each other count as one).
struct LocalOptimum {
  std::vector<double> x;  ///< the best point of its first start
  double J = 0;           ///< the least J of its starts
  bool feasible = false;
  std::vector<long> starts;  ///< which starts (0 = the study's gains) ended here
};

struct OptimizationOutcome {
  std::vector<StageResult> stages;
  std::vector<Evaluation> history;  ///< [0] is the start
  long best = -1;                   ///< index into history
  Normalizers normalizers;
  double wall_s = 0;                ///< the whole optimisation, start included
  double compute_s = 0;             ///< of which in the simulations of the evaluations
  long computed = 0;                ///< evaluations simulated (not cached), start included
  /// Gradients of J a gradient-based algorithm asked for: exact, and by central differences (with why).
  long exact_gradients = 0, difference_gradients = 0;
  std::string why_differences;
  /// The same for the constraints' gradients (one per constraint and gradient).
  long exact_constraint_gradients = 0, difference_constraint_gradients = 0;
  std::string why_constraint_differences;
  /// Runs of samples (Driver::simulations), and of those the runs with derivatives.
  long simulations = 0, differentiated_simulations = 0;
  int threads = 1;                  ///< per rank
  int ranks = 1;                    ///< the MPI ranks the evaluations' simulations were split over
  std::vector<double> lower, upper;  ///< the bounds at the end, widened ones included
  std::vector<BoundSide> at_bound;   ///< per gain: the bound the best gain is at (plan.bound_tol), within lower/upper
  std::vector<BoundChange> widened;  ///< every bound moved, in order
  std::vector<std::string> unwidenable;  ///< "C: upper bound 100 x 2 is not a valid gain", flagged bounds left in place
  std::optional<ValidationResult> validation;  ///< the held-out check (optimize.validate), when run
  double validation_s = 0;                     ///< its wall time [s] (not in wall_s)
  std::optional<OptimizeCrosscheck> crosscheck;  ///< the best gains against CVODE (optimize.crosscheck), when run
  std::vector<DesignMargins> start_margins, best_margins;  ///< per scenario, of the loop linearised (tra linearize)
  std::vector<std::vector<double>> start_points;  ///< the global phase's starts (plan.starts > 1), [0] the study's gains
  std::vector<LocalOptimum> optima;  ///< the distinct local optima they reached, best first
  Convergence convergence;  ///< of the stages: converged, or which stage ran out of budget with J still falling
  int interrupted = 0;  ///< the signal that stopped the run (DriverHooks::stop); then only history is set
  const Evaluation& start() const { return history.front(); }
  const Evaluation& best_evaluation() const { return history.at(static_cast<size_t>(best)); }
};

/// The best gains' chattering against the start's: the ratio of the mean tv_u over the set.
struct Chattering {
  double tv_ratio = 0;   ///< mean tv_u of best / of start (NaN if either failed)
  double limit = 0;      ///< optimize.chatter_ratio
  bool warning = false;  ///< tv_ratio > limit
};
Chattering ChatteringOf(const Evaluation& start, const Evaluation& best, double limit);

/// "at upper bound", "near lower bound", "": how the terminal, result.json and
/// the report flag a gain (at: AtBound within kOnBoundTol; near: within bound_tol).
std::string BoundFlagText(BoundSide side, double x, double lower, double upper);

/// The global phase's starting points: the study's gains, then n-1 points of a
/// scrambled Sobol set (seed) in the box, each gain linear in its range or,
/// when lower > 0 and upper >= 100 lower, linear in its logarithm.
std::vector<std::vector<double>> StartPoints(const Problem& problem, long n, unsigned long seed);

/// A gain's position in its range, in [0, 1]: linear, or logarithmic as in StartPoints.
double ScaledGain(double x, double lower, double upper);

/// Groups the starts' results into distinct optima: two points whose scaled
/// gains differ by at most 0.01 in every gain are one; best (feasible, then J) first.
std::vector<LocalOptimum> DistinctOptima(const Problem& problem, const std::vector<Evaluation>& ends);

/// optimize.validation_samples resolved: 0 means 4 x the training samples.
long ValidationSamples(const OptimizeOptions& options, const Problem& problem);

/// Moves every bound the point x is at (plan.bound_tol) out by plan.widen_factor:
/// upper x F, lower / F; a lower bound of 0, or a value outside the gain's
/// valid domain, stays and is noted in outcome.unwidenable.
/// @return true when some bound moved (recorded in outcome.widened with `round`).
bool WidenBounds(Problem& problem, const std::vector<double>& x, const DriverPlan& plan, long round,
                 OptimizationOutcome& outcome);

/// Runs plan.main from the start (with plan.starts > 1: from each of
/// StartPoints, phases "multistart J"), then (if plan.polish) plan.polish_stage from
/// the best point; then, while the best gain is at a bound and
/// plan.widen_rounds allow, widens those bounds and runs both again from the best point.
/// @param samples the sample function; empty: simulations of the problem.
/// @param hooks the stop request and a checkpoint's answers: stopped, the
///        outcome has `interrupted` and the history so far.
/// @throws StartFailure if the start fails; UsageError for an unusable normaliser.
OptimizationOutcome RunOptimization(const Problem& problem, const ObjectiveSpec& spec, const DriverPlan& plan,
                                    int threads, const ProgressFn& progress = {}, SampleFunction samples = {},
                                    const DriverHooks& hooks = {});

}  // namespace tra::optimize
