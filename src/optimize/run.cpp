#include "optimize/run.hpp"

#include "base/parallel.hpp"

namespace tra::optimize {

OptimizationOutcome RunOptimization(const Problem& problem, const ObjectiveSpec& spec, const DriverPlan& plan,
                                    int threads, const ProgressFn& progress, SampleFunction samples) {
  threads = ResolveThreads(threads);
  if (!samples) samples = SimulationSamples(problem, threads);
  Objective objective(problem, spec, std::move(samples), threads);
  Driver driver(objective, progress);
  OptimizationOutcome out;
  out.threads = threads;
  driver.Start();
  out.stages.push_back(driver.RunStage(plan.main, problem.start));
  if (plan.polish) out.stages.push_back(driver.RunStage(plan.polish_stage, driver.Best().x));
  out.wall_s = driver.Elapsed();
  out.compute_s = driver.compute_seconds();
  out.computed = driver.computed();
  out.best = driver.BestIndex();
  out.history = driver.history();
  out.normalizers = objective.normalizers();
  return out;
}

}  // namespace tra::optimize
