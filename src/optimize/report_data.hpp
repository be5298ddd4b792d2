// What the optimisation report (reports/optimisation/README.md) reads: the
// result files of the commands it brings together, each parsed once into
// typed structs (nlohmann from_json): result.json of `tra optimize`,
// pareto.json of `tra pareto`, summary.json of the `tra montecarlo` runs of
// gain sets. A number a file holds as null (not finite) reads as NaN.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace tra::optimize {

/// A summary's value at the start and at the best gains, and the change in percent.
struct Change {
  double start = 0, best = 0, change_pct = 0;
};

/// The change of the three metrics of J from the start to the best gains (result.json: improvement.<scenario>).
struct MetricChanges {
  Change rmse_rad, effort, tv_u;
};

/// One scenario's stability margins of a gain set (result.json: margins.start[s], margins.best[s]).
struct MarginsDoc {
  std::string scenario;
  bool linearised = false;
  std::string reason;  ///< why not, when not linearised
  bool stable = false;
  std::optional<double> gain_margin_db, phase_margin_deg, delay_margin_s;  ///< empty: unbounded
  std::optional<double> lower_gain_margin_db;                             ///< empty: none
  std::optional<double> effectiveness_lower, effectiveness_upper;         ///< the stable range; upper empty: unbounded
  bool conditionally_stable = false;  ///< stable only above an effectiveness > 0
  double peak_sensitivity = 0;
};

/// One NLopt stage (result.json: stages[]).
struct StageDoc {
  std::string phase, algorithm, result;
  long evaluations = 0;
  double wall_time_s = 0;
};

/// A gain's bounds (result.json and pareto.json: bounds.<gain>).
struct BoundsDoc {
  double lower = 0, upper = 0;
  std::string unit;
  std::string best_flag;  ///< result.json: "at upper bound", "near lower bound" or ""
};

/// A bound moved by optimize.widen_bounds (result.json: widened_bounds[]).
struct WidenedDoc {
  long round = 0;
  std::string gain, side;
  double from = 0, to = 0;
};

/// A scenario of the set (result.json: scenarios[]).
struct ScenarioDoc {
  std::string name;
  std::vector<long> seeds;
  double t_end = 0;
  std::string method;  ///< empty in a result.json that did not record it
};

/// result.json of `tra optimize`: what the report states of one optimisation.
struct OptimizeResultDoc {
  std::string controller;          ///< pid | aismc
  std::vector<std::string> gains;  ///< the names, in the order optimised
  std::map<std::string, double> start_gains, best_gains;
  double start_J = 0, best_J = 0;
  bool best_feasible = false;
  struct Chattering {
    bool warning = false;
    double tv_u_ratio = 0, limit = 0;
  };
  std::optional<Chattering> chattering;
  struct Global {
    long starts = 0, distinct_optima = 0;
    double J_best_optimum = 0, J_worst_optimum = 0;
  };
  std::optional<Global> global;
  struct Validation {
    long samples = 0;
    double J_start = 0, J_best = 0, train_J_start = 0, train_J_best = 0;
    double mean_cost_difference = 0, ci_low = 0, ci_high = 0;
    bool validated = false;
  };
  std::optional<Validation> validation;
  struct Objective {
    std::string statistic, normalize;
    double std_k = 1, w_rmse = 1, w_effort = 0, w_tv = 0;
    long samples = 0;
  } objective;
  std::vector<ScenarioDoc> scenarios;
  struct Plan {
    std::string main_algorithm, polish_algorithm;  ///< polish: empty when none
    double xtol_rel = 0;
    long max_evals = 0;         ///< per local search of the main phase
    long polish_max_evals = 0;  ///< of the polish; 0 without one
  } plan;
  /// Everything that defines the design but its budget (controller, gains, start, scenarios, objective,
  /// uncertain set, algorithms and tolerances, starts), as one string: two results with the same key are one
  /// design searched with different budgets.
  std::string design_key;
  std::map<std::string, BoundsDoc> bounds;
  std::vector<WidenedDoc> widened;
  std::vector<std::pair<std::string, MetricChanges>> improvement;  ///< per scenario, in name order
  MetricChanges set_improvement;                                   ///< the means over the set
  std::vector<MarginsDoc> start_margins, best_margins;              ///< per scenario; empty when not computed
  std::vector<StageDoc> stages;
  std::optional<bool> converged;  ///< result.json: converged; none for a result.json written before it
  std::string convergence;       ///< convergence.text: "converged" or which stage ran out of budget with J still falling
  long evaluations = 0, simulations = 0, failed_evaluations = 0;
  double wall_time_s = 0, validation_wall_time_s = 0;
  int threads = 1;
  double evaluations_per_second = 0, simulations_per_second = 0;
  struct Uncertain {
    std::string file, sampling;
    long samples_per_scenario = 0, seeds_per_sample = 0;
    std::vector<std::string> inputs;  ///< the options sampled
  };
  std::optional<Uncertain> uncertain;
  struct Crosscheck {
    long samples = 0;
    double rmse_rad = 0;
    bool passed = false;
  };
  std::optional<Crosscheck> crosscheck;
};

/// One point of a front (pareto.json: fronts[].points[]).
struct FrontPointDoc {
  long point = 0;
  std::string kind;  ///< min_rmse | knee | epsilon | min_effort | min_tv_u
  double epsilon = 0;
  bool feasible = false, dominated = false;
  long dominated_by = -1;  ///< the point that dominates it; -1 if none or not recorded
  std::map<std::string, double> gains;
  double rmse_deg = 0, effort = 0, tv_u = 0;
  double seed_lo_deg = 0, seed_hi_deg = 0;  ///< the range over the noise seeds; NaN when not known
  bool converged = true;      ///< its stage did not run out of budget with J still falling (true when not recorded)
  std::string convergence;    ///< NLopt's stop reason, and the fall of J over the last evaluations when not converged
};

/// A controller's front (pareto.json: fronts[]).
struct FrontDoc {
  std::string controller;
  std::map<std::string, BoundsDoc> bounds;
  std::vector<std::string> scenarios;  ///< names
  long seeds = 1;
  std::string algorithm, unconstrained_algorithm;
  std::map<std::string, double> start_gains;
  double start_rmse_deg = 0, start_effort = 0, start_tv_u = 0;
  std::vector<FrontPointDoc> points;
  long evaluations = 0;
  double wall_time_s = 0;
  int threads = 1;
};

/// A row of the comparison at equal effort (or TV(u)): the cost and each front's RMSE there [deg].
struct EqualCostRow {
  double cost = 0;
  double pid_rmse_deg = 0, aismc_rmse_deg = 0;
};

/// pareto.json of `tra pareto`.
struct ParetoDoc {
  std::string trade = "effort";  ///< what the fronts trade RMSE against: effort | tv_u
  std::string method;
  long points_per_controller = 0;
  std::string points_note;  ///< what pareto.points counts (empty in a pareto.json written before it)
  std::vector<FrontDoc> fronts;
  std::vector<EqualCostRow> equal;  ///< at equal effort, or at equal TV(u) with trade = tv_u
  bool tv() const { return trade == "tv_u"; }
  /// The front of `controller`, or null.
  const FrontDoc* Front(const std::string& controller) const;
};

/// One controller of a `tra montecarlo` summary.json of a gain set.
struct HeldOutControllerDoc {
  double rmse_mean = 0, rmse_p50 = 0, rmse_p95 = 0;
  /// Loss of control (summary.json lost_control: docs/model.md section 11) with its Wilson 95 % interval;
  /// from a summary without it, the failure of mc.fail_if.
  double fail_probability = 0, fail_lo = 0, fail_hi = 0;
  double tv_mean = 0, effort_mean = 0;
};

/// summary.json of a `tra montecarlo` run of one gain set.
struct HeldOutSummaryDoc {
  std::string title;  ///< the gain set (mc.title)
  long runs = 0;
  std::string study_file, sampling;
  long seed = 0;
  std::vector<std::string> fail_if;
  std::string loss_rule;  ///< lost_control's criterion; empty: loss of control is failing mc.fail_if
  std::map<std::string, double> gains;  ///< the nominal controller's numeric options (kP, ..., Gamma) as run
  std::map<std::string, HeldOutControllerDoc> controllers;
  /// The case: the nominal study but its controller, and the uncertain inputs, as one string (two
  /// folders with the same key ran the same case); empty for a summary without them.
  std::string case_key;
  std::string case_label;  ///< the case in words: its reference ("constant -5 deg", "cosine 5 deg, 1 rad/s")
};

void from_json(const nlohmann::json& j, OptimizeResultDoc& r);
void from_json(const nlohmann::json& j, ParetoDoc& p);
void from_json(const nlohmann::json& j, HeldOutSummaryDoc& s);

/// result.json of each `tra optimize` folder of `dirs`, with the folder's path
/// relative to `readme_dir` (for the report's links).
/// @throws UsageError "--optimized: ..." for a folder without a readable result.json.
std::vector<std::pair<std::string, OptimizeResultDoc>> ReadOptimizeResults(const std::vector<std::string>& dirs,
                                                                         const std::string& readme_dir);

/// summary.json of each `tra montecarlo` folder of `dirs`, with the folder's
/// path relative to `readme_dir`; a summary without a title gets that path as its title.
/// @throws UsageError "OPTION: ..." for a folder without a readable summary.json.
std::vector<std::pair<std::string, HeldOutSummaryDoc>> ReadHeldOutSummaries(const std::vector<std::string>& dirs,
                                                                          const std::string& readme_dir,
                                                                          const std::string& option = "--heldout");

}  // namespace tra::optimize
