#include "optimize/options.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "base/number.hpp"
#include "base/text.hpp"
#include "model/options.hpp"
#include "optimize/gains.hpp"

namespace tra::optimize {
namespace {

using config::Bounds;
using config::Field;
using config::Fail;

using O = OptimizeOptions;

// optimize.controller: one of the model's controllers (controller.type's
// choices), or empty for the study's controller.type.
config::Option<O> ControllerOption() {
  config::Option<O> o = config::Named<O>("optimize.controller", "-",
                                         "controller to tune; empty: the study's controller.type");
  for (const auto& [name, type] : ControllerChoices()) o.choices += (o.choices.empty() ? "" : "|") + name;
  const std::string choices = o.choices;
  o.set = [choices](O& t, const std::string& v) {
    const std::string w = Trim(v);
    if (w.empty()) {
      t.controller.reset();
      return;
    }
    for (const auto& [name, type] : ControllerChoices())
      if (w == name) {
        t.controller = type;
        return;
      }
    throw std::invalid_argument("optimize.controller must be one of " + choices +
                                " (or empty: the study's controller.type), is '" + v + "'");
  };
  o.get = [](const O& t) { return t.controller ? std::string(ControllerName(*t.controller)) : std::string(); };
  o.json = [get = o.get](const O& t) { return nlohmann::json(get(t)); };
  return o;
}

// A list option whose value, when not empty, may hold no empty item
// ("kP,,kD", "kP,"): a slip that would otherwise vary fewer gains than meant.
config::Option<O> NoEmptyItem(config::Option<O> o) {
  const auto split = o.set;
  o.set = [split, name = o.name](O& t, const std::string& v) {
    if (!Trim(v).empty()) {
      std::string item;
      for (size_t i = 0; i <= v.size(); ++i) {
        if (i == v.size() || v[i] == ',') {
          if (Trim(item).empty())
            throw std::invalid_argument(name + " must not hold an empty item (two commas, or one at an end), is '" +
                                        v + "'");
          item.clear();
        } else {
          item += v[i];
        }
      }
    }
    split(t, v);
  };
  return o;
}

const std::vector<std::pair<std::string, Trade>>& TradeChoices() {
  static const std::vector<std::pair<std::string, Trade>> choices = {{"effort", Trade::kEffort}, {"tv_u", Trade::kTvU}};
  return choices;
}

std::vector<config::Option<O>> Objective() {
  using config::Real;
  auto scenarios = config::List<O>("optimize.scenarios", "-",
                                   "study files, comma-separated; each gives everything but [controller], which is "
                                   "the study's; relative paths: to the study file when given there, else to the "
                                   "working folder; empty: studies/case1.ini, studies/case2.ini",
                                   Field(&O::scenarios));
  scenarios.path = config::PathKind::kFileList;
  auto uncertain = config::Text<O>(
      "optimize.uncertain", "-",
      "robust objective: a study file whose [uncertain] section (as in tra montecarlo) is sampled "
      "optimize.uncertain_samples times per scenario; every candidate gets the same samples and noise (common random "
      "numbers); empty: the nominal scenarios",
      Field(&O::uncertain));
  uncertain.path = config::PathKind::kFile;
  return {
      uncertain,
      config::Integer<O, long>("optimize.uncertain_samples", "-", "M samples of the uncertain inputs per scenario",
                               Field(&O::uncertain_samples), Bounds::AtLeast(1)),
      config::Choice<O, montecarlo::Sampling>("optimize.uncertain_sampling", "sampler of the uncertain inputs",
                                              Field(&O::uncertain_sampling), montecarlo::SamplingChoices()),
      config::Integer<O, long>("optimize.uncertain_seed", "-",
                               "seed of the uncertain samples; the noise of seed k of sample d is the Monte Carlo's "
                               "run noise seed of (uncertain_seed + k, d)",
                               Field(&O::uncertain_seed), Bounds::NonNegative()),
      config::Text<O>("optimize.fail_if", "-",
                      "with optimize.uncertain: a sample fails when any clause holds (as mc.fail_if, e.g. "
                      "max_abs_phi_deg > 30) or its simulation fails",
                      Field(&O::fail_if)),
      config::OptionalReal<O>("optimize.max_fail_probability", "-",
                              "chance constraint: the fraction of samples that fail optimize.fail_if <= this (none = off)",
                              Field(&O::max_fail_probability), Bounds::NonNegative().AtMost(1)),
      ControllerOption(),
      NoEmptyItem(config::List<O>("optimize.params", "-",
                                  "gains to vary, comma-separated (kP,kI,kD | k1,k2,C,Gamma,gamma); empty: every gain "
                                  "that acts on the law (gamma only with adaptation=gradient, Gamma only with "
                                  "switching=sat)",
                                  Field(&O::params))),
      scenarios,
      config::Integer<O, long>("optimize.seeds", "-",
                               "K noise seeds per scenario: sensor.seed, sensor.seed+1, ..., the same for every "
                               "candidate (common random numbers); at most 10000 (each is a simulation per "
                               "scenario and evaluation)",
                               Field(&O::seeds), Bounds::Closed(1, 10000)),
      Real<O>("optimize.w_rmse", "-", "weight of RMSE/RMSE0 in J", Field(&O::w_rmse), Bounds::Closed(0, 1e6)),
      Real<O>("optimize.w_effort", "-", "weight of effort/effort0 in J", Field(&O::w_effort), Bounds::Closed(0, 1e6)),
      Real<O>("optimize.w_tv", "-",
              "weight of tv_u/tv_u0 (chattering: sensor noise passed to the actuator) in J; the default keeps the "
              "default optimum from chattering (docs/commands.md: Choosing w_tv)",
              Field(&O::w_tv), Bounds::Closed(0, 1e6)),
      Real<O>("optimize.chatter_ratio", "-",
              "warn (terminal, result.json, report) when the best gains' mean tv_u exceeds this times the start's",
              Field(&O::chatter_ratio), Bounds::Positive()),
      config::Choice<O, Statistic>(
          "optimize.statistic", "how J combines the samples (the robust statistic over uncertain samples x scenarios x seeds): mean, mean + std_k*std, quantile (quantile_q) or worst", Field(&O::statistic),
          {{"mean", Statistic::kMean},
           {"mean_std", Statistic::kMeanStd},
           {"worst", Statistic::kWorst},
           {"quantile", Statistic::kQuantile}}),
      Real<O>("optimize.std_k", "-", "k of statistic = mean_std", Field(&O::std_k), Bounds::Closed(0, 1e3)),
      Real<O>("optimize.quantile_q", "-", "q of statistic = quantile (e.g. 0.9: the cost 90 % of the samples stay below)",
              Field(&O::quantile_q), Bounds::NonNegative().AtMost(1)),
      config::Choice<O, Normalization>("optimize.normalize",
                                       "normaliser of each term: the start's mean over the sample's scenario "
                                       "(scenario) or over the whole set (set)",
                                       Field(&O::normalize),
                                       {{"scenario", Normalization::kScenario}, {"set", Normalization::kSet}}),
  };
}

std::vector<config::Option<O>> Constraints() {
  using config::OptionalReal;
  return {
      OptionalReal<O>("optimize.max_overshoot_pct", "%",
                      "constraint: overshoot_pct <= this in every constant-reference scenario and seed (none = off)",
                      Field(&O::max_overshoot_pct), Bounds::NonNegative()),
      OptionalReal<O>("optimize.max_saturated_fraction", "-",
                      "constraint: saturated_fraction <= this in every scenario and seed (none = off)",
                      Field(&O::max_saturated_fraction), Bounds::NonNegative().Below(1)),
      OptionalReal<O>("optimize.max_abs_u", "rad/s^2",
                      "constraint: max_abs_u <= this in every scenario and seed (none = off)", Field(&O::max_abs_u),
                      Bounds::Positive()),
      OptionalReal<O>("optimize.max_tv_u", "rad/s^2",
                      "constraint: tv_u (total variation of the command) <= this in every scenario and seed (none = off)",
                      Field(&O::max_tv_u), Bounds::Positive()),
      OptionalReal<O>("optimize.max_mean_effort", "rad^2/s^3",
                      "constraint: the mean effort over all scenarios and seeds <= this (none = off)",
                      Field(&O::max_mean_effort), Bounds::Positive()),
      OptionalReal<O>("optimize.min_gain_margin_db", "dB",
                      "constraint: the upper gain margin of the loop linearised at each scenario's operating point "
                      "(as tra linearize: the end of the scenario's simulation, first noise seed) >= this; a loop "
                      "that is unstable or has no linearisation there breaks it (none = off)",
                      Field(&O::min_gain_margin_db), Bounds::Positive()),
      OptionalReal<O>("optimize.min_phase_margin_deg", "deg",
                      "constraint: the phase margin of the loop linearised at each scenario's operating point >= "
                      "this (none = off)",
                      Field(&O::min_phase_margin_deg), Bounds::Positive().Below(180)),
      config::Real<O>("optimize.constraint_tol", "-",
                      "tolerance of every constraint, in its scaled units (violation / max(limit, unit))",
                      Field(&O::constraint_tol), Bounds::NonNegative()),
  };
}

std::vector<config::Option<O>> Algorithm() {
  using config::Integer;
  using config::Real;
  return {
      config::Text<O>("optimize.algorithm", "-",
                      "NLopt algorithm by name, e.g. LN_BOBYQA, LN_COBYLA, GN_DIRECT_L, GN_ISRES",
                      Field(&O::algorithm)),
      config::Text<O>("optimize.local_algorithm", "-",
                      "subsidiary of MLSL/AUGLAG and the polish after a global algorithm; auto: LN_BOBYQA, or "
                      "LN_COBYLA when there are constraints and the main algorithm is AUGLAG_EQ or takes no subsidiary",
                      Field(&O::local_algorithm)),
      config::Switch<O>("optimize.polish", "polish a global algorithm's best point with optimize.local_algorithm",
                        Field(&O::polish)),
      Integer<O, long>("optimize.max_evals", "-", "evaluations of the main algorithm (0 = no limit)",
                       Field(&O::max_evals), Bounds::NonNegative()),
      Real<O>("optimize.max_time", "s", "wall time of the main algorithm (0 = no limit)", Field(&O::max_time),
              Bounds::NonNegative()),
      Real<O>("optimize.xtol_rel", "-", "stop when a step changes every gain by less than this, relative (0 = off)",
              Field(&O::xtol_rel), Bounds::NonNegative()),
      Real<O>("optimize.xtol_abs", "gain units", "stop when a step changes every gain by less than this (0 = off)",
              Field(&O::xtol_abs), Bounds::NonNegative()),
      Real<O>("optimize.ftol_rel", "-", "stop when J changes by less than this, relative (0 = off)",
              Field(&O::ftol_rel), Bounds::NonNegative()),
      Real<O>("optimize.ftol_abs", "-", "stop when J changes by less than this (0 = off)", Field(&O::ftol_abs),
              Bounds::NonNegative()),
      Integer<O, long>("optimize.starts", "-",
                       "global phase: run optimize.algorithm from the study's gains and from starts-1 points of a "
                       "scrambled Sobol set in the box (log-spaced for a gain whose bounds span >= 100x), then polish "
                       "the best with optimize.local_algorithm; 1 = one local search from the study's gains",
                       Field(&O::starts), Bounds::AtLeast(1)),
      Integer<O, long>("optimize.start_max_evals", "-", "evaluations per start of optimize.starts (0 = optimize.max_evals)",
                       Field(&O::start_max_evals), Bounds::NonNegative()),
      Integer<O, long>("optimize.polish_max_evals", "-", "evaluations of the polish", Field(&O::polish_max_evals),
                       Bounds::AtLeast(1)),
      Real<O>("optimize.polish_step", "-", "initial step of the polish, as a fraction of each gain's range",
              Field(&O::polish_step), Bounds::Positive().AtMost(0.5)),
      Integer<O, long>("optimize.population", "-", "population of CRS2/ISRES/ESCH/MLSL (0 = NLopt's default)",
                       Field(&O::population), Bounds::Closed(0, 1e6)),
      Integer<O, long>("optimize.nlopt_seed", "-", "seed of NLopt's random numbers (stochastic algorithms)",
                       Field(&O::nlopt_seed), Bounds::NonNegative()),
      Integer<O, long>("optimize.threads", "-",
                       "simulations run at a time within one evaluation (0 = one per hardware thread); results do "
                       "not depend on it",
                       Field(&O::threads), Bounds::Closed(0, 4096)),
      Real<O>("optimize.penalty", "-", "cost of a sample whose simulation fails (and value of its constraints)",
              Field(&O::penalty), Bounds::Positive().AtMost(1e12)),
      Real<O>("optimize.bound_tol", "-",
              "a best gain within this fraction of its range from a bound is flagged as at that bound",
              Field(&O::bound_tol), Bounds::NonNegative().Below(0.5)),
      config::Switch<O>("optimize.validate",
                        "after the search, simulate the start and the best gains on held-out noise seeds (the "
                        "seeds right after the training ones) and test the improvement there",
                        Field(&O::validate)),
      Integer<O, long>("optimize.crosscheck", "-",
                       "when a scenario's sim.method is not CVODE (the default is dopri5): this many of the best "
                       "gains' training samples simulated again with CVODE Adams; their RMSE must agree within "
                       "1e-6 rad and their status exactly, else exit 1 (result.json: crosscheck); 0 = off",
                       Field(&O::crosscheck), Bounds::NonNegative().AtMost(1000000)),
      Integer<O, long>("optimize.validation_samples", "-",
                       "held-out simulations per gain set, spread evenly over the scenarios (0 = 4 x the training "
                       "samples)",
                       Field(&O::validation_samples), Bounds::NonNegative()),
      Real<O>("optimize.widen_bounds", "-",
              "F > 1: a bound the best gain is at moves out (upper x F, lower / F; a lower bound of 0 stays) and the "
              "search runs again from the best point; 1 = off",
              Field(&O::widen_bounds), Bounds::AtLeast(1)),
      Integer<O, long>("optimize.widen_rounds", "-", "re-runs with widened bounds at most (optimize.widen_bounds > 1)",
                       Field(&O::widen_rounds), Bounds::NonNegative()),
  };
}

// optimize.lower.<gain> and optimize.upper.<gain>, in the name order of the
// maps that hold them (so the INI echo lists them as it always did).
std::vector<config::Option<O>> GainBounds() {
  std::vector<const GainSpec*> gains;
  for (const auto& g : Gains()) gains.push_back(&g);
  std::sort(gains.begin(), gains.end(), [](const GainSpec* a, const GainSpec* b) { return a->name < b->name; });
  std::vector<config::Option<O>> out;
  for (const bool lower : {true, false}) {
    for (const GainSpec* g : gains) {
      const std::string which = lower ? "lower" : "upper";
      const std::string name = "optimize." + which + "." + g->name, gain = g->name;
      const auto map = lower ? &O::lower : &O::upper;
      config::Option<O> o;
      o.name = name;
      o.unit = g->unit;
      o.help = which + " bound of controller." + gain;
      o.default_text = FormatDouble(lower ? g->lower : g->upper);
      o.set = [name, gain, map](O& t, const std::string& v) { (t.*map)[gain] = ParseDouble(name, v); };
      o.get = [gain, map](const O& t) {
        const auto it = (t.*map).find(gain);
        return it == (t.*map).end() ? std::string() : FormatDouble(it->second);
      };
      o.json = [gain, map](const O& t) {
        const auto it = (t.*map).find(gain);
        return it == (t.*map).end() ? nlohmann::json(nullptr) : nlohmann::json(it->second);
      };
      o.in_ini = [gain, map](const O& t) { return (t.*map).count(gain) > 0; };
      o.rule = "in [-1e9, 1e9]";  // the gains' own sanity bound (src/model/options.cpp)
      o.check = [name, gain, map](const O& t) {
        const auto it = (t.*map).find(gain);
        if (it != (t.*map).end() && !(std::fabs(it->second) <= 1e9)) Fail(name, "be in [-1e9, 1e9]", it->second);
      };
      out.push_back(o);
    }
  }
  return out;
}

config::OptionTable<O> MakeOptimizeTable() {
  std::vector<config::Option<O>> all;
  for (auto part : {Objective(), Constraints(), Algorithm(), GainBounds()}) all.insert(all.end(), part.begin(), part.end());
  return config::OptionTable<O>(std::move(all));
}

config::OptionTable<ParetoOptions> MakeParetoTable() {
  using P = ParetoOptions;
  using config::Integer;
  using config::Real;
  return config::OptionTable<P>({
      Integer<P, long>("pareto.points", "-", "points of each controller's sweep, from the knee (point 1) to the least "
                       "effort (point N), both included; point 0, the raw least RMSE the knee is found from, is "
                       "written besides (N + 1 points per front)",
                       Field(&P::points), Bounds::Closed(2, 1000)),
      config::List<P>("pareto.controllers", "-", "controllers to trace, comma-separated", Field(&P::controllers)),
      config::Text<P>("pareto.algorithm", "-",
                      "NLopt algorithm of the effort-constrained points (must take constraints)",
                      Field(&P::algorithm)),
      Integer<P, long>("pareto.max_evals", "-", "evaluations per effort-constrained point", Field(&P::max_evals),
                       Bounds::AtLeast(1)),
      Integer<P, long>("pareto.anchor_max_evals", "-",
                       "evaluations of each unconstrained end (least RMSE, least effort)",
                       Field(&P::anchor_max_evals), Bounds::AtLeast(1)),
      Real<P>("pareto.xtol_rel", "-", "xtol_rel per point", Field(&P::xtol_rel), Bounds::NonNegative()),
      Real<P>("pareto.step", "-",
              "initial step of the warm-started points (the knee and the effort-constrained ones), as a fraction of "
              "each gain's range",
              Field(&P::step), Bounds::Positive().AtMost(0.5)),
      Real<P>("pareto.rmse_slack", "-",
              "the front's least-RMSE end: the least effort with mean RMSE within (1 + this) of the least RMSE found",
              Field(&P::rmse_slack), Bounds::NonNegative().Below(1)),
      config::Choice<P, Trade>("pareto.trade",
                               "what the front trades RMSE against: effort (the mean of the integral of u^2) or tv_u "
                               "(the mean total variation of u: the sensor noise passed to the actuator, chattering); "
                               "the sweep bounds its mean over the set",
                               Field(&P::trade), TradeChoices()),
  });
}

void CheckNames(const std::string& option, const std::vector<std::string>& names, bool (*known)(const std::string&),
                const std::string& known_list, const std::string& what) {
  for (size_t i = 0; i < names.size(); ++i) {
    if (!known(names[i]))
      throw config::InvalidOption(option, option + ": unknown " + what + " '" + names[i] + "' (" + known_list + ")");
    for (size_t j = 0; j < i; ++j)
      if (names[i] == names[j])
        throw config::InvalidOption(option, option + ": '" + names[i] + "' is listed twice");
  }
}

bool IsGain(const std::string& name) { return FindGain(name) != nullptr; }
bool IsController(const std::string& name) {
  for (const auto& [known, type] : ControllerChoices())
    if (name == known) return true;
  return false;
}

}  // namespace

const config::OptionTable<OptimizeOptions>& OptimizeTable() {
  static const config::OptionTable<OptimizeOptions> table = MakeOptimizeTable();
  return table;
}

const config::OptionTable<ParetoOptions>& ParetoTable() {
  static const config::OptionTable<ParetoOptions> table = MakeParetoTable();
  return table;
}

std::string StatisticName(Statistic s) {
  switch (s) {
    case Statistic::kMean: return "mean";
    case Statistic::kMeanStd: return "mean_std";
    case Statistic::kWorst: return "worst";
    case Statistic::kQuantile: return "quantile";
  }
  return "";
}

std::string TradeName(Trade trade) {
  for (const auto& [name, value] : TradeChoices())
    if (value == trade) return name;
  return "?";
}

std::string NormalizationName(Normalization n) { return n == Normalization::kScenario ? "scenario" : "set"; }

void OptimizeOptions::Validate() const {
  OptimizeTable().Check(*this);
  CheckNames("optimize.params", params, IsGain,
             "gains: " + GainNames(ControllerType::kPid) + ", " + GainNames(ControllerType::kAismc), "gain");
  if (w_rmse == 0 && w_effort == 0 && w_tv == 0)
    throw config::InvalidOption("optimize.w_rmse",
                                "optimize.w_rmse, optimize.w_effort, optimize.w_tv are all 0: at least one weight "
                                "must be > 0");
  if (max_evals == 0 && max_time == 0 && xtol_rel == 0 && xtol_abs == 0 && ftol_rel == 0 && ftol_abs == 0)
    throw config::InvalidOption("optimize.max_evals",
                                "optimize.max_evals, max_time, xtol_rel, xtol_abs, ftol_rel, ftol_abs are all 0: the "
                                "optimisation would never stop");
  if (max_fail_probability && fail_if.empty())
    throw config::InvalidOption("optimize.max_fail_probability",
                                "optimize.max_fail_probability needs optimize.fail_if (what counts as a failure)");
  if (!fail_if.empty() && uncertain.empty())
    throw config::InvalidOption("optimize.fail_if", "optimize.fail_if needs optimize.uncertain (the samples it counts)");
  for (const auto& [gain, lo] : lower) {
    auto it = upper.find(gain);
    if (it != upper.end() && lo > it->second)
      throw config::InvalidOption("optimize.lower." + gain, "optimize.lower." + gain + " = " + FormatDouble(lo) +
                                                                " is above optimize.upper." + gain + " = " +
                                                                FormatDouble(it->second));
  }
}

namespace {
constexpr const char* kMaxViolation = "optimize.max_violation.";
constexpr const char* kMinRobustness = "optimize.min_robustness.";

bool HasPrefix(const std::string& key, const std::string& prefix) {
  return key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0;
}
}  // namespace

bool RequirementLimitsGroup::Takes(const std::string& key) const {
  return HasPrefix(key, kMaxViolation) || HasPrefix(key, kMinRobustness);
}

void RequirementLimitsGroup::Apply(const config::Setting& setting) {
  const std::string& key = setting.key;
  const double v = ParseDouble(key, setting.value);
  if (HasPrefix(key, kMaxViolation)) {
    if (!(v >= 0 && v <= 1))
      throw config::InvalidOption(key, key + " must be in [0, 1] (the largest fraction of samples that may violate "
                                        "the requirement), is " + Trim(setting.value));
    target_.max_violation[key.substr(std::string(kMaxViolation).size())] = v;
  } else {
    target_.min_robustness[key.substr(std::string(kMinRobustness).size())] = v;
  }
}

std::string RequirementLimitsIni(const OptimizeOptions& options) {
  std::string text;
  for (const auto& [name, p] : options.max_violation) text += "max_violation." + name + " = " + FormatDouble(p) + "\n";
  for (const auto& [name, r] : options.min_robustness) text += "min_robustness." + name + " = " + FormatDouble(r) + "\n";
  return text;
}

void ParetoOptions::Validate() const {
  ParetoTable().Check(*this);
  if (controllers.empty())
    throw config::InvalidOption("pareto.controllers", "pareto.controllers must name at least one controller");
  std::string known;
  for (const auto& [name, type] : ControllerChoices()) known += (known.empty() ? "" : ", ") + name;
  CheckNames("pareto.controllers", controllers, IsController, known, "controller");
}

}  // namespace tra::optimize
