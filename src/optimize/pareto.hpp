// The RMSE-effort trade-off of a controller by an epsilon-constraint sweep:
// the least-RMSE gains (then the least effort that keeps that RMSE, the
// "knee"), the least-effort gains, and between them the least RMSE under
// mean effort <= epsilon for epsilon stepping down from the knee to the
// least effort, each point warm-started from its neighbour.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "optimize/convergence.hpp"
#include "optimize/driver.hpp"
#include "optimize/objective.hpp"
#include "optimize/options.hpp"
#include "optimize/problem.hpp"

namespace tra::optimize {

struct ParetoPoint {
  long index = 0;         ///< 0 (the raw least RMSE), then 1 .. points from the knee to the least effort
  std::string kind;       ///< min_rmse | knee | epsilon | min_effort (min_tv_u with pareto.trade = tv_u)
  double epsilon = 0;     ///< the mean-effort limit (the anchors: their own effort)
  std::vector<double> x;  ///< the gains
  ScenarioSummary set{};  ///< means over the set (rmse_rad, effort, tv_u), maxima (max_abs_u, saturated_fraction)
  /// The least and the largest over the noise seeds of the mean RMSE over the
  /// scenarios (and uncertain samples) with that seed [rad]: the spread the
  /// seeds alone give (equal to set.rmse_rad with one seed; NaN if a sample failed).
  double rmse_seed_lo = 0, rmse_seed_hi = 0;
  bool feasible = false;  ///< every constraint met, no failed sample
  bool dominated = false; ///< another feasible point of the same front has no more effort and no more RMSE
  /// The index of the dominating point of least cost (the first in sweep order
  /// on a tie), -1 if none: a point's search that stopped (NLopt's stop reason,
  /// e.g. MAXEVAL_REACHED) before a point of the sweep found less of both.
  long dominated_by = -1;
  std::string result;     ///< NLopt's stop reason
  long evaluations = 0;   ///< NLopt's objective calls for this point
  long history_index = -1;
  StageConvergence convergence;  ///< its stage: the stop reason and whether its best J still fell at the end
};

struct ParetoFront {
  ControllerType controller = ControllerType::kAismc;
  Problem problem;
  /// In sweep order: min_rmse (index 0, reported besides the requested
  /// points), then the pareto.points requested: knee, epsilon..., min_effort.
  std::vector<ParetoPoint> points;
  Evaluation start;                 ///< the study's gains
  ScenarioSummary start_set{};
  double wall_s = 0;
  long evaluations = 0, computed = 0;
  long answered = 0;  ///< of `computed`, those answered from a checkpoint (--resume): wall_s is this run's alone
  int threads = 1;
  std::string algorithm, unconstrained_algorithm;
  bool tv = false;  ///< the front trades RMSE against the mean TV(u) (pareto.trade = tv_u), not the mean effort
  int interrupted = 0;              ///< the signal that stopped the sweep (DriverHooks::stop); then points is partial
  std::vector<Evaluation> history;  ///< every evaluation of the sweep, the start first (for a checkpoint)

  /// The front's horizontal axis of a point: its mean effort, or its mean tv_u.
  double Cost(const ScenarioSummary& s) const { return tv ? s.tv_u : s.effort; }

  /// The feasible non-dominated points, by increasing effort.
  std::vector<const ParetoPoint*> Front() const;
  /// The front's RMSE [rad] at cost E (Cost: mean effort or mean tv_u) by
  /// linear interpolation between its points; NaN outside [its least, its largest cost].
  double RmseAt(double cost) const;
};

/// What pareto.points counts and what the other points of a front are
/// (pareto.json: points_note); `cost` names the front's axis ("effort", "TV(u)").
std::string PointsNote(long points, const std::string& cost);

/// The least and the largest over the noise seeds of the mean RMSE [rad] of
/// the samples with that seed (ParetoPoint::rmse_seed_lo/hi); NaN if one failed.
void SeedRange(const Problem& problem, const Evaluation& e, double& lo, double& hi);

/// "" for a front traced whole by this run; else "; N of them answered from the checkpoint
/// of the interrupted sweep: the time is this run's alone", beside a front's wall time.
std::string ResumedNote(long answered);

/// Traces the front of problem.controller. The objective is the mean RMSE over
/// the set (normalised by the start's: normalize = set), the user's constraints
/// (options.max_*) hold at every point, and epsilon bounds the mean effort.
/// @param samples empty: simulations.
ParetoFront TraceFront(Problem problem, const OptimizeOptions& options, const ParetoOptions& pareto, int threads,
                       const ProgressFn& progress = {}, SampleFunction samples = {}, const DriverHooks& hooks = {});

/// One row of the comparison at equal effort: the effort and each front's RMSE there.
struct EqualEffort {
  double effort;
  std::vector<double> rmse_rad;  ///< per front, NaN outside its range
};

/// `n` efforts evenly spread over the range every front covers (empty if they do not overlap).
std::vector<EqualEffort> CompareAtEqualEffort(const std::vector<ParetoFront>& fronts, int n);

/// front.csv: one row per point of every front.
std::string FrontCsv(const std::vector<ParetoFront>& fronts);

/// pareto.json: settings, every point, the starts, the comparison.
nlohmann::json ParetoJson(const std::vector<ParetoFront>& fronts, const std::vector<EqualEffort>& comparison,
                          const ParetoOptions& pareto);

}  // namespace tra::optimize
