#include "optimize/output.hpp"

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <sstream>

#include "base/text.hpp"
#include "io/output.hpp"
#include "model/options.hpp"
#include "optimize/figures.hpp"
#include "base/files.hpp"
#include "report/format.hpp"
#include "sim/simulator.hpp"

using nlohmann::json;

namespace tra::optimize {
namespace {

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string Cell(double v) { return std::isfinite(v) ? FormatDouble(v) : ""; }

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
                   {"seed", problem.SeedOf(i)},
                   {"status", StatusName(o.status)},
                   {"message", o.message},
                   {"cost", Num(e.costs[static_cast<size_t>(i)])},
                   {"metrics", MetricsJson(o.metrics)}});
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

// The problem: controller, gains and bounds, the scenario set.
void AddProblem(json& j, const Setup& setup, const Problem& problem) {
  j["controller"] = ControllerName(problem.controller);
  j["gains"] = problem.GainNameList();
  json bounds = json::object();
  for (size_t i = 0; i < problem.gains.size(); ++i)
    bounds[problem.gains[i]->name] = {{"lower", problem.lower[i]}, {"upper", problem.upper[i]},
                                      {"unit", problem.gains[i]->unit}};
  j["bounds"] = bounds;
  j["study_file"] = setup.study_file;
  json scenarios = json::array();
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    json seeds = json::array();
    for (long k = 0; k < problem.seeds; ++k) seeds.push_back(problem.SeedOf(static_cast<long>(s) * problem.seeds + k));
    const Params& p = problem.scenarios[s].params;
    scenarios.push_back({{"name", problem.scenarios[s].name},
                         {"file", problem.scenarios[s].file},
                         {"resolved_file", ScenarioFileName(problem, s)},
                         {"best_file", BestFileName(problem, s)},
                         {"seeds", seeds},
                         {"reference", p.reference.type == ReferenceType::kConstant ? "constant" : "cosine"},
                         {"t_end", p.sim.t_end}});
  }
  j["scenarios"] = scenarios;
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
}

// The work done: evaluations, simulations, time.
void AddWork(json& j, const Problem& problem, const OptimizationOutcome& outcome) {
  long failed = 0, cached = 0;
  for (const auto& e : outcome.history) {
    failed += e.failed > 0;
    cached += e.cached;
  }
  j["evaluations"] = static_cast<long>(outcome.history.size());
  j["simulated_evaluations"] = outcome.computed;
  j["cached_evaluations"] = cached;
  j["failed_evaluations"] = failed;
  j["simulations"] = outcome.computed * problem.samples();
  j["threads"] = outcome.threads;
  j["wall_time_s"] = outcome.wall_s;
  j["evaluation_time_s"] = outcome.compute_s;
  j["evaluations_per_second"] = outcome.wall_s > 0 ? outcome.computed / outcome.wall_s : 0.0;
  j["simulations_per_second"] =
      outcome.wall_s > 0 ? static_cast<double>(outcome.computed * problem.samples()) / outcome.wall_s : 0.0;
}

}  // namespace

json ResultJson(const Setup& setup, const Problem& problem, const ObjectiveSpec& spec, const DriverPlan& plan,
                const OptimizationOutcome& outcome) {
  json j;
  j["tool"] = "tra optimize";
  j["status"] = outcome.best_evaluation().feasible ? "ok" : "infeasible";
  AddProblem(j, setup, problem);
  AddObjective(j, problem, spec, outcome);
  AddImprovement(j, problem, spec, outcome.start(), outcome.best_evaluation());
  AddStages(j, problem, plan, outcome);
  AddWork(j, problem, outcome);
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
    for (double v : e.x) os << "," << Cell(v);
    os << "," << Cell(e.J) << "," << (e.feasible ? 1 : 0) << "," << e.failed;
    for (double c : e.constraints) os << "," << Cell(c);
    const ScenarioSummary set = SummarizeSet(e);
    os << "," << Cell(best->J) << "," << Cell(set.rmse_rad) << "," << Cell(set.effort) << "," << Cell(set.tv_u);
    for (const auto& s : Summarize(problem, e))
      os << "," << Cell(s.rmse_rad) << "," << Cell(s.effort) << "," << Cell(s.tv_u) << "," << Cell(s.max_abs_u) << ","
         << Cell(s.saturated_fraction) << "," << Cell(s.overshoot_pct);
    os << "," << CsvField(e.failure) << "\n";
  }
  return os.str();
}

std::string StudyIni(const Problem& problem, size_t s, const std::vector<double>& x, const std::string& header) {
  return Commented(header) + ToIni(problem.SampleParams(static_cast<long>(s) * problem.seeds, x));
}

std::string ControllerIni(const ControllerParams& controller) {
  Params p;
  p.controller = controller;
  return ModelOptions().Ini(p, {}, "controller");
}

std::string SetupIni(const Setup& setup, const Problem& problem, const std::string& header) {
  OptimizeOptions o = setup.options;
  o.controller = ControllerName(problem.controller);
  o.params = problem.GainNameList();
  o.lower.clear();
  o.upper.clear();
  for (size_t i = 0; i < problem.gains.size(); ++i) {
    o.lower[problem.gains[i]->name] = problem.lower[i];
    o.upper[problem.gains[i]->name] = problem.upper[i];
  }
  o.scenarios.clear();
  for (size_t s = 0; s < problem.scenarios.size(); ++s) o.scenarios.push_back(ScenarioFileName(problem, s));
  ControllerParams start = problem.scenarios.front().params.controller;
  for (size_t i = 0; i < problem.gains.size(); ++i) SetGain(*problem.gains[i], start, problem.start[i]);
  return Commented(header) + ControllerIni(start) + "\n" + OptimizeTable().Ini(o);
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
    out.push_back({report::CsvNumber(row.t), report::CsvNumber(RadToDeg(row.phi)), report::CsvNumber(RadToDeg(row.phi_ref)),
                   report::CsvNumber(RadToDeg(row.phi - row.phi_ref)),
                   report::CsvNumber(sum / static_cast<double>(end - i)), report::CsvNumber(lo), report::CsvNumber(hi)});
  }
  return out;
}

std::vector<std::string> WriteOutputs(const Study& c, const OptimizationOutcome& outcome, const std::string& dir,
                                      bool figures, const std::string& gnuplot) {
  std::vector<std::string> written;
  const Problem& problem = c.problem;
  const Evaluation& best = outcome.best_evaluation();
  WriteFileAtomically(dir + "/result.json", ResultJson(c.setup, problem, c.spec, c.plan, outcome).dump(2) + "\n");
  WriteFileAtomically(dir + "/history.csv", HistoryCsv(problem, c.spec, outcome.history));
  written.insert(written.end(), {"result.json", "history.csv"});
  std::ostringstream gains;
  for (size_t i = 0; i < problem.gains.size(); ++i)
    gains << (i ? ", " : "") << problem.gains[i]->name << " = " << FormatDouble(best.x[i]);
  std::filesystem::create_directories(dir + "/scenarios");
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    const Scenario& sc = problem.scenarios[s];
    const std::string header =
        "Written by tra optimize: scenario " + sc.name + " (" + sc.file + ") with the optimised " +
        ControllerName(problem.controller) + " gains\n" + gains.str() + "\n" +
        "J = " + FormatDouble(best.J) + " over " + std::to_string(problem.scenarios.size()) + " scenario(s) x " +
        std::to_string(problem.seeds) + " seed(s); this file is one of them (seed " +
        std::to_string(problem.SeedOf(static_cast<long>(s) * problem.seeds)) + ").\n" +
        "tra simulate THIS.ini --out OUT reproduces result.json's best.samples entry of this scenario and seed\n"
        "bit for bit; --sensor.seed=S gives the other seeds. J itself:\n"
        "tra optimize optimize.ini --evaluate THIS.ini (in this folder).";
    const std::string text = StudyIni(problem, s, best.x, header);
    WriteFileAtomically(dir + "/" + BestFileName(problem, s), text);
    if (s == 0) WriteFileAtomically(dir + "/best.ini", text);
    const std::string scenario_header = "Written by tra optimize: scenario " + sc.name + " as resolved from " + sc.file +
                                        " and the command-line model options, with the start gains.";
    WriteFileAtomically(dir + "/" + ScenarioFileName(problem, s), StudyIni(problem, s, problem.start, scenario_header));
    written.push_back(BestFileName(problem, s));
  }
  written.insert(written.begin() + 2, "best.ini");
  WriteFileAtomically(dir + "/optimize.ini",
                      SetupIni(c.setup, problem,
                               "Written by tra optimize: the resolved set-up of this optimisation.\n"
                               "tra optimize optimize.ini --out OTHER repeats it; "
                               "tra optimize optimize.ini --evaluate best.ini prints its J."));
  written.insert(written.end(), {"optimize.ini", "scenarios/"});
  if (!figures) return written;
  DrawFigure(ConvergenceFigure(problem, outcome.history,
                               "Convergence: " + std::string(ControllerName(problem.controller)) + ", " + c.plan.main.algorithm +
                                   (c.plan.polish ? " then " + c.plan.polish_stage.algorithm : std::string()) +
                                   ", J " + Significant(outcome.start().J, 4) + " → " + Significant(best.J, 4)),
             dir, gnuplot);
  written.push_back("convergence.png/.svg");
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    const long sample = static_cast<long>(s) * problem.seeds;
    const auto* noise = problem.scenarios[s].noise.get();
    const auto start_rows = TrajectoryPlotRows(problem.SampleParams(sample, problem.start), noise);
    const auto best_rows = TrajectoryPlotRows(problem.SampleParams(sample, best.x), noise);
    const std::string stem = "trajectories_" + problem.scenarios[s].name;
    DrawFigure(TrajectoryFigure(stem,
                                problem.scenarios[s].name + " (seed " + std::to_string(problem.SeedOf(sample)) +
                                    "), " + ControllerName(problem.controller) + ": start against optimised gains",
                                start_rows, best_rows),
               dir, gnuplot);
    written.push_back(stem + ".png/.svg");
  }
  return written;
}

}  // namespace tra::optimize
