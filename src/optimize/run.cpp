#include "optimize/run.hpp"

#include <algorithm>
#include <cmath>

#include "base/number.hpp"
#include "base/parallel.hpp"
#include "montecarlo/sampler.hpp"

namespace tra::optimize {
namespace {

// The plan's stages from x0, their phases prefixed (the widened re-runs: "widen1 main").
void RunPlan(Driver& driver, const DriverPlan& plan, const std::vector<double>& x0, const std::string& prefix,
             std::vector<StageResult>& stages) {
  StageSettings main = plan.main;
  main.phase = prefix + main.phase;
  stages.push_back(driver.RunStage(main, x0));
  if (!plan.polish) return;
  StageSettings polish = plan.polish_stage;
  polish.phase = prefix + polish.phase;
  stages.push_back(driver.RunStage(polish, driver.Best().x));
}

bool LogScaled(double lower, double upper) { return lower > 0 && upper >= 100 * lower; }

// The global phase: plan.main from every start point, the best of each kept.
void MultiStart(Driver& driver, const Problem& problem, const DriverPlan& plan, OptimizationOutcome& out) {
  out.start_points = StartPoints(problem, plan.starts, plan.start_seed);
  std::vector<Evaluation> ends;
  for (size_t j = 0; j < out.start_points.size(); ++j) {
    StageSettings main = plan.main;
    main.phase = "multistart " + std::to_string(j);
    const StageResult r = driver.RunStage(main, out.start_points[j]);
    out.stages.push_back(r);
    ends.push_back(driver.history().at(static_cast<size_t>(r.best)));
  }
  out.optima = DistinctOptima(problem, ends);
  if (plan.polish) out.stages.push_back(driver.RunStage(plan.polish_stage, driver.Best().x));
}

}  // namespace

double ScaledGain(double x, double lower, double upper) {
  if (upper <= lower) return 0;
  if (LogScaled(lower, upper)) return std::log(x / lower) / std::log(upper / lower);
  return (x - lower) / (upper - lower);
}

std::vector<std::vector<double>> StartPoints(const Problem& problem, long n, unsigned long seed) {
  std::vector<std::vector<double>> out = {problem.start};
  const size_t d = problem.gains.size();
  const montecarlo::Sampler sobol(montecarlo::Sampling::kSobol, seed, static_cast<std::uint64_t>(n), d);
  for (long j = 1; j < n; ++j) {
    const std::vector<double> u = sobol.Point(static_cast<std::uint64_t>(j - 1));
    std::vector<double> x(d);
    for (size_t i = 0; i < d; ++i) {
      const double lo = problem.lower[i], hi = problem.upper[i];
      x[i] = LogScaled(lo, hi) ? lo * std::pow(hi / lo, u[i]) : lo + u[i] * (hi - lo);
      x[i] = std::min(std::max(x[i], lo), hi);
    }
    out.push_back(std::move(x));
  }
  return out;
}

std::vector<LocalOptimum> DistinctOptima(const Problem& problem, const std::vector<Evaluation>& ends) {
  auto close = [&problem](const std::vector<double>& a, const std::vector<double>& b) {
    for (size_t i = 0; i < a.size(); ++i)
      if (std::fabs(ScaledGain(a[i], problem.lower[i], problem.upper[i]) -
                    ScaledGain(b[i], problem.lower[i], problem.upper[i])) > 0.01)
        return false;
    return true;
  };
  std::vector<LocalOptimum> out;
  for (size_t j = 0; j < ends.size(); ++j) {
    const Evaluation& e = ends[j];
    auto same = std::find_if(out.begin(), out.end(), [&](const LocalOptimum& o) { return close(o.x, e.x); });
    if (same == out.end()) {
      out.push_back({e.x, e.J, e.feasible, {}});
      same = out.end() - 1;
    } else if ((e.feasible && !same->feasible) || (e.feasible == same->feasible && e.J < same->J)) {
      same->J = e.J;
      same->feasible = e.feasible;
    }
    same->starts.push_back(static_cast<long>(j));
  }
  std::stable_sort(out.begin(), out.end(), [](const LocalOptimum& a, const LocalOptimum& b) {
    return a.feasible != b.feasible ? a.feasible : a.J < b.J;
  });
  return out;
}

Chattering ChatteringOf(const Evaluation& start, const Evaluation& best, double limit) {
  Chattering c;
  c.limit = limit;
  c.tv_ratio = SummarizeSet(best).tv_u / SummarizeSet(start).tv_u;
  c.warning = c.tv_ratio > limit;
  return c;
}

std::string BoundFlagText(BoundSide side, double x, double lower, double upper) {
  if (side == BoundSide::kNone) return "";
  const bool on = AtBound(x, lower, upper, kOnBoundTol) == side;
  return std::string(on ? "at " : "near ") + BoundSideName(side) + " bound";
}

long ValidationSamples(const OptimizeOptions& options, const Problem& problem) {
  return options.validation_samples > 0 ? options.validation_samples : 4 * problem.samples();
}

bool WidenBounds(Problem& problem, const std::vector<double>& x, const DriverPlan& plan, long round,
                 OptimizationOutcome& outcome) {
  const std::vector<BoundSide> at = AtBounds(problem.lower, problem.upper, x, plan.bound_tol);
  bool moved = false;
  for (size_t i = 0; i < at.size(); ++i) {
    if (at[i] == BoundSide::kNone) continue;
    const bool upper = at[i] == BoundSide::kUpper;
    double& bound = upper ? problem.upper[i] : problem.lower[i];
    const double to = upper ? bound * plan.widen_factor : bound / plan.widen_factor;
    const std::string what = problem.gains[i]->name + ": " + BoundSideName(at[i]) + " bound " + FormatDouble(bound);
    if (bound == 0 || !(upper ? to > bound : to < bound)) {
      outcome.unwidenable.push_back(what + " cannot move (the edge of the gain's valid domain)");
    } else if (!IsValidGainValue(problem, i, to)) {
      outcome.unwidenable.push_back(what + " cannot move to " + FormatDouble(to) + ": not a valid gain");
    } else {
      outcome.widened.push_back({round, problem.gains[i]->name, at[i], bound, to});
      bound = to;
      moved = true;
    }
  }
  return moved;
}

OptimizationOutcome RunOptimization(const Problem& problem, const ObjectiveSpec& spec, const DriverPlan& plan,
                                    int threads, const ProgressFn& progress, SampleFunction samples,
                                    const DriverHooks& hooks) {
  threads = ResolveThreads(threads);
  Problem work = problem;  // its bounds may widen; the objective and the driver read them from here
  const bool simulated = !samples;
  if (!samples) samples = SimulationSamples(work, threads);
  Objective objective(work, spec, std::move(samples), threads);
  objective.AllowExactGradient(simulated);
  Driver driver(objective, progress);
  driver.SetHooks(hooks);
  OptimizationOutcome out;
  out.threads = threads;
  driver.Start();
  try {
    if (plan.starts > 1) MultiStart(driver, work, plan, out);
    else RunPlan(driver, plan, work.start, "", out.stages);
    for (long round = 1; plan.widen_factor > 1 && round <= plan.widen_rounds; ++round) {
      if (!WidenBounds(work, driver.Best().x, plan, round, out)) break;
      RunPlan(driver, plan, driver.Best().x, "widen" + std::to_string(round) + " ", out.stages);
    }
  } catch (const Interrupted& stop) {
    out.interrupted = stop.signal();
    out.history = driver.history();
    return out;
  }
  out.wall_s = driver.Elapsed();
  out.compute_s = driver.compute_seconds();
  out.computed = driver.computed();
  out.exact_gradients = driver.exact_gradients();
  out.difference_gradients = driver.difference_gradients();
  out.why_differences = driver.why_differences();
  out.exact_constraint_gradients = driver.exact_constraint_gradients();
  out.difference_constraint_gradients = driver.difference_constraint_gradients();
  out.why_constraint_differences = driver.why_constraint_differences();
  out.simulations = driver.simulations();
  out.differentiated_simulations = driver.differentiated_simulations();
  out.best = driver.BestIndex();
  out.history = driver.history();
  out.normalizers = objective.normalizers();
  out.lower = work.lower;
  out.upper = work.upper;
  out.at_bound = AtBounds(work.lower, work.upper, out.best_evaluation().x, plan.bound_tol);
  out.convergence = AssessRun(out.history, out.stages);
  return out;
}

}  // namespace tra::optimize
