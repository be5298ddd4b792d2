#include "optimize/pareto.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "model/options.hpp"
#include "io/output.hpp"
#include "optimize/output.hpp"
#include "base/parallel.hpp"

using nlohmann::json;

namespace tra::optimize {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
std::string Cell(double v) { return std::isfinite(v) ? FormatDouble(v) : ""; }

std::string PointName(long i) {
  std::string n = std::to_string(i);
  return "point_" + std::string(n.size() < 2 ? 2 - n.size() : 0, '0') + n;
}

}  // namespace

std::vector<const ParetoPoint*> ParetoFront::Front() const {
  std::vector<const ParetoPoint*> out;
  for (const auto& p : points)
    if (p.feasible && !p.dominated) out.push_back(&p);
  std::sort(out.begin(), out.end(), [](const ParetoPoint* a, const ParetoPoint* b) {
    return a->set.effort != b->set.effort ? a->set.effort < b->set.effort : a->set.rmse_rad < b->set.rmse_rad;
  });
  return out;
}

double ParetoFront::RmseAt(double effort) const {
  const auto f = Front();
  if (f.empty() || effort < f.front()->set.effort || effort > f.back()->set.effort) return kNaN;
  for (size_t i = 0; i + 1 < f.size(); ++i) {
    const double e0 = f[i]->set.effort, e1 = f[i + 1]->set.effort;
    if (effort >= e0 && effort <= e1) {
      if (e1 == e0) return std::min(f[i]->set.rmse_rad, f[i + 1]->set.rmse_rad);
      const double t = (effort - e0) / (e1 - e0);
      return f[i]->set.rmse_rad + t * (f[i + 1]->set.rmse_rad - f[i]->set.rmse_rad);
    }
  }
  return f.back()->set.rmse_rad;  // a single point
}

ParetoFront TraceFront(Problem problem, const OptimizeOptions& options, const ParetoOptions& pareto, int threads,
                       const ProgressFn& progress, SampleFunction samples) {
  ParetoFront front;
  front.controller = problem.controller;
  front.problem = std::move(problem);
  const Problem& p = front.problem;
  threads = ResolveThreads(threads);
  front.threads = threads;
  if (!samples) samples = SimulationSamples(p, threads);

  // Mean RMSE over the set, normalised by the start's mean: the minimiser is
  // that of the plain mean, which is the front's vertical axis.
  OptimizeOptions o = options;
  o.w_rmse = 1;
  o.w_effort = 0;
  o.w_tv = 0;
  o.statistic = Statistic::kMean;
  o.normalize = Normalization::kSet;
  o.max_mean_effort.reset();
  const ObjectiveSpec base = MakeObjectiveSpec(o, p);
  const bool user_constraints = !base.constraints.empty();
  const std::string constrained_algorithm = CheckAlgorithm("pareto.algorithm", pareto.algorithm, true);
  front.algorithm = constrained_algorithm;
  front.unconstrained_algorithm = user_constraints ? constrained_algorithm : "LN_BOBYQA";

  Objective objective(p, base, std::move(samples), threads);
  Driver driver(objective, progress);
  front.start = driver.Start();
  front.start_set = SummarizeSet(front.start);

  StageSettings stage;
  stage.max_evals = pareto.max_evals;
  stage.xtol_rel = pareto.xtol_rel;
  stage.seed = static_cast<unsigned long>(options.nlopt_seed);
  auto point_from = [&](const StageResult& r, const std::string& kind, long index, double epsilon) {
    ParetoPoint pt;
    pt.index = index;
    pt.kind = kind;
    pt.history_index = r.best;
    const Evaluation& e = driver.history()[static_cast<size_t>(r.best)];
    pt.x = e.x;
    pt.set = SummarizeSet(e);
    pt.feasible = e.feasible;
    pt.epsilon = std::isfinite(epsilon) ? epsilon : pt.set.effort;
    pt.result = r.code_name;
    pt.evaluations = r.evaluations;
    return pt;
  };

  // The least RMSE, from the study's gains. On a plateau of RMSE the
  // optimiser may stop anywhere along it, so the front's first point is the
  // least effort that keeps the RMSE within rmse_slack of it.
  stage.phase = "min_rmse";
  stage.algorithm = front.unconstrained_algorithm;
  stage.max_evals = pareto.anchor_max_evals;
  const StageResult a = driver.RunStage(stage, p.start);
  ParetoPoint raw = point_from(a, "min_rmse", 0, kNaN);

  ObjectiveSpec knee = base;
  knee.w_rmse = 0;
  knee.w_effort = 1;
  knee.constraints.push_back({ConstraintSpec::Kind::kMeanRmse, -1, raw.set.rmse_rad * (1 + pareto.rmse_slack),
                              raw.set.rmse_rad * (1 + pareto.rmse_slack), "max_mean_rmse"});
  objective.set_spec(knee);
  stage.phase = "knee";
  stage.algorithm = constrained_algorithm;
  stage.max_evals = pareto.max_evals;
  stage.initial_step = pareto.step;
  const StageResult k = driver.RunStage(stage, raw.x);
  ParetoPoint first = point_from(k, "knee", 1, kNaN);
  if (!first.feasible) {
    first = raw;
    first.index = 1;
  }

  // The least effort, from there.
  ObjectiveSpec effort_spec = base;
  effort_spec.w_rmse = 0;
  effort_spec.w_effort = 1;
  objective.set_spec(effort_spec);
  stage.phase = "min_effort";
  stage.algorithm = front.unconstrained_algorithm;
  stage.max_evals = pareto.anchor_max_evals;
  stage.initial_step = 0;  // NLopt's default: a wide first look
  const StageResult b = driver.RunStage(stage, first.x);
  ParetoPoint last = point_from(b, "min_effort", pareto.points, kNaN);

  // Between: the least RMSE with the mean effort bounded, stepping down from
  // the first point, each started from the previous one.
  const double e_hi = first.set.effort, e_lo = std::min(last.set.effort, e_hi);
  front.points.push_back(raw);
  front.points.push_back(first);
  std::vector<double> x = first.x;
  stage.algorithm = constrained_algorithm;
  stage.max_evals = pareto.max_evals;
  stage.initial_step = pareto.step;
  for (long i = 2; i < pareto.points; ++i) {
    const double eps = e_hi - (e_hi - e_lo) * static_cast<double>(i - 1) / static_cast<double>(pareto.points - 1);
    ObjectiveSpec spec = base;
    spec.constraints.push_back({ConstraintSpec::Kind::kMeanEffort, -1, eps, eps, "max_mean_effort"});
    objective.set_spec(spec);
    stage.phase = PointName(i);
    const StageResult r = driver.RunStage(stage, x);
    ParetoPoint pt = point_from(r, "epsilon", i, eps);
    if (pt.feasible) x = pt.x;  // the next point starts here
    front.points.push_back(pt);
  }
  front.points.push_back(last);

  for (auto& q : front.points) {
    if (!q.feasible) continue;
    for (const auto& r : front.points) {
      if (&r == &q || !r.feasible) continue;
      const bool no_worse = r.set.effort <= q.set.effort && r.set.rmse_rad <= q.set.rmse_rad;
      const bool better = r.set.effort < q.set.effort || r.set.rmse_rad < q.set.rmse_rad;
      if (no_worse && better) q.dominated = true;
    }
  }
  front.wall_s = driver.Elapsed();
  front.evaluations = static_cast<long>(driver.history().size());
  front.computed = driver.computed();
  return front;
}

std::vector<EqualEffort> CompareAtEqualEffort(const std::vector<ParetoFront>& fronts, int n) {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  for (const auto& f : fronts) {
    const auto pts = f.Front();
    if (pts.empty()) return {};
    lo = std::max(lo, pts.front()->set.effort);
    hi = std::min(hi, pts.back()->set.effort);
  }
  if (!(lo <= hi)) return {};
  std::vector<EqualEffort> out;
  for (int i = 0; i < n; ++i) {
    const double e = n == 1 || lo == hi ? lo : lo + (hi - lo) * i / (n - 1);
    EqualEffort row{e, {}};
    for (const auto& f : fronts) row.rmse_rad.push_back(f.RmseAt(e));
    out.push_back(row);
    if (lo == hi) break;
  }
  return out;
}

std::string FrontCsv(const std::vector<ParetoFront>& fronts) {
  std::ostringstream os;
  os << "controller,point,kind,epsilon,feasible,dominated,rmse_rad,rmse_deg,effort,tv_u,max_abs_u,saturated_fraction,"
        "result,evaluations,gains\n";
  for (const auto& f : fronts) {
    const std::string c = ControllerName(f.controller);
    auto row = [&](const std::string& point, const std::string& kind, double eps, bool feasible, bool dominated,
                   const ScenarioSummary& s, const std::string& result, long evals, const std::vector<double>& x) {
      std::string gains;
      for (size_t i = 0; i < x.size(); ++i)
        gains += (i ? " " : "") + f.problem.gains[i]->name + "=" + FormatDouble(x[i]);
      os << c << "," << point << "," << kind << "," << Cell(eps) << "," << feasible << "," << dominated << ","
         << Cell(s.rmse_rad) << "," << Cell(RadToDeg(s.rmse_rad)) << "," << Cell(s.effort) << "," << Cell(s.tv_u)
         << "," << Cell(s.max_abs_u) << "," << Cell(s.saturated_fraction) << "," << result << "," << evals << ","
         << gains << "\n";
    };
    row("start", "start", kNaN, f.start.feasible, false, f.start_set, "", 1, f.start.x);
    for (const auto& p : f.points)
      row(std::to_string(p.index), p.kind, p.epsilon, p.feasible, p.dominated, p.set, p.result, p.evaluations, p.x);
  }
  return os.str();
}

json ParetoJson(const std::vector<ParetoFront>& fronts, const std::vector<EqualEffort>& comparison,
                const ParetoOptions& pareto) {
  json j;
  j["tool"] = "tra pareto";
  j["method"] =
      "epsilon-constraint: (0) the least mean RMSE over the scenario set from the study's gains; (1) the knee: the "
      "least mean effort with the mean RMSE within rmse_slack of (0); (points) the least mean effort from (1); "
      "between them, the least mean RMSE subject to mean effort <= epsilon, epsilon stepping evenly from (1)'s "
      "effort down to (points)', each point warm-started from the previous one";
  j["rmse_slack"] = pareto.rmse_slack;
  j["points_per_controller"] = pareto.points;
  json fs = json::array();
  for (const auto& f : fronts) {
    json pts = json::array();
    for (const auto& p : f.points)
      pts.push_back({{"point", p.index},
                     {"kind", p.kind},
                     {"epsilon", Num(p.epsilon)},
                     {"feasible", p.feasible},
                     {"dominated", p.dominated},
                     {"gains", GainsJson(f.problem, p.x)},
                     {"rmse_rad", Num(p.set.rmse_rad)},
                     {"rmse_deg", Num(RadToDeg(p.set.rmse_rad))},
                     {"effort", Num(p.set.effort)},
                     {"tv_u", Num(p.set.tv_u)},
                     {"max_abs_u", Num(p.set.max_abs_u)},
                     {"saturated_fraction", Num(p.set.saturated_fraction)},
                     {"result", p.result},
                     {"evaluations", p.evaluations}});
    json scen = json::array();
    for (const auto& s : f.problem.scenarios) scen.push_back({{"name", s.name}, {"file", s.file}});
    json bounds = json::object();
    for (size_t i = 0; i < f.problem.gains.size(); ++i)
      bounds[f.problem.gains[i]->name] = {{"lower", f.problem.lower[i]}, {"upper", f.problem.upper[i]},
                                          {"unit", f.problem.gains[i]->unit}};
    fs.push_back({{"controller", ControllerName(f.controller)},
                  {"gains", f.problem.GainNameList()},
                  {"bounds", bounds},
                  {"scenarios", scen},
                  {"seeds", f.problem.seeds},
                  {"algorithm", f.algorithm},
                  {"unconstrained_algorithm", f.unconstrained_algorithm},
                  {"start",
                   {{"gains", GainsJson(f.problem, f.start.x)},
                    {"rmse_rad", Num(f.start_set.rmse_rad)},
                    {"rmse_deg", Num(RadToDeg(f.start_set.rmse_rad))},
                    {"effort", Num(f.start_set.effort)},
                    {"tv_u", Num(f.start_set.tv_u)}}},
                  {"points", pts},
                  {"evaluations", f.evaluations},
                  {"simulated_evaluations", f.computed},
                  {"threads", f.threads},
                  {"wall_time_s", f.wall_s}});
  }
  j["fronts"] = fs;
  json cmp = json::array();
  for (const auto& row : comparison) {
    json r = {{"effort", row.effort}};
    for (size_t i = 0; i < fronts.size(); ++i)
      r[std::string(ControllerName(fronts[i].controller)) + "_rmse_deg"] = Num(RadToDeg(row.rmse_rad[i]));
    cmp.push_back(r);
  }
  j["equal_effort"] = cmp;
  return j;
}

}  // namespace tra::optimize
