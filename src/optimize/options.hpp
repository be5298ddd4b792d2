// The options of `tra optimize` and `tra pareto`: the [optimize] and
// [pareto] sections of a study file, also `--optimize.key=value` and
// `--pareto.key=value` on the command line, each declared once in its table
// (unit, default, rule, help); the resolved values are written back as an
// INI section that reads back to the same options.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "config/option.hpp"

namespace tra::optimize {

/// How the per-sample costs of the scenario set are combined (`optimize.statistic`).
enum class Statistic {
  kMean,     ///< mean over scenarios x seeds
  kMeanStd,  ///< mean + std_k * (population) standard deviation
  kWorst,    ///< the largest
};

/// What each term of J is divided by (`optimize.normalize`).
enum class Normalization {
  kScenario,  ///< the start's mean over the seeds of the sample's own scenario (every scenario weighs the same)
  kSet,       ///< the start's mean over the whole set (large-metric scenarios weigh more)
};

/// `[optimize]`: the objective, the constraints, the algorithm and its stopping rules.
struct OptimizeOptions {
  std::string controller;               ///< `optimize.controller` pid|aismc; empty: the study's controller.type
  std::vector<std::string> params;      ///< `optimize.params`; empty: every gain that acts on the law
  std::map<std::string, double> lower;  ///< `optimize.lower.<gain>`, only those given
  std::map<std::string, double> upper;  ///< `optimize.upper.<gain>`, only those given
  std::vector<std::string> scenarios;   ///< `optimize.scenarios` study files; empty: studies/case1.ini, case2.ini
  long seeds = 4;                       ///< `optimize.seeds` K: seeds sensor.seed .. sensor.seed + K - 1 of each scenario
  double w_rmse = 1.0;                  ///< `optimize.w_rmse`
  double w_effort = 0.0;                ///< `optimize.w_effort`
  double w_tv = 0.0;                    ///< `optimize.w_tv`
  Statistic statistic = Statistic::kMean;           ///< `optimize.statistic`
  double std_k = 1.0;                               ///< `optimize.std_k` k of mean + k std
  Normalization normalize = Normalization::kScenario;  ///< `optimize.normalize`
  std::optional<double> max_overshoot_pct;       ///< `optimize.max_overshoot_pct` [%], per constant-reference scenario
  std::optional<double> max_saturated_fraction;  ///< `optimize.max_saturated_fraction` [-], per scenario
  std::optional<double> max_abs_u;               ///< `optimize.max_abs_u` [rad/s^2], per scenario
  std::optional<double> max_mean_effort;         ///< `optimize.max_mean_effort` [rad^2/s^3], mean over the set
  double constraint_tol = 1e-6;         ///< `optimize.constraint_tol`, in the constraints' scaled units
  std::string algorithm = "LN_BOBYQA";  ///< `optimize.algorithm`, an NLopt name
  std::string local_algorithm = "auto"; ///< `optimize.local_algorithm`: MLSL/AUGLAG's subsidiary and the polish
  bool polish = true;                   ///< `optimize.polish` after a global algorithm
  long max_evals = 2000;                ///< `optimize.max_evals` of the main algorithm; 0 = no limit
  double max_time = 0.0;                ///< `optimize.max_time` [s] of the main algorithm; 0 = no limit
  double xtol_rel = 1e-4;               ///< `optimize.xtol_rel`; 0 = off
  double xtol_abs = 0.0;                ///< `optimize.xtol_abs` (all gains); 0 = off
  double ftol_rel = 0.0;                ///< `optimize.ftol_rel`; 0 = off
  double ftol_abs = 0.0;                ///< `optimize.ftol_abs`; 0 = off
  long polish_max_evals = 500;          ///< `optimize.polish_max_evals`
  double polish_step = 0.05;            ///< `optimize.polish_step`: the polish's initial step, fraction of each range
  long population = 0;                  ///< `optimize.population` of CRS/ISRES/ESCH/MLSL; 0 = NLopt's default
  long nlopt_seed = 1;                  ///< `optimize.nlopt_seed` of the stochastic algorithms
  long threads = 0;                     ///< `optimize.threads`; 0 = one per hardware thread
  double penalty = 1000.0;              ///< `optimize.penalty`: the cost of a failed sample

  /// Checks each option and the rules between them.
  /// @throws config::InvalidOption "optimize.NAME must ..., is VALUE".
  void Validate() const;
};

/// `[pareto]`: the RMSE-effort front by an epsilon-constraint sweep.
struct ParetoOptions {
  long points = 15;                     ///< `pareto.points` per controller, both ends included
  std::vector<std::string> controllers = {"pid", "aismc"};  ///< `pareto.controllers`
  std::string algorithm = "LN_COBYLA";  ///< `pareto.algorithm` of the constrained points (must take constraints)
  long max_evals = 100;                 ///< `pareto.max_evals` per constrained point
  long anchor_max_evals = 300;          ///< `pareto.anchor_max_evals` of the two unconstrained ends
  double xtol_rel = 1e-3;               ///< `pareto.xtol_rel` per point
  double step = 0.05;                   ///< `pareto.step`: initial step of the warm-started points, fraction of each range
  double rmse_slack = 2e-3;             ///< `pareto.rmse_slack`: the least-RMSE end is the least effort within this of the least RMSE
  void Validate() const;
};

/// The [optimize] keys, optimize.lower.<gain> and optimize.upper.<gain> included.
const config::OptionTable<OptimizeOptions>& OptimizeTable();
/// The [pareto] keys.
const config::OptionTable<ParetoOptions>& ParetoTable();

/// "mean", "mean_std", "worst" / "scenario", "set".
std::string StatisticName(Statistic s);
std::string NormalizationName(Normalization n);

}  // namespace tra::optimize
