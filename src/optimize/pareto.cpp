#include "optimize/pareto.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/format.hpp"
#include "model/options.hpp"
#include "io/output.hpp"
#include "optimize/output.hpp"
#include "base/parallel.hpp"

using nlohmann::json;

namespace tra::optimize {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string PointName(long i) {
  std::string n = std::to_string(i);
  return "point_" + std::string(n.size() < 2 ? 2 - n.size() : 0, '0') + n;
}

}  // namespace

std::string PointsNote(long points, const std::string& cost) {
  return "pareto.points = " + std::to_string(points) + " counts the sweep from the knee (point 1) to the least mean " +
         cost + " (point " + std::to_string(points) + "), both included; point 0, the raw least mean RMSE the knee "
         "is found from, is reported besides, so each front lists " + std::to_string(points + 1) +
         " points. A point marked dominated (dominated_by: the point with no more " + cost + " and no more RMSE) is "
         "one whose search stopped (its result, e.g. MAXEVAL_REACHED) short of the front: it is kept in the tables "
         "and drawn hollow, off the front's line";
}

std::vector<const ParetoPoint*> ParetoFront::Front() const {
  std::vector<const ParetoPoint*> out;
  for (const auto& p : points)
    if (p.feasible && !p.dominated) out.push_back(&p);
  std::sort(out.begin(), out.end(), [this](const ParetoPoint* a, const ParetoPoint* b) {
    return Cost(a->set) != Cost(b->set) ? Cost(a->set) < Cost(b->set) : a->set.rmse_rad < b->set.rmse_rad;
  });
  return out;
}

double ParetoFront::RmseAt(double effort) const {
  const auto f = Front();
  if (f.empty() || effort < Cost(f.front()->set) || effort > Cost(f.back()->set)) return kNaN;
  for (size_t i = 0; i + 1 < f.size(); ++i) {
    const double e0 = Cost(f[i]->set), e1 = Cost(f[i + 1]->set);
    if (effort >= e0 && effort <= e1) {
      if (e1 == e0) return std::min(f[i]->set.rmse_rad, f[i + 1]->set.rmse_rad);
      const double t = (effort - e0) / (e1 - e0);
      return f[i]->set.rmse_rad + t * (f[i + 1]->set.rmse_rad - f[i]->set.rmse_rad);
    }
  }
  return f.back()->set.rmse_rad;  // a single point
}

namespace {

// Marks the feasible points another feasible point dominates (no more cost and no more RMSE, less of one),
// each with the dominating point of least cost.
void MarkDominated(ParetoFront& front) {
  auto& points = front.points;
  for (auto& q : points) {
    if (!q.feasible) continue;
    const ParetoPoint* by = nullptr;
    for (const auto& r : points) {
      if (&r == &q || !r.feasible) continue;
      const double cr = front.Cost(r.set), cq = front.Cost(q.set);
      const bool no_worse = cr <= cq && r.set.rmse_rad <= q.set.rmse_rad;
      const bool better = cr < cq || r.set.rmse_rad < q.set.rmse_rad;
      if (no_worse && better && (!by || cr < front.Cost(by->set))) by = &r;
    }
    q.dominated = by != nullptr;
    q.dominated_by = by ? by->index : -1;
  }
}

// The sweep of one front on one objective and driver (the history of every point).
class Tracer {
 public:
  Tracer(ParetoFront& front, const OptimizeOptions& options, const ParetoOptions& pareto, int threads,
         const ProgressFn& progress, SampleFunction samples, const DriverHooks& hooks)
      : front_(front),
        pareto_(pareto),
        base_(BaseSpec(options, front.problem)),
        objective_(front.problem, base_, std::move(samples), threads),
        driver_(objective_, progress) {
    const std::string constrained = CheckAlgorithm("pareto.algorithm", pareto.algorithm, true);
    front_.algorithm = constrained;
    front_.unconstrained_algorithm = base_.constraints.empty() ? "LN_BOBYQA" : constrained;
    stage_.seed = static_cast<unsigned long>(options.nlopt_seed);
    stage_.xtol_rel = pareto.xtol_rel;
    DriverHooks h = hooks;
    h.progress = nullptr;  // the constructor's
    driver_.SetHooks(h);
    front_.start = driver_.Start();
    front_.start_set = SummarizeSet(front_.start);
  }

  // Trace(); an interruption (DriverHooks::stop) ends it with the points so far.
  void TraceOrStop() {
    try {
      Trace();
    } catch (const Interrupted& stop) {
      front_.interrupted = stop.signal();
      front_.wall_s = driver_.Elapsed();
    }
    front_.history = driver_.history();
  }

  void Trace() {
    // The least RMSE, from the study's gains. On a plateau of RMSE the
    // optimiser may stop anywhere along it, so the front's first point is the
    // least effort that keeps the RMSE within rmse_slack of it.
    const ParetoPoint raw = Run("min_rmse", "min_rmse", 0, kNaN, base_, Unconstrained(), front_.problem.start);
    ObjectiveSpec knee = EffortSpec();
    const double bound = raw.set.rmse_rad * (1 + pareto_.rmse_slack);
    knee.constraints.push_back({ConstraintSpec::Kind::kMeanRmse, -1, bound, bound, "max_mean_rmse"});
    ParetoPoint first = Run("knee", "knee", 1, kNaN, knee, Constrained(), raw.x);
    if (!first.feasible) {
      first = raw;
      first.index = 1;
    }
    // The least effort, from there (NLopt's default initial step: a wide first look).
    StageSettings wide = Unconstrained();
    wide.initial_step = 0;
    const char* least = front_.tv ? "min_tv_u" : "min_effort";
    const ParetoPoint last = Run(least, least, pareto_.points, kNaN, EffortSpec(), wide, first.x);
    front_.points.push_back(raw);
    front_.points.push_back(first);
    Sweep(first, last);
    front_.points.push_back(last);
    MarkDominated(front_);
    front_.wall_s = driver_.Elapsed();
    front_.evaluations = static_cast<long>(driver_.history().size());
    front_.computed = driver_.computed();
    front_.answered = driver_.answered();
  }

 private:
  // Mean RMSE over the set, normalised by the start's mean: the minimiser is
  // that of the plain mean, which is the front's vertical axis.
  static ObjectiveSpec BaseSpec(const OptimizeOptions& options, const Problem& problem) {
    OptimizeOptions o = options;
    o.w_rmse = 1;
    o.w_effort = 0;
    o.w_tv = 0;
    o.statistic = Statistic::kMean;
    o.normalize = Normalization::kSet;
    o.max_mean_effort.reset();
    return MakeObjectiveSpec(o, problem);
  }
  // The least cost: mean effort, or mean tv_u (normalised by the start's, normalize = set).
  ObjectiveSpec EffortSpec() const {
    ObjectiveSpec spec = base_;
    spec.w_rmse = 0;
    (front_.tv ? spec.w_tv : spec.w_effort) = 1;
    return spec;
  }
  StageSettings Unconstrained() const {
    StageSettings s = stage_;
    s.algorithm = front_.unconstrained_algorithm;
    s.max_evals = pareto_.anchor_max_evals;
    return s;
  }
  StageSettings Constrained() const {
    StageSettings s = stage_;
    s.algorithm = front_.algorithm;
    s.max_evals = pareto_.max_evals;
    s.initial_step = pareto_.step;
    return s;
  }

  // Between the ends: the least RMSE with the mean effort bounded, stepping
  // down from the first point, each started from the previous one.
  void Sweep(const ParetoPoint& first, const ParetoPoint& last) {
    const double e_hi = front_.Cost(first.set), e_lo = std::min(front_.Cost(last.set), e_hi);
    std::vector<double> x = first.x;
    for (long i = 2; i < pareto_.points; ++i) {
      const double eps = e_hi - (e_hi - e_lo) * static_cast<double>(i - 1) / static_cast<double>(pareto_.points - 1);
      ObjectiveSpec spec = base_;
      if (front_.tv)
        spec.constraints.push_back({ConstraintSpec::Kind::kMeanTv, -1, eps, eps, "max_mean_tv_u"});
      else
        spec.constraints.push_back({ConstraintSpec::Kind::kMeanEffort, -1, eps, eps, "max_mean_effort"});
      const ParetoPoint pt = Run(PointName(i), "epsilon", i, eps, spec, Constrained(), x);
      if (pt.feasible) x = pt.x;  // the next point starts here
      front_.points.push_back(pt);
    }
  }

  ParetoPoint Run(const std::string& phase, const std::string& kind, long index, double epsilon,
                  const ObjectiveSpec& spec, StageSettings stage, const std::vector<double>& from) {
    objective_.set_spec(spec);
    stage.phase = phase;
    const StageResult r = driver_.RunStage(stage, from);
    ParetoPoint pt;
    pt.index = index;
    pt.kind = kind;
    pt.history_index = r.best;
    const Evaluation& e = driver_.history()[static_cast<size_t>(r.best)];
    pt.x = e.x;
    pt.set = SummarizeSet(e);
    SeedRange(front_.problem, e, pt.rmse_seed_lo, pt.rmse_seed_hi);
    pt.feasible = e.feasible;
    pt.epsilon = std::isfinite(epsilon) ? epsilon : front_.Cost(pt.set);
    pt.result = r.code_name;
    pt.evaluations = r.evaluations;
    pt.convergence = AssessStage(driver_.history(), r, r.first);  // the point's own objective
    return pt;
  }

  ParetoFront& front_;
  const ParetoOptions& pareto_;
  const ObjectiveSpec base_;
  Objective objective_;
  Driver driver_;
  StageSettings stage_;
};

}  // namespace

std::string ResumedNote(long answered) {
  if (answered == 0) return "";
  return "; " + std::to_string(answered) + " of them answered from the checkpoint of the interrupted sweep: the time is "
         "this run's alone";
}

void SeedRange(const Problem& problem, const Evaluation& e, double& lo, double& hi) {
  lo = HUGE_VAL;
  hi = -HUGE_VAL;
  const long per_seed = static_cast<long>(problem.scenarios.size()) * problem.draws;
  for (long k = 0; k < problem.seeds; ++k) {
    double sum = 0;
    for (long i = 0; i < problem.samples(); ++i) {
      if (i % problem.seeds != k) continue;  // samples are scenario-major, then draw, then seed
      const SampleOutcome& o = e.samples[static_cast<size_t>(i)];
      sum += o.ok() ? o.metrics.rmse_rad : kNaN;
    }
    const double mean = sum / static_cast<double>(per_seed);
    if (!std::isfinite(mean)) {
      lo = hi = kNaN;
      return;
    }
    lo = std::min(lo, mean);
    hi = std::max(hi, mean);
  }
}

ParetoFront TraceFront(Problem problem, const OptimizeOptions& options, const ParetoOptions& pareto, int threads,
                       const ProgressFn& progress, SampleFunction samples, const DriverHooks& hooks) {
  ParetoFront front;
  front.controller = problem.controller;
  front.tv = pareto.trade == Trade::kTvU;
  front.problem = std::move(problem);
  threads = ResolveThreads(threads);
  front.threads = threads;
  if (!samples) samples = SimulationSamples(front.problem, threads);
  Tracer(front, options, pareto, threads, progress, std::move(samples), hooks).TraceOrStop();
  return front;
}

std::vector<EqualEffort> CompareAtEqualEffort(const std::vector<ParetoFront>& fronts, int n) {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  for (const auto& f : fronts) {
    const auto pts = f.Front();
    if (pts.empty()) return {};
    lo = std::max(lo, f.Cost(pts.front()->set));
    hi = std::min(hi, f.Cost(pts.back()->set));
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
  os << "controller,point,kind,epsilon,feasible,dominated,dominated_by,rmse_rad,rmse_deg,rmse_deg_seed_min,rmse_deg_seed_max,effort,"
        "tv_u,max_abs_u,saturated_fraction,result,evaluations,gains\n";
  for (const auto& f : fronts) {
    const std::string c = ControllerName(f.controller);
    auto row = [&](const std::string& point, const std::string& kind, double eps, bool feasible, bool dominated,
                   long dominated_by, const ScenarioSummary& s, double seed_lo, double seed_hi, const std::string& result, long evals,
                   const std::vector<double>& x) {
      std::string gains;
      for (size_t i = 0; i < x.size(); ++i)
        gains += (i ? " " : "") + f.problem.gains[i]->name + "=" + FormatDouble(x[i]);
      os << c << "," << point << "," << kind << "," << ExactCell(eps) << "," << feasible << "," << dominated << ","
         << (dominated_by >= 0 ? std::to_string(dominated_by) : std::string()) << ","
         << ExactCell(s.rmse_rad) << "," << ExactCell(RadToDeg(s.rmse_rad)) << "," << ExactCell(RadToDeg(seed_lo))
         << ","
         << ExactCell(RadToDeg(seed_hi)) << "," << ExactCell(s.effort) << "," << ExactCell(s.tv_u)
         << "," << ExactCell(s.max_abs_u) << "," << ExactCell(s.saturated_fraction) << "," << result << "," << evals
         << ","
         << gains << "\n";
    };
    double start_lo = kNaN, start_hi = kNaN;
    SeedRange(f.problem, f.start, start_lo, start_hi);
    row("start", "start", kNaN, f.start.feasible, false, -1, f.start_set, start_lo, start_hi, "", 1, f.start.x);
    for (const auto& p : f.points)
      row(std::to_string(p.index), p.kind, p.epsilon, p.feasible, p.dominated, p.dominated_by, p.set, p.rmse_seed_lo, p.rmse_seed_hi,
          p.result, p.evaluations, p.x);
  }
  return os.str();
}

json ParetoJson(const std::vector<ParetoFront>& fronts, const std::vector<EqualEffort>& comparison,
                const ParetoOptions& pareto) {
  json j;
  j["tool"] = "tra pareto";
  const bool tv = pareto.trade == Trade::kTvU;
  const std::string cost = tv ? "TV(u)" : "effort";
  j["trade"] = TradeName(pareto.trade);
  j["method"] =
      "epsilon-constraint: (0) the least mean RMSE over the scenario set from the study's gains; (1) the knee: the "
      "least mean " + cost + " with the mean RMSE within rmse_slack of (0); (points) the least mean " + cost +
      " from (1); between them, the least mean RMSE subject to mean " + cost + " <= epsilon, epsilon stepping evenly "
      "from (1)'s " + cost + " down to (points)', each point warm-started from the previous one";
  j["rmse_slack"] = pareto.rmse_slack;
  j["points_per_controller"] = pareto.points;
  j["points_note"] = PointsNote(pareto.points, cost);
  json fs = json::array();
  for (const auto& f : fronts) {
    json pts = json::array();
    for (const auto& p : f.points)
      pts.push_back({{"point", p.index},
                     {"kind", p.kind},
                     {"epsilon", Num(p.epsilon)},
                     {"feasible", p.feasible},
                     {"dominated", p.dominated},
                     {"dominated_by", p.dominated_by >= 0 ? json(p.dominated_by) : json(nullptr)},
                     {"gains", GainsJson(f.problem, p.x)},
                     {"rmse_rad", Num(p.set.rmse_rad)},
                     {"rmse_deg", Num(RadToDeg(p.set.rmse_rad))},
                     {"rmse_deg_seed_range", {Num(RadToDeg(p.rmse_seed_lo)), Num(RadToDeg(p.rmse_seed_hi))}},
                     {"effort", Num(p.set.effort)},
                     {"tv_u", Num(p.set.tv_u)},
                     {"max_abs_u", Num(p.set.max_abs_u)},
                     {"saturated_fraction", Num(p.set.saturated_fraction)},
                     {"result", p.result},
                     {"evaluations", p.evaluations},
                     {"converged", !p.convergence.still_falling},
                     {"convergence", StageConvergenceJson(p.convergence)}});
    json scen = json::array();
    for (const auto& s : f.problem.scenarios) scen.push_back({{"name", s.name}, {"file", s.file}});
    json bounds = json::object();
    for (size_t i = 0; i < f.problem.gains.size(); ++i)
      bounds[f.problem.gains[i]->name] = {{"lower", f.problem.lower[i]}, {"upper", f.problem.upper[i]},
                                          {"unit", f.problem.gains[i]->unit}};
    bool front_converged = true;
    for (const auto& p : f.points) front_converged = front_converged && !p.convergence.still_falling;
    fs.push_back({{"controller", ControllerName(f.controller)},
                  {"converged", front_converged},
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
  bool converged = true;
  for (const auto& f : fronts)
    for (const auto& p : f.points) converged = converged && !p.convergence.still_falling;
  j["converged"] = converged;
  j["convergence_rule"] = ConvergenceRule();
  j["convergence_threshold"] = kStillFallingThreshold;
  json cmp = json::array();
  for (const auto& row : comparison) {
    json r = {{TradeName(pareto.trade), row.effort}};
    for (size_t i = 0; i < fronts.size(); ++i)
      r[std::string(ControllerName(fronts[i].controller)) + "_rmse_deg"] = Num(RadToDeg(row.rmse_rad[i]));
    cmp.push_back(r);
  }
  j[tv ? "equal_tv_u" : "equal_effort"] = cmp;
  if (tv) j["equal_effort"] = json::array();
  return j;
}

}  // namespace tra::optimize
