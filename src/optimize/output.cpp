#include "optimize/output.hpp"

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <sstream>

#include "base/format.hpp"
#include "base/text.hpp"
#include "io/output.hpp"
#include "model/options.hpp"
#include "base/files.hpp"
#include "sim/simulator.hpp"

using nlohmann::json;

namespace tra::optimize {
namespace {

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

json SummaryJson(const ScenarioSummary& s) {
  return {{"rmse_rad", Num(s.rmse_rad)},
          {"effort", Num(s.effort)},
          {"tv_u", Num(s.tv_u)},
          {"max_abs_u", Num(s.max_abs_u)},
          {"saturated_fraction", Num(s.saturated_fraction)},
          {"overshoot_pct", Num(s.overshoot_pct)}};
}

json Change(double start, double best) {
  return {{"start", Num(start)},
          {"best", Num(best)},
          {"change_pct", Num(start != 0 ? 100.0 * (best - start) / start : std::nan(""))}};
}

}  // namespace

bool IsRequirementConstraint(const ConstraintSpec& c) {
  return c.kind == ConstraintSpec::Kind::kMaxViolation || c.kind == ConstraintSpec::Kind::kMinRobustness;
}

std::string RequirementConstraintRule(const Problem& problem, const ConstraintSpec& c) {
  const std::string& name = problem.requirements.at(static_cast<size_t>(c.requirement)).name();
  return c.kind == ConstraintSpec::Kind::kMaxViolation
             ? "the fraction of samples whose run violates " + name +
                   " (rho < 0, or the run did not complete) is at most " + FormatDouble(c.limit)
             : "every sample's rho of " + name + " is at least " + FormatDouble(c.limit) +
                   " (a run that did not complete breaks it)";
}

json RequirementConstraintsJson(const ObjectiveSpec& spec, const Evaluation& e) {
  json out = json::object();
  for (const auto& c : spec.constraints) {
    if (!IsRequirementConstraint(c)) continue;
    const double v = RequirementConstraintValue(c, e.samples);
    out[c.name] = {{"value", Num(v)}, {"limit", c.limit}, {"holds", RequirementConstraintHolds(c, v)}};
  }
  return out;
}

json GainsJson(const Problem& problem, const std::vector<double>& x) {
  json j = json::object();
  for (size_t i = 0; i < problem.gains.size(); ++i) j[problem.gains[i]->name] = x[i];
  return j;
}

json SamplesJson(const Problem& problem, const Evaluation& e) {
  json out = json::array();
  for (long i = 0; i < problem.samples(); ++i) {
    const SampleOutcome& o = e.samples[static_cast<size_t>(i)];
    out.push_back({{"scenario", problem.scenarios[static_cast<size_t>(problem.ScenarioOf(i))].name},
                   {"seed", problem.robust ? json(nullptr) : json(problem.SeedOf(i))},
                   {"uncertain_sample", problem.robust ? json(problem.DrawOf(i)) : json(nullptr)},
                   {"noise_seed_index", i % problem.seeds},
                   {"requirement_failed", o.requirement_failed},
                   {"status", StatusName(o.status)},
                   {"message", o.message},
                   {"cost", Num(e.costs[static_cast<size_t>(i)])},
                   {"metrics", MetricsJson(o.metrics)}});
    if (!problem.requirements.empty()) {
      json rho = json::object();
      for (size_t r = 0; r < problem.requirements.size(); ++r)
        rho[problem.requirements[r].name()] =
            requirements::RobustnessJson(r < o.robustness.size() ? o.robustness[r] : std::nan(""));
      out.back()["robustness"] = rho;
    }
  }
  return out;
}

json EvaluationJson(const Problem& problem, const ObjectiveSpec& spec, const Evaluation& e) {
  json j;
  j["evaluation"] = e.index;
  j["phase"] = e.phase;
  j["gains"] = GainsJson(problem, e.x);
  j["J"] = Num(e.J);
  j["feasible"] = e.feasible;
  j["failed_samples"] = e.failed;
  if (!e.failure.empty()) j["failure"] = e.failure;
  json c = json::object();
  for (size_t k = 0; k < spec.constraints.size(); ++k) c[spec.constraints[k].name] = Num(e.constraints[k]);
  j["constraints"] = c;
  if (!problem.requirements.empty()) j["requirement_constraints"] = RequirementConstraintsJson(spec, e);
  json scen = json::object();
  const auto sums = Summarize(problem, e);
  for (size_t s = 0; s < sums.size(); ++s) scen[problem.scenarios[s].name] = SummaryJson(sums[s]);
  j["scenarios"] = scen;
  j["set"] = SummaryJson(SummarizeSet(e));
  j["samples"] = SamplesJson(problem, e);
  return j;
}

std::string BestFileName(const Problem& problem, size_t s) {
  return "best_" + problem.scenarios[s].name + ".ini";
}

std::string ScenarioFileName(const Problem& problem, size_t s) {
  return "scenarios/" + problem.scenarios[s].name + ".ini";
}

namespace {

// The robust objective's set-up, or null.
json RobustJson(const Problem& problem) {
  if (!problem.robust) return nullptr;
  const RobustSet& r = *problem.robust;
  json inputs = json::array();
  for (const auto& in : r.inputs) inputs.push_back({{"option", in.option}, {"distribution", in.distribution.ToString()}});
  json fail = json::array();
  for (const auto& q : r.fail_if) fail.push_back(q.text);
  return {{"file", r.file},
          {"samples_per_scenario", problem.draws},
          {"seeds_per_sample", problem.seeds},
          {"sampling", montecarlo::SamplingName(r.sampling)},
          {"seed", r.seed},
          {"inputs", inputs},
          {"fail_if", fail},
          {"noise", "seed k of sample d: the Monte Carlo's run noise seed of (uncertain seed + k, d); the same for "
                    "every candidate"}};
}

// The problem: controller, gains and bounds (as at the end, with the flag of
// the best gain at a bound), the scenario set.
void AddProblem(json& j, const Setup& setup, const Problem& problem, const OptimizationOutcome& outcome) {
  j["controller"] = ControllerName(problem.controller);
  j["gains"] = problem.GainNameList();
  json bounds = json::object();
  const bool final = outcome.lower.size() == problem.gains.size();
  for (size_t i = 0; i < problem.gains.size(); ++i) {
    const double lo = final ? outcome.lower[i] : problem.lower[i], hi = final ? outcome.upper[i] : problem.upper[i];
    const BoundSide side = i < outcome.at_bound.size() ? outcome.at_bound[i] : BoundSide::kNone;
    bounds[problem.gains[i]->name] = {{"lower", lo},
                                      {"upper", hi},
                                      {"given_lower", problem.lower[i]},
                                      {"given_upper", problem.upper[i]},
                                      {"unit", problem.gains[i]->unit},
                                      {"best_at", BoundSideName(side)},
                                      {"best_flag", BoundFlagText(side, outcome.best_evaluation().x[i], lo, hi)}};
  }
  j["bounds"] = bounds;
  j["bound_tol"] = setup.options.bound_tol;
  json widened = json::array();
  for (const auto& w : outcome.widened)
    widened.push_back({{"round", w.round}, {"gain", w.gain}, {"side", BoundSideName(w.side)}, {"from", w.from}, {"to", w.to}});
  j["widened_bounds"] = widened;
  j["unwidenable_bounds"] = outcome.unwidenable;
  j["study_file"] = setup.study_file;
  json scenarios = json::array();
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    json seeds = json::array();
    for (long k = 0; k < problem.seeds; ++k)
      seeds.push_back(problem.SeedOf(static_cast<long>(s) * problem.PerScenario() + k));
    const Params& p = problem.scenarios[s].params;
    scenarios.push_back({{"name", problem.scenarios[s].name},
                         {"file", problem.scenarios[s].file},
                         {"resolved_file", ScenarioFileName(problem, s)},
                         {"best_file", BestFileName(problem, s)},
                         {"seeds", seeds},
                         {"reference", p.reference.type == ReferenceType::kConstant ? "constant" : "cosine"},
                         {"t_end", p.sim.t_end},
                         {"method", MethodName(p.sim.method)},
                         {"rtol", p.sim.rtol},
                         {"atol", p.sim.atol}});
  }
  j["scenarios"] = scenarios;
  j["uncertain"] = RobustJson(problem);
  json overrides = json::object();
  for (const auto& [k, v] : setup.model_overrides) overrides[k] = v;
  j["model_overrides"] = overrides;
}

// The objective, its normalisers and the constraints at the start and the best point.
void AddObjective(json& j, const Problem& problem, const ObjectiveSpec& spec, const OptimizationOutcome& outcome) {
  json norm = json::array();
  for (size_t s = 0; s < problem.scenarios.size(); ++s)
    norm.push_back({{"scenario", problem.scenarios[s].name},
                    {"rmse_rad", outcome.normalizers.rmse[s]},
                    {"effort", outcome.normalizers.effort[s]},
                    {"tv_u", outcome.normalizers.tv[s]}});
  j["objective"] = {
      {"definition",
       "J = statistic over samples of (w_rmse rmse_rad/RMSE0 + w_effort effort/E0 + w_tv tv_u/TV0); "
       "a failed sample costs the penalty"},
      {"w_rmse", spec.w_rmse},
      {"w_effort", spec.w_effort},
      {"w_tv", spec.w_tv},
      {"statistic", StatisticName(spec.statistic)},
      {"std_k", spec.std_k},
      {"normalize", NormalizationName(spec.normalize)},
      {"penalty", spec.penalty},
      {"samples", problem.samples()},
      {"normalizers", norm}};
  json cons = json::array();
  for (size_t k = 0; k < spec.constraints.size(); ++k) {
    const auto& c = spec.constraints[k];
    cons.push_back({{"name", c.name},
                    {"limit", c.limit},
                    {"scale", c.scale},
                    {"value_start", Num(outcome.start().constraints[k])},
                    {"value_best", Num(outcome.best_evaluation().constraints[k])}});
  }
  j["constraints"] = cons;
  j["constraint_tol"] = spec.constraint_tol;
}

// Start and best, and the change of each summary from one to the other.
void AddImprovement(json& j, const Problem& problem, const ObjectiveSpec& spec, const Evaluation& start,
                    const Evaluation& best) {
  j["start"] = EvaluationJson(problem, spec, start);
  j["best"] = EvaluationJson(problem, spec, best);
  json improvement = json::object();
  const auto s0 = Summarize(problem, start), s1 = Summarize(problem, best);
  for (size_t s = 0; s < s0.size(); ++s)
    improvement[problem.scenarios[s].name] = {{"rmse_rad", Change(s0[s].rmse_rad, s1[s].rmse_rad)},
                                              {"effort", Change(s0[s].effort, s1[s].effort)},
                                              {"tv_u", Change(s0[s].tv_u, s1[s].tv_u)}};
  const auto a = SummarizeSet(start), b = SummarizeSet(best);
  improvement["set"] = {{"rmse_rad", Change(a.rmse_rad, b.rmse_rad)},
                        {"effort", Change(a.effort, b.effort)},
                        {"tv_u", Change(a.tv_u, b.tv_u)},
                        {"J", Change(start.J, best.J)}};
  j["improvement"] = improvement;
}

// The held-out check: J on both sets, the paired interval, the verdict.
json ValidationJson(const Problem& problem, const ObjectiveSpec& spec, const ValidationResult& v) {
  const Problem held = HeldOutProblem(problem, v.samples);
  return {{"samples", v.samples},
          {"seeds_per_scenario", v.seeds_per_scenario},
          {"first_seed_offset", v.first_seed_offset},
          {"train_J_start", Num(v.train_J_start)},
          {"train_J_best", Num(v.train_J_best)},
          {"train_difference", Num(v.train_J_best - v.train_J_start)},
          {"J_start", Num(v.J_start)},
          {"J_best", Num(v.J_best)},
          {"difference", Num(v.J_best - v.J_start)},
          {"shortfall", Num(v.Shortfall())},
          {"mean_cost_difference", Num(v.mean_difference)},
          {"ci95", {Num(v.ci_low), Num(v.ci_high)}},
          {"best_feasible", v.best_feasible},
          {"held_out", v.held_out},
          {"validated", v.validated},
          {"rule", "validated when the best gains meet the constraints on the held-out set and the paired 95 % "
                   "Student-t interval of cost(best) - cost(start) over its samples lies below 0"},
          {"start", EvaluationJson(held, spec, v.start)},
          {"best", EvaluationJson(held, spec, v.best)}};
}

// The global phase: its starts and the distinct local optima they reached.
json GlobalJson(const Problem& problem, const OptimizationOutcome& outcome) {
  if (outcome.start_points.empty()) return nullptr;
  json starts = json::array(), optima = json::array();
  for (const auto& x : outcome.start_points) starts.push_back(GainsJson(problem, x));
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const auto& o : outcome.optima) {
    optima.push_back({{"gains", GainsJson(problem, o.x)}, {"J", Num(o.J)}, {"feasible", o.feasible}, {"starts", o.starts}});
    if (o.feasible) {
      lo = std::min(lo, o.J);
      hi = std::max(hi, o.J);
    }
  }
  return {{"method", "multi-start: the main algorithm from the study's gains and from a scrambled Sobol set in the box, "
                     "then the polish from the best"},
          {"starts", static_cast<long>(outcome.start_points.size())},
          {"start_points", starts},
          {"distinct_optima", static_cast<long>(outcome.optima.size())},
          {"J_best_optimum", Num(lo)},
          {"J_worst_optimum", Num(hi)},
          {"optima", optima}};
}

json StageJson(const StageSettings& s) {
  return json{{"phase", s.phase},         {"algorithm", s.algorithm},       {"local_algorithm", s.local_algorithm},
              {"max_evals", s.max_evals}, {"max_time", s.max_time},         {"xtol_rel", s.xtol_rel},
              {"xtol_abs", s.xtol_abs},   {"ftol_rel", s.ftol_rel},         {"ftol_abs", s.ftol_abs},
              {"population", s.population}, {"initial_step", s.initial_step}, {"nlopt_seed", s.seed}};
}

// The plan and what each stage did.
void AddStages(json& j, const Problem& problem, const DriverPlan& plan, const OptimizationOutcome& outcome) {
  j["plan"] = {{"main", StageJson(plan.main)}, {"polish", plan.polish ? StageJson(plan.polish_stage) : json(nullptr)}};
  json stages = json::array();
  for (const auto& s : outcome.stages)
    stages.push_back({{"phase", s.phase},
                      {"algorithm", s.algorithm},
                      {"description", s.description},
                      {"local_algorithm", s.local_algorithm},
                      {"result", s.code_name},
                      {"result_code", s.code},
                      {"message", s.message},
                      {"evaluations", s.evaluations},
                      {"simulated_evaluations", s.computed},
                      {"wall_time_s", s.wall_s},
                      {"nlopt_x", GainsJson(problem, s.x)},
                      {"nlopt_f", Num(s.f)},
                      {"best_evaluation", s.best}});
  j["stages"] = stages;
  j["stop_reason"] = outcome.stages.empty() ? "" : outcome.stages.front().code_name;
  j["converged"] = outcome.convergence.converged;
  j["convergence"] = ConvergenceJson(outcome.convergence);
}

// The work done: evaluations, simulations, time.
void AddWork(json& j, const OptimizationOutcome& outcome) {
  long failed = 0, cached = 0;
  for (const auto& e : outcome.history) {
    failed += e.failed > 0;
    cached += e.cached;
  }
  j["evaluations"] = static_cast<long>(outcome.history.size());
  j["simulated_evaluations"] = outcome.computed;
  if (outcome.exact_gradients + outcome.difference_gradients > 0) {
    j["gradients"] = {{"exact", outcome.exact_gradients}, {"differences", outcome.difference_gradients},
                      {"method", "exact: the samples' derivatives (sim.sensitivity's, by the study's sim.method) through "
                                 "the statistic; differences: central, of J, where a sample that counts has none or "
                                 "the statistic has none (a tie)"},
                      {"differentiated_simulations", outcome.differentiated_simulations}};
    if (!outcome.why_differences.empty()) j["gradients"]["why_differences"] = outcome.why_differences;
    if (outcome.exact_constraint_gradients + outcome.difference_constraint_gradients > 0) {
      j["gradients"]["constraints"] = {{"exact", outcome.exact_constraint_gradients},
                                       {"differences", outcome.difference_constraint_gradients}};
      if (!outcome.why_constraint_differences.empty())
        j["gradients"]["constraints"]["why_differences"] = outcome.why_constraint_differences;
    }
  }
  j["cached_evaluations"] = cached;
  j["failed_evaluations"] = failed;
  j["simulations"] = outcome.simulations;
  j["threads"] = outcome.threads;
  j["ranks"] = outcome.ranks;
  j["wall_time_s"] = outcome.wall_s;
  j["validation_wall_time_s"] = outcome.validation_s;
  j["evaluation_time_s"] = outcome.compute_s;
  j["evaluations_per_second"] = outcome.wall_s > 0 ? outcome.computed / outcome.wall_s : 0.0;
  j["simulations_per_second"] =
      outcome.wall_s > 0 ? static_cast<double>(outcome.simulations) / outcome.wall_s : 0.0;
}

}  // namespace

std::vector<RequirementConstraintCheck> RequirementConstraintChecks(const Problem& problem, const ObjectiveSpec& spec,
                                                                   const Evaluation& best,
                                                                   const ValidationResult* held_out) {
  std::vector<RequirementConstraintCheck> out;
  for (const auto& c : spec.constraints) {
    if (!IsRequirementConstraint(c)) continue;
    RequirementConstraintCheck k;
    k.spec = &c;
    k.rule = RequirementConstraintRule(problem, c);
    k.training_samples = static_cast<long>(best.samples.size());
    k.training = RequirementConstraintValue(c, best.samples);
    k.training_holds = RequirementConstraintHolds(c, k.training);
    if (held_out) {
      k.held_out_samples = static_cast<long>(held_out->best.samples.size());
      k.held_out = RequirementConstraintValue(c, held_out->best.samples);
      k.held_out_holds = RequirementConstraintHolds(c, k.held_out);
    }
    out.push_back(k);
  }
  return out;
}

std::string RequirementConstraintText(const RequirementConstraintCheck& k) {
  auto verdict = [](bool holds) { return holds ? "holds" : "does NOT hold"; };
  std::string text = k.spec->name + " (" + k.rule + "): " + Significant(k.training, 6) + " on the " +
                     std::to_string(k.training_samples) + " training samples, " + verdict(k.training_holds);
  if (k.held_out_samples)
    text += "; " + Significant(k.held_out, 6) + " on the " + std::to_string(k.held_out_samples) +
            " held-out samples, " + verdict(k.held_out_holds);
  return text;
}

json ResultJson(const Setup& setup, const Problem& problem, const ObjectiveSpec& spec, const DriverPlan& plan,
                const OptimizationOutcome& outcome) {
  json j;
  j["tool"] = "tra optimize";
  j["status"] = outcome.best_evaluation().feasible ? "ok" : "infeasible";
  AddProblem(j, setup, problem, outcome);
  AddObjective(j, problem, spec, outcome);
  const Chattering chat = ChatteringOf(outcome.start(), outcome.best_evaluation(), setup.options.chatter_ratio);
  j["chattering"] = {{"tv_u_ratio", Num(chat.tv_ratio)}, {"limit", chat.limit}, {"warning", chat.warning}};
  j["validation"] = outcome.validation ? ValidationJson(problem, spec, *outcome.validation) : json(nullptr);
  j["crosscheck"] = outcome.crosscheck ? json(CrosscheckJson(*outcome.crosscheck)) : json(nullptr);
  if (!problem.requirements.empty()) {
    const ValidationResult* v = outcome.validation ? &*outcome.validation : nullptr;
    json cons = json::array();
    for (const RequirementConstraintCheck& k : RequirementConstraintChecks(problem, spec, outcome.best_evaluation(), v)) {
      auto on = [](long samples, double value, bool holds) {
        return json{{"samples", samples}, {"value", Num(value)}, {"holds", holds}};
      };
      cons.push_back({{"name", k.spec->name},
                      {"requirement", problem.requirements[static_cast<size_t>(k.spec->requirement)].name()},
                      {"formula", problem.requirements[static_cast<size_t>(k.spec->requirement)].text},
                      {"limit", k.spec->limit},
                      {"rule", k.rule},
                      {"training", on(k.training_samples, k.training, k.training_holds)},
                      {"held_out", k.held_out_samples ? on(k.held_out_samples, k.held_out, k.held_out_holds) : json(nullptr)}});
    }
    j["requirement_constraints"] = {
        {"note", "the best gains' value of each requirement constraint; a design that breaks one on the training "
                 "samples is reported infeasible (status), one that breaks it on the held-out samples is not "
                 "validated"},
        {"constraints", cons}};
  }
  if (!outcome.best_margins.empty())
    j["margins"] = {{"method", "the loop linearised at each scenario's operating point (the end of its simulation with "
                               "these gains, nominal plant, first noise seed), as tra linearize"},
                    {"start", MarginsJson(problem, outcome.start_margins)},
                    {"best", MarginsJson(problem, outcome.best_margins)}};
  j["global"] = GlobalJson(problem, outcome);
  AddImprovement(j, problem, spec, outcome.start(), outcome.best_evaluation());
  AddStages(j, problem, plan, outcome);
  AddWork(j, outcome);
  j["reproduce"] = {
      {"J", "tra optimize DIR/optimize.ini --evaluate DIR/best.ini"},
      {"runs", "tra simulate DIR/best_<scenario>.ini [--sensor.seed=S] --out OUT: the best.samples entry of that "
               "scenario and seed, bit for bit (best.ini is the first scenario's)"},
      {"optimisation", "tra optimize DIR/optimize.ini --out OTHER"}};
  return j;
}

std::string HistoryCsv(const Problem& problem, const ObjectiveSpec& spec, const std::vector<Evaluation>& history) {
  std::ostringstream os;
  os << "eval,phase,cached";
  for (const auto* g : problem.gains) os << "," << g->name;
  os << ",J,feasible,failed";
  for (const auto& c : spec.constraints) os << ",c." << c.name;
  os << ",best_J,set.rmse_rad,set.effort,set.tv_u";
  for (const auto& s : problem.scenarios)
    for (const char* m : {"rmse_rad", "effort", "tv_u", "max_abs_u", "saturated_fraction", "overshoot_pct"})
      os << "," << s.name << "." << m;
  os << ",failure\n";
  const Evaluation* best = nullptr;
  for (const auto& e : history) {
    if (!best || Better(e, *best)) best = &e;
    os << e.index << "," << e.phase << "," << (e.cached ? 1 : 0);
    for (double v : e.x) os << "," << ExactCell(v);
    os << "," << ExactCell(e.J) << "," << (e.feasible ? 1 : 0) << "," << e.failed;
    for (double c : e.constraints) os << "," << ExactCell(c);
    const ScenarioSummary set = SummarizeSet(e);
    os << "," << ExactCell(best->J) << "," << ExactCell(set.rmse_rad) << "," << ExactCell(set.effort) << ","
       << ExactCell(set.tv_u);
    for (const auto& s : Summarize(problem, e))
      os << "," << ExactCell(s.rmse_rad) << "," << ExactCell(s.effort) << "," << ExactCell(s.tv_u) << ","
         << ExactCell(s.max_abs_u) << "," << ExactCell(s.saturated_fraction) << "," << ExactCell(s.overshoot_pct);
    os << "," << CsvField(e.failure) << "\n";
  }
  return os.str();
}

std::string StudyIni(const Problem& problem, size_t s, const std::vector<double>& x, const std::string& header) {
  return Commented(header) + ToIni(problem.SampleParams(static_cast<long>(s) * problem.PerScenario(), x));
}

std::string ControllerIni(const ControllerParams& controller) {
  Params p;
  p.controller = controller;
  return ModelOptions().Ini(p, {}, "controller");
}

std::string SetupIni(const Setup& setup, const Problem& problem, const std::string& header) {
  OptimizeOptions o = setup.options;
  o.controller = problem.controller;
  o.params = problem.GainNameList();
  o.lower.clear();
  o.upper.clear();
  for (size_t i = 0; i < problem.gains.size(); ++i) {
    o.lower[problem.gains[i]->name] = problem.lower[i];
    o.upper[problem.gains[i]->name] = problem.upper[i];
  }
  o.scenarios.clear();
  for (size_t s = 0; s < problem.scenarios.size(); ++s) o.scenarios.push_back(ScenarioFileName(problem, s));
  if (!o.uncertain.empty()) o.uncertain = std::filesystem::absolute(o.uncertain).lexically_normal().string();
  ControllerParams start = problem.scenarios.front().params.controller;
  for (size_t i = 0; i < problem.gains.size(); ++i) SetGain(*problem.gains[i], start, problem.start[i]);
  std::string text = Commented(header) + ControllerIni(start) + "\n" + OptimizeTable().Ini(o) + RequirementLimitsIni(o);
  if (!problem.requirements.empty()) text += "\n" + requirements::RequirementsIni(problem.requirements);
  return text;
}

std::vector<std::vector<std::string>> TrajectoryPlotRows(const Params& params, const std::vector<NoiseSample>* noise,
                                                         int every) {
  std::vector<TrajectoryRow> rows;
  rows.reserve(static_cast<size_t>(params.GridIntervals() + 1));
  const SimResult r = Simulate(params, [&rows](const TrajectoryRow& row) { rows.push_back(row); }, noise);
  if (!r.ok()) throw std::runtime_error(std::string("the figure's simulation failed: ") + r.message);
  std::vector<std::vector<std::string>> out;
  for (size_t i = 0; i < rows.size(); i += static_cast<size_t>(every)) {
    const size_t end = std::min(rows.size(), i + static_cast<size_t>(every));
    double sum = 0, lo = rows[i].u, hi = rows[i].u;
    for (size_t k = i; k < end; ++k) {
      sum += rows[k].u;
      lo = std::min(lo, rows[k].u);
      hi = std::max(hi, rows[k].u);
    }
    const TrajectoryRow& row = rows[i];
    out.push_back({CsvNumber(row.t), CsvNumber(RadToDeg(row.phi)), CsvNumber(RadToDeg(row.phi_ref)),
                   CsvNumber(RadToDeg(row.phi - row.phi_ref)),
                   CsvNumber(sum / static_cast<double>(end - i)), CsvNumber(lo), CsvNumber(hi)});
  }
  return out;
}

std::vector<std::string> WriteResultSet(const Study& c, const OptimizationOutcome& outcome, const std::string& dir) {
  const Problem& problem = c.problem;
  const Evaluation& best = outcome.best_evaluation();
  // One set: every file is written under a temporary name first, and
  // result.json, removed first and renamed last, says the set is complete.
  FileSet files;
  std::vector<std::string> written = {"result.json", "history.csv", "best.ini"};
  files.Add(dir + "/history.csv", HistoryCsv(problem, c.spec, outcome.history));
  std::ostringstream gains;
  for (size_t i = 0; i < problem.gains.size(); ++i)
    gains << (i ? ", " : "") << problem.gains[i]->name << " = " << FormatDouble(best.x[i]);
  std::filesystem::create_directories(dir + "/scenarios");
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    const Scenario& sc = problem.scenarios[s];
    const std::string header =
        "Written by tra optimize: scenario " + sc.name + " (" + sc.file + ") with the optimised " +
        ControllerName(problem.controller) + " gains\n" + gains.str() + "\n" +
        "J = " + Significant(best.J, 6) + " over " + std::to_string(problem.scenarios.size()) + " scenario(s) x " +
        std::to_string(problem.seeds) + " seed(s); this file is one of them (seed " +
        std::to_string(problem.SeedOf(static_cast<long>(s) * problem.PerScenario())) + ").\n" +
        "tra simulate THIS.ini --out OUT reproduces result.json's best.samples entry of this scenario and seed\n"
        "bit for bit; --sensor.seed=S gives the other seeds. J itself:\n"
        "tra optimize optimize.ini --evaluate THIS.ini (in this folder).";
    const std::string text = StudyIni(problem, s, best.x, header);
    files.Add(dir + "/" + BestFileName(problem, s), text);
    if (s == 0) files.Add(dir + "/best.ini", text);
    const std::string scenario_header = "Written by tra optimize: scenario " + sc.name + " as resolved from " + sc.file +
                                        " and the command-line model options, with the start gains.";
    files.Add(dir + "/" + ScenarioFileName(problem, s), StudyIni(problem, s, problem.start, scenario_header));
    written.push_back(BestFileName(problem, s));
  }
  files.Add(dir + "/optimize.ini",
            SetupIni(c.setup, problem,
                     "Written by tra optimize: the resolved set-up of this optimisation.\n"
                     "tra optimize optimize.ini --out OTHER repeats it; "
                     "tra optimize optimize.ini --evaluate best.ini prints its J."));
  written.insert(written.end(), {"optimize.ini", "scenarios/"});
  files.Add(dir + "/result.json", ResultJson(c.setup, problem, c.spec, c.plan, outcome).dump(2) + "\n");
  files.Commit();
  return written;
}

}  // namespace tra::optimize
