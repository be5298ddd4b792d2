#include "fit/run.hpp"

#include <atomic>
#include <chrono>
#include <memory>

#include "base/errors.hpp"
#include "base/parallel.hpp"

namespace tra::fit {
namespace {

// The lowest cost among the evaluated starts, the earliest on ties.
long BestStart(const std::vector<StartResult>& starts) {
  long best = -1;
  for (size_t i = 0; i < starts.size(); ++i)
    if (starts[i].start_ok && (best < 0 || starts[i].cost < starts[static_cast<size_t>(best)].cost))
      best = static_cast<long>(i);
  return best;
}

void AnalyseBest(const Evaluator& evaluator, const FitOptions& options, int threads, CombinationFit& fit) {
  fit.at_start = evaluator.Evaluate(evaluator.problem().Start(), threads);
  if (!fit.ok()) return;
  fit.at_best = evaluator.Evaluate(fit.x(), threads);
  fit.jacobian = ComputeJacobian(evaluator, fit.x(), fit.at_best, options, threads);
  fit.analysis = Analyse(evaluator.problem(), fit.x(), fit.at_best, fit.jacobian, options);
}

}  // namespace

FitOutcome RunFit(const Problem& problem, const FitOptions& options, const FitProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  FitOutcome outcome;
  outcome.threads = ResolveThreads(static_cast<int>(options.threads));
  const std::vector<Assignment> combinations = problem.Combinations();
  const std::vector<std::vector<double>> starts = StartPoints(problem, options.starts);
  SimulatorPool pool;
  std::vector<std::unique_ptr<Evaluator>> evaluators;
  for (const Assignment& a : combinations) evaluators.push_back(std::make_unique<Evaluator>(problem, a, pool));

  // Every (combination, start) is one job; spare threads go to the runs of an evaluation.
  const long jobs = static_cast<long>(combinations.size() * starts.size());
  const int inner = std::max(1, outcome.threads / static_cast<int>(std::min<long>(jobs, outcome.threads)));
  std::vector<StartResult> results(static_cast<size_t>(jobs));
  std::atomic<long> done{0};
  ParallelFor(jobs, outcome.threads, [&](long job, int) {
    const size_t c = static_cast<size_t>(job) / starts.size(), s = static_cast<size_t>(job) % starts.size();
    results[static_cast<size_t>(job)] = LocalFit(*evaluators[c], starts[s], options, inner);
    if (progress) progress(++done, jobs);
  });

  for (size_t c = 0; c < combinations.size(); ++c) {
    CombinationFit fit;
    fit.assignment = combinations[c];
    fit.starts.assign(results.begin() + static_cast<long>(c * starts.size()),
                      results.begin() + static_cast<long>((c + 1) * starts.size()));
    fit.best = BestStart(fit.starts);
    AnalyseBest(*evaluators[c], options, outcome.threads, fit);
    for (const StartResult& s : fit.starts) outcome.evaluations += s.evaluations;
    outcome.evaluations += fit.jacobian.evaluations + 1 + (fit.ok() ? 1 : 0);
    if (fit.ok() && (outcome.best < 0 || fit.cost() < outcome.combinations[static_cast<size_t>(outcome.best)].cost()))
      outcome.best = static_cast<long>(c);
    outcome.combinations.push_back(std::move(fit));
  }
  outcome.simulations = outcome.evaluations * static_cast<long>(problem.runs.size());
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (outcome.best < 0) {
    const StartResult& first = outcome.combinations.front().starts.front();
    throw SimulationFailure("no start of any combination could be simulated; the first: " + first.message);
  }
  return outcome;
}

}  // namespace tra::fit
