#include "optimize/options.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "io/options.hpp"
#include "optimize/gains.hpp"
#include "io/text.hpp"

namespace po = boost::program_options;

namespace tra::optimize {
namespace {

using tra::Trim;

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

[[noreturn]] void Fail(const std::string& name, const std::string& rule, const std::string& value) {
  throw std::invalid_argument(name + " must " + rule + ", is " + value);
}

template <class O>
OptionEntry<O> Real(std::string name, std::string unit, std::string help, double O::*field) {
  OptionEntry<O> e{name, std::move(unit), std::move(help), {}, {}};
  e.set = [name, field](O& o, const std::string& v) { o.*field = ParseDouble(name, v); };
  e.get = [field](const O& o) { return FormatDouble(o.*field); };
  return e;
}

template <class O>
OptionEntry<O> Long(std::string name, std::string unit, std::string help, long O::*field) {
  OptionEntry<O> e{name, std::move(unit), std::move(help), {}, {}};
  e.set = [name, field](O& o, const std::string& v) { o.*field = ParseLong(name, v); };
  e.get = [field](const O& o) { return std::to_string(o.*field); };
  return e;
}

template <class O>
OptionEntry<O> OptionalReal(std::string name, std::string unit, std::string help, std::optional<double> O::*field) {
  OptionEntry<O> e{name, std::move(unit), std::move(help), {}, {}};
  e.set = [name, field](O& o, const std::string& v) {
    if (Trim(v) == "none" || Trim(v).empty())
      (o.*field).reset();
    else
      o.*field = ParseDouble(name, v);
  };
  e.get = [field](const O& o) { return (o.*field) ? FormatDouble(*(o.*field)) : std::string("none"); };
  return e;
}

template <class O>
OptionEntry<O> Text(std::string name, std::string unit, std::string help, std::string O::*field) {
  OptionEntry<O> e{name, std::move(unit), std::move(help), {}, {}};
  e.set = [field](O& o, const std::string& v) { o.*field = Trim(v); };
  e.get = [field](const O& o) { return o.*field; };
  return e;
}

template <class O>
OptionEntry<O> List(std::string name, std::string unit, std::string help, std::vector<std::string> O::*field) {
  OptionEntry<O> e{name, std::move(unit), std::move(help), {}, {}};
  e.set = [field](O& o, const std::string& v) { o.*field = SplitList(v); };
  e.get = [field](const O& o) { return Join(o.*field); };
  return e;
}

template <class O, class Enum>
OptionEntry<O> Choice(std::string name, std::string help, Enum O::*field, std::vector<std::pair<std::string, Enum>> names) {
  std::string choices;
  for (const auto& n : names) choices += (choices.empty() ? "" : "|") + n.first;
  OptionEntry<O> e{name, "-", help + " (" + choices + ")", {}, {}};
  e.set = [name, field, names, choices](O& o, const std::string& v) {
    for (const auto& [text, value] : names) {
      if (Trim(v) == text) {
        o.*field = value;
        return;
      }
    }
    throw std::invalid_argument(name + " must be one of " + choices + ", is '" + v + "'");
  };
  e.get = [field, names](const O& o) {
    for (const auto& [text, value] : names)
      if (o.*field == value) return text;
    return std::string();
  };
  return e;
}

bool IsBoundKey(const std::string& name, std::string& which, std::string& gain) {
  for (const char* prefix : {"optimize.lower.", "optimize.upper."}) {
    const std::string p = prefix;
    if (name.rfind(p, 0) == 0) {
      which = p.substr(9, 5);
      gain = name.substr(p.size());
      return true;
    }
  }
  return false;
}

template <class O>
po::options_description Describe(const char* caption, const std::vector<OptionEntry<O>>& list) {
  po::options_description d(caption, 120, 60);
  const O defaults;
  for (const auto& e : list) {
    std::string help = "[" + e.unit + "] " + e.help;
    const std::string def = e.get(defaults);
    help += " (default: " + (def.empty() ? std::string("see text") : def) + ")";
    d.add_options()(e.name.c_str(), po::value<std::string>()->value_name("X"), help.c_str());
  }
  return d;
}

template <class O>
void ReadInto(const po::variables_map& vm, const std::vector<OptionEntry<O>>& list, O& o) {
  for (const auto& e : list) {
    auto it = vm.find(e.name);
    if (it == vm.end() || it->second.empty()) continue;
    e.set(o, it->second.template as<std::string>());
  }
}

}  // namespace

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    item = Trim(item);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string StatisticName(Statistic s) {
  switch (s) {
    case Statistic::kMean: return "mean";
    case Statistic::kMeanStd: return "mean_std";
    case Statistic::kWorst: return "worst";
  }
  return "";
}

std::string NormalizationName(Normalization n) { return n == Normalization::kScenario ? "scenario" : "set"; }

const std::vector<OptionEntry<OptimizeOptions>>& OptimizeOptionList() {
  using O = OptimizeOptions;
  static const std::vector<OptionEntry<O>> list = {
      Text<O>("optimize.controller", "-",
              "controller to tune, pid|aismc; empty: the study's controller.type", &O::controller),
      List<O>("optimize.params", "-",
              "gains to vary, comma-separated (kP,kI,kD | k1,k2,C,Gamma,gamma); empty: every gain that acts on "
              "the law (gamma only with adaptation=gradient, Gamma only with switching=sat)",
              &O::params),
      List<O>("optimize.scenarios", "-",
              "study files, comma-separated; each gives everything but [controller], which is the study's; "
              "relative paths: to the study file when given there, else to the working folder; "
              "empty: studies/case1.ini, studies/case2.ini",
              &O::scenarios),
      Long<O>("optimize.seeds", "-",
              "K noise seeds per scenario: sensor.seed, sensor.seed+1, ..., the same for every candidate "
              "(common random numbers)",
              &O::seeds),
      Real<O>("optimize.w_rmse", "-", "weight of RMSE/RMSE0 in J", &O::w_rmse),
      Real<O>("optimize.w_effort", "-", "weight of effort/effort0 in J", &O::w_effort),
      Real<O>("optimize.w_tv", "-", "weight of tv_u/tv_u0 (chattering) in J", &O::w_tv),
      Choice<O, Statistic>("optimize.statistic", "how J combines the samples: mean, mean + std_k*std, or worst",
                           &O::statistic,
                           {{"mean", Statistic::kMean}, {"mean_std", Statistic::kMeanStd}, {"worst", Statistic::kWorst}}),
      Real<O>("optimize.std_k", "-", "k of statistic = mean_std", &O::std_k),
      Choice<O, Normalization>(
          "optimize.normalize",
          "normaliser of each term: the start's mean over the sample's scenario (scenario) or over the whole set (set)",
          &O::normalize, {{"scenario", Normalization::kScenario}, {"set", Normalization::kSet}}),
      OptionalReal<O>("optimize.max_overshoot_pct", "%",
                      "constraint: overshoot_pct <= this in every constant-reference scenario and seed (none = off)",
                      &O::max_overshoot_pct),
      OptionalReal<O>("optimize.max_saturated_fraction", "-",
                      "constraint: saturated_fraction <= this in every scenario and seed (none = off)",
                      &O::max_saturated_fraction),
      OptionalReal<O>("optimize.max_abs_u", "rad/s^2",
                      "constraint: max_abs_u <= this in every scenario and seed (none = off)", &O::max_abs_u),
      OptionalReal<O>("optimize.max_mean_effort", "rad^2/s^3",
                      "constraint: the mean effort over all scenarios and seeds <= this (none = off)",
                      &O::max_mean_effort),
      Real<O>("optimize.constraint_tol", "-",
              "tolerance of every constraint, in its scaled units (violation / max(limit, unit))", &O::constraint_tol),
      Text<O>("optimize.algorithm", "-", "NLopt algorithm by name, e.g. LN_BOBYQA, LN_COBYLA, GN_DIRECT_L, GN_ISRES",
              &O::algorithm),
      Text<O>("optimize.local_algorithm", "-",
              "subsidiary of MLSL/AUGLAG and the polish after a global algorithm; auto: LN_BOBYQA, or LN_COBYLA "
              "when there are constraints and the main algorithm is AUGLAG_EQ or takes no subsidiary",
              &O::local_algorithm),
      Choice<O, bool>("optimize.polish", "polish a global algorithm's best point with optimize.local_algorithm",
                      &O::polish, {{"true", true}, {"false", false}}),
      Long<O>("optimize.max_evals", "-", "evaluations of the main algorithm (0 = no limit)", &O::max_evals),
      Real<O>("optimize.max_time", "s", "wall time of the main algorithm (0 = no limit)", &O::max_time),
      Real<O>("optimize.xtol_rel", "-", "stop when a step changes every gain by less than this, relative (0 = off)",
              &O::xtol_rel),
      Real<O>("optimize.xtol_abs", "gain units", "stop when a step changes every gain by less than this (0 = off)",
              &O::xtol_abs),
      Real<O>("optimize.ftol_rel", "-", "stop when J changes by less than this, relative (0 = off)", &O::ftol_rel),
      Real<O>("optimize.ftol_abs", "-", "stop when J changes by less than this (0 = off)", &O::ftol_abs),
      Long<O>("optimize.polish_max_evals", "-", "evaluations of the polish", &O::polish_max_evals),
      Real<O>("optimize.polish_step", "-", "initial step of the polish, as a fraction of each gain's range",
              &O::polish_step),
      Long<O>("optimize.population", "-", "population of CRS2/ISRES/ESCH/MLSL (0 = NLopt's default)", &O::population),
      Long<O>("optimize.nlopt_seed", "-", "seed of NLopt's random numbers (stochastic algorithms)", &O::nlopt_seed),
      Long<O>("optimize.threads", "-",
              "simulations run at a time within one evaluation (0 = one per hardware thread); results do not depend "
              "on it",
              &O::threads),
      Real<O>("optimize.penalty", "-",
              "cost of a sample whose simulation fails (and value of its constraints); finite", &O::penalty),
  };
  return list;
}

const std::vector<OptionEntry<ParetoOptions>>& ParetoOptionList() {
  using O = ParetoOptions;
  static const std::vector<OptionEntry<O>> list = {
      Long<O>("pareto.points", "-", "points of each controller's front, both ends included (>= 2)", &O::points),
      List<O>("pareto.controllers", "-", "controllers to trace, comma-separated", &O::controllers),
      Text<O>("pareto.algorithm", "-", "NLopt algorithm of the effort-constrained points (must take constraints)",
              &O::algorithm),
      Long<O>("pareto.max_evals", "-", "evaluations per effort-constrained point", &O::max_evals),
      Long<O>("pareto.anchor_max_evals", "-", "evaluations of each unconstrained end (least RMSE, least effort)",
              &O::anchor_max_evals),
      Real<O>("pareto.xtol_rel", "-", "xtol_rel per point", &O::xtol_rel),
      Real<O>("pareto.step", "-",
              "initial step of the warm-started points (the knee and the effort-constrained ones), as a fraction of "
              "each gain's range",
              &O::step),
      Real<O>("pareto.rmse_slack", "-",
              "the front's least-RMSE end: the least effort with mean RMSE within (1 + this) of the least RMSE found",
              &O::rmse_slack),
  };
  return list;
}

po::options_description OptimizeOptionsDescription() {
  po::options_description d = Describe("Optimisation options (also INI keys: [optimize] key = value)",
                                       OptimizeOptionList());
  for (const auto& g : Gains()) {
    for (const char* which : {"lower", "upper"}) {
      const bool lower = which[0] == 'l';
      const std::string name = std::string("optimize.") + which + "." + g.name;
      const std::string help = "[" + g.unit + "] " + (lower ? "lower" : "upper") + " bound of controller." + g.name +
                               " (default: " + FormatDouble(lower ? g.lower : g.upper) + ")";
      d.add_options()(name.c_str(), po::value<std::string>()->value_name("X"), help.c_str());
    }
  }
  return d;
}

po::options_description ParetoOptionsDescription() {
  return Describe("Pareto options (also INI keys: [pareto] key = value)", ParetoOptionList());
}

OptimizeOptions ReadOptimizeOptions(const po::variables_map& vm) {
  OptimizeOptions o;
  ReadInto(vm, OptimizeOptionList(), o);
  for (const auto& [name, value] : vm) {
    std::string which, gain;
    if (value.empty() || !IsBoundKey(name, which, gain)) continue;
    if (!FindGain(gain)) continue;  // cannot happen: only known gains are registered
    const double v = ParseDouble(name, value.as<std::string>());
    (which == "lower" ? o.lower : o.upper)[gain] = v;
  }
  o.Validate();
  return o;
}

ParetoOptions ReadParetoOptions(const po::variables_map& vm) {
  ParetoOptions o;
  ReadInto(vm, ParetoOptionList(), o);
  o.Validate();
  return o;
}

void OptimizeOptions::Validate() const {
  if (!controller.empty() && controller != "pid" && controller != "aismc")
    Fail("optimize.controller", "be pid or aismc (or empty: the study's controller.type)", "'" + controller + "'");
  for (const auto& p : params)
    if (!FindGain(p))
      throw std::invalid_argument("optimize.params: unknown gain '" + p + "' (gains: " +
                                  GainNames(ControllerType::kPid) + ", " + GainNames(ControllerType::kAismc) + ")");
  for (size_t i = 0; i < params.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (params[i] == params[j]) throw std::invalid_argument("optimize.params: '" + params[i] + "' is listed twice");
  if (seeds < 1) Fail("optimize.seeds", "be >= 1", std::to_string(seeds));
  const std::pair<const char*, double> weights[] = {
      {"optimize.w_rmse", w_rmse}, {"optimize.w_effort", w_effort}, {"optimize.w_tv", w_tv}};
  for (const auto& [name, w] : weights)
    if (!(w >= 0)) Fail(name, "be >= 0", FormatDouble(w));
  if (w_rmse == 0 && w_effort == 0 && w_tv == 0)
    throw std::invalid_argument(
        "optimize.w_rmse, optimize.w_effort, optimize.w_tv are all 0: at least one weight must be > 0");
  if (!(std_k >= 0)) Fail("optimize.std_k", "be >= 0", FormatDouble(std_k));
  if (max_overshoot_pct && !(*max_overshoot_pct >= 0))
    Fail("optimize.max_overshoot_pct", "be >= 0 (or none)", FormatDouble(*max_overshoot_pct));
  if (max_saturated_fraction && !(*max_saturated_fraction >= 0 && *max_saturated_fraction < 1))
    Fail("optimize.max_saturated_fraction", "be in [0, 1) (or none)", FormatDouble(*max_saturated_fraction));
  if (max_abs_u && !(*max_abs_u > 0)) Fail("optimize.max_abs_u", "be > 0 (or none)", FormatDouble(*max_abs_u));
  if (max_mean_effort && !(*max_mean_effort > 0))
    Fail("optimize.max_mean_effort", "be > 0 (or none)", FormatDouble(*max_mean_effort));
  if (!(constraint_tol >= 0)) Fail("optimize.constraint_tol", "be >= 0", FormatDouble(constraint_tol));
  if (max_evals < 0) Fail("optimize.max_evals", "be >= 0", std::to_string(max_evals));
  if (!(max_time >= 0)) Fail("optimize.max_time", "be >= 0", FormatDouble(max_time));
  const std::pair<const char*, double> tols[] = {{"optimize.xtol_rel", xtol_rel},
                                                 {"optimize.xtol_abs", xtol_abs},
                                                 {"optimize.ftol_rel", ftol_rel},
                                                 {"optimize.ftol_abs", ftol_abs}};
  for (const auto& [name, t] : tols)
    if (!(t >= 0)) Fail(name, "be >= 0", FormatDouble(t));
  if (max_evals == 0 && max_time == 0 && xtol_rel == 0 && xtol_abs == 0 && ftol_rel == 0 && ftol_abs == 0)
    throw std::invalid_argument(
        "optimize.max_evals, max_time, xtol_rel, xtol_abs, ftol_rel, ftol_abs are all 0: the optimisation would "
        "never stop");
  if (polish_max_evals < 1) Fail("optimize.polish_max_evals", "be >= 1", std::to_string(polish_max_evals));
  if (!(polish_step > 0 && polish_step <= 0.5)) Fail("optimize.polish_step", "be in (0, 0.5]", FormatDouble(polish_step));
  if (population < 0) Fail("optimize.population", "be >= 0", std::to_string(population));
  if (nlopt_seed < 0) Fail("optimize.nlopt_seed", "be >= 0", std::to_string(nlopt_seed));
  if (threads < 0) Fail("optimize.threads", "be >= 0", std::to_string(threads));
  if (!(penalty > 0)) Fail("optimize.penalty", "be > 0 and finite", FormatDouble(penalty));
  for (const auto& [gain, lo] : lower) {
    auto it = upper.find(gain);
    if (it != upper.end() && lo > it->second)
      throw std::invalid_argument("optimize.lower." + gain + " = " + FormatDouble(lo) + " is above optimize.upper." +
                                  gain + " = " + FormatDouble(it->second));
  }
}

void ParetoOptions::Validate() const {
  if (points < 2) Fail("pareto.points", "be >= 2", std::to_string(points));
  if (controllers.empty()) throw std::invalid_argument("pareto.controllers must name at least one controller");
  for (size_t i = 0; i < controllers.size(); ++i) {
    if (controllers[i] != "pid" && controllers[i] != "aismc")
      throw std::invalid_argument("pareto.controllers: unknown controller '" + controllers[i] + "' (pid, aismc)");
    for (size_t j = 0; j < i; ++j)
      if (controllers[i] == controllers[j])
        throw std::invalid_argument("pareto.controllers: '" + controllers[i] + "' is listed twice");
  }
  if (max_evals < 1) Fail("pareto.max_evals", "be >= 1", std::to_string(max_evals));
  if (anchor_max_evals < 1) Fail("pareto.anchor_max_evals", "be >= 1", std::to_string(anchor_max_evals));
  if (!(xtol_rel >= 0)) Fail("pareto.xtol_rel", "be >= 0", FormatDouble(xtol_rel));
  if (!(step > 0 && step <= 0.5)) Fail("pareto.step", "be in (0, 0.5]", FormatDouble(step));
  if (!(rmse_slack >= 0 && rmse_slack < 1)) Fail("pareto.rmse_slack", "be in [0, 1)", FormatDouble(rmse_slack));
}

std::string OptimizeIniSection(const OptimizeOptions& options, const std::vector<std::string>& skip) {
  std::ostringstream os;
  os << "[optimize]\n";
  auto skipped = [&](const std::string& n) {
    for (const auto& s : skip)
      if (s == n) return true;
    return false;
  };
  for (const auto& e : OptimizeOptionList()) {
    if (skipped(e.name)) continue;
    os << e.name.substr(9) << " = " << e.get(options) << "\n";
  }
  for (const auto& [gain, v] : options.lower) os << "lower." << gain << " = " << FormatDouble(v) << "\n";
  for (const auto& [gain, v] : options.upper) os << "upper." << gain << " = " << FormatDouble(v) << "\n";
  return os.str();
}

}  // namespace tra::optimize
