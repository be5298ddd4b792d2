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
#include "config/settings.hpp"
#include "model/params.hpp"
#include "montecarlo/sampler.hpp"

namespace tra::optimize {

/// How the per-sample costs of the scenario set are combined (`optimize.statistic`).
enum class Statistic {
  kMean,     ///< mean over scenarios x seeds
  kMeanStd,  ///< mean + std_k * (population) standard deviation
  kWorst,    ///< the largest
  kQuantile, ///< the quantile_q quantile (linear interpolation between order statistics)
};

/// What each term of J is divided by (`optimize.normalize`).
enum class Normalization {
  kScenario,  ///< the start's mean over the seeds of the sample's own scenario (every scenario weighs the same)
  kSet,       ///< the start's mean over the whole set (large-metric scenarios weigh more)
};

/// The default of optimize.w_tv, chosen by the measurement in docs/commands.md
/// ("Choosing w_tv"): the least weight of a grid at which neither controller's
/// default optimum raises the mean TV(u) above optimize.chatter_ratio (2) times the paper gains'.
constexpr double kDefaultWtv = 0.1;

/// `[optimize]`: the objective, the constraints, the algorithm and its stopping rules.
struct OptimizeOptions {
  std::optional<ControllerType> controller;  ///< `optimize.controller` pid|aismc; none: the study's controller.type
  std::vector<std::string> params;      ///< `optimize.params`; empty: every gain that acts on the law
  std::map<std::string, double> lower;  ///< `optimize.lower.<gain>`, only those given
  std::map<std::string, double> upper;  ///< `optimize.upper.<gain>`, only those given
  std::vector<std::string> scenarios;   ///< `optimize.scenarios` study files; empty: studies/case1.ini, case2.ini
  long seeds = 4;                       ///< `optimize.seeds` K: seeds sensor.seed .. sensor.seed + K - 1 of each scenario
  double w_rmse = 1.0;                  ///< `optimize.w_rmse`
  double w_effort = 0.0;                ///< `optimize.w_effort`
  /// `optimize.w_tv`: the default keeps the optimum from chattering (docs/commands.md, "Choosing w_tv").
  double w_tv = kDefaultWtv;
  Statistic statistic = Statistic::kMean;           ///< `optimize.statistic`
  double std_k = 1.0;                               ///< `optimize.std_k` k of mean + k std
  double quantile_q = 0.9;                          ///< `optimize.quantile_q` q of statistic = quantile
  Normalization normalize = Normalization::kScenario;  ///< `optimize.normalize`
  std::optional<double> max_overshoot_pct;       ///< `optimize.max_overshoot_pct` [%], per constant-reference scenario
  std::optional<double> max_saturated_fraction;  ///< `optimize.max_saturated_fraction` [-], per scenario
  std::optional<double> max_abs_u;               ///< `optimize.max_abs_u` [rad/s^2], per scenario
  std::optional<double> max_tv_u;                ///< `optimize.max_tv_u` [rad/s^2], per scenario
  std::optional<double> max_mean_effort;         ///< `optimize.max_mean_effort` [rad^2/s^3], mean over the set
  std::optional<double> min_gain_margin_db;      ///< `optimize.min_gain_margin_db` [dB], per scenario (tra linearize)
  std::optional<double> min_phase_margin_deg;    ///< `optimize.min_phase_margin_deg` [deg], per scenario (tra linearize)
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
  long starts = 1;                      ///< `optimize.starts`: local searches, from the study's gains and starts-1 Sobol points
  long start_max_evals = 0;             ///< `optimize.start_max_evals` per start; 0 = optimize.max_evals
  long polish_max_evals = 500;          ///< `optimize.polish_max_evals`
  double polish_step = 0.05;            ///< `optimize.polish_step`: the polish's initial step, fraction of each range
  long population = 0;                  ///< `optimize.population` of CRS/ISRES/ESCH/MLSL; 0 = NLopt's default
  long nlopt_seed = 1;                  ///< `optimize.nlopt_seed` of the stochastic algorithms
  long threads = 0;                     ///< `optimize.threads`; 0 = one per hardware thread
  double penalty = 1000.0;              ///< `optimize.penalty`: the cost of a failed sample
  double bound_tol = 0.01;              ///< `optimize.bound_tol`: a gain this close to a bound (fraction of its range) is flagged
  double widen_bounds = 1.0;            ///< `optimize.widen_bounds` F: a flagged bound is moved out by F and the search re-run; 1 = off
  long widen_rounds = 2;                ///< `optimize.widen_rounds`: at most this many re-runs with widened bounds
  std::string uncertain;                ///< `optimize.uncertain`: a study file whose [uncertain] section is sampled; empty: nominal
  long uncertain_samples = 16;          ///< `optimize.uncertain_samples` M per scenario, the same for every candidate
  montecarlo::Sampling uncertain_sampling = montecarlo::Sampling::kSobol;  ///< `optimize.uncertain_sampling`
  long uncertain_seed = 1;              ///< `optimize.uncertain_seed`: the sampler's and the noise seeds' base
  std::string fail_if;                  ///< `optimize.fail_if`: a sample fails when a clause holds (as mc.fail_if)
  std::optional<double> max_fail_probability;  ///< `optimize.max_fail_probability`: chance constraint on fail_if
  /// `optimize.max_violation.NAME` P in [0, 1]: the fraction of samples whose run violates requirement NAME
  /// (rho < 0, or the run did not complete) is at most P.
  std::map<std::string, double> max_violation;
  /// `optimize.min_robustness.NAME` r: every sample's rho of requirement NAME is at least r.
  std::map<std::string, double> min_robustness;
  bool validate = true;                 ///< `optimize.validate`: evaluate start and best on a held-out set afterwards
  long crosscheck = 4;                  ///< `optimize.crosscheck`: best-gain samples re-simulated with CVODE (method not CVODE)
  long validation_samples = 0;          ///< `optimize.validation_samples` per gain set; 0 = 4 x the training samples
  double chatter_ratio = 2.0;           ///< `optimize.chatter_ratio`: warn when the best's mean tv_u exceeds this times the start's

  /// Checks each option and the rules between them.
  /// @throws config::InvalidOption "optimize.NAME must ..., is VALUE".
  void Validate() const;
};

/// The keys optimize.max_violation.NAME and optimize.min_robustness.NAME (NAME: a requirement of the study's
/// [requirements], checked against them by PrepareStudy), set on `target`; a later setting of a key replaces
/// the earlier one.
class RequirementLimitsGroup : public config::Group {
 public:
  explicit RequirementLimitsGroup(OptimizeOptions& target) : target_(target) {}
  std::vector<std::string> Keys() const override { return {}; }  // open-ended: any NAME
  bool Takes(const std::string& key) const override;
  /// @throws std::invalid_argument naming the key: not a number, P outside [0, 1], r not finite.
  void Apply(const config::Setting& setting) override;

 private:
  OptimizeOptions& target_;
};

/// The [optimize] lines "max_violation.NAME = P" and "min_robustness.NAME = r" of `options` (each ending in a
/// newline, in name order), "" when none: they read back through RequirementLimitsGroup.
std::string RequirementLimitsIni(const OptimizeOptions& options);

/// What a front trades RMSE against (`pareto.trade`).
enum class Trade {
  kEffort,  ///< the mean effort, the integral of u^2
  kTvU,     ///< the mean total variation of u (chattering)
};
/// "effort", "tv_u".
std::string TradeName(Trade trade);

/// `[pareto]`: the RMSE-effort front by an epsilon-constraint sweep.
struct ParetoOptions {
  long points = 15;                     ///< `pareto.points` per controller, from the knee to the least effort; the raw least RMSE besides
  std::vector<std::string> controllers = {"pid", "aismc"};  ///< `pareto.controllers`
  std::string algorithm = "LN_COBYLA";  ///< `pareto.algorithm` of the constrained points (must take constraints)
  long max_evals = 100;                 ///< `pareto.max_evals` per constrained point
  long anchor_max_evals = 300;          ///< `pareto.anchor_max_evals` of the two unconstrained ends
  double xtol_rel = 1e-3;               ///< `pareto.xtol_rel` per point
  double step = 0.05;                   ///< `pareto.step`: initial step of the warm-started points, fraction of each range
  double rmse_slack = 2e-3;             ///< `pareto.rmse_slack`: the least-RMSE end is the least effort within this of the least RMSE
  Trade trade = Trade::kEffort;         ///< `pareto.trade`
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
