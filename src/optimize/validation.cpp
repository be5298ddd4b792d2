#include "optimize/validation.hpp"

#include <cmath>
#include <stdexcept>

#include <boost/math/distributions/students_t.hpp>

#include "base/parallel.hpp"

namespace tra::optimize {

Problem HeldOutProblem(const Problem& training, long samples) {
  if (samples < 1) throw std::invalid_argument("HeldOutProblem: samples must be >= 1");
  Problem p = training;
  const long scenarios = static_cast<long>(training.scenarios.size());
  p.seed_offset = training.seed_offset + static_cast<std::uint64_t>(training.seeds);
  if (training.robust) {  // new uncertain samples, each with new noise seeds
    p.draw_offset = training.draw_offset + training.draws;
    p.draws = (samples + scenarios * training.seeds - 1) / (scenarios * training.seeds);
  } else {
    p.seeds = (samples + scenarios - 1) / scenarios;
  }
  return p;
}

std::vector<double> PairedInterval(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.empty()) throw std::invalid_argument("PairedInterval: sizes differ or are 0");
  const double n = static_cast<double>(a.size());
  double mean = 0;
  for (size_t i = 0; i < a.size(); ++i) mean += (b[i] - a[i]) / n;
  if (a.size() == 1) return {mean, mean, mean};
  double ss = 0;
  for (size_t i = 0; i < a.size(); ++i) ss += (b[i] - a[i] - mean) * (b[i] - a[i] - mean);
  const double se = std::sqrt(ss / (n - 1) / n);
  const double t = boost::math::quantile(boost::math::students_t(n - 1), 0.975);
  return {mean, mean - t * se, mean + t * se};
}

ValidationResult ValidateOnHeldOut(const Problem& training, const ObjectiveSpec& spec, const Normalizers& normalizers,
                                   const Evaluation& train_start, const Evaluation& train_best, long samples,
                                   int threads, const SampleFactory& factory) {
  const Problem held = HeldOutProblem(training, samples);
  threads = ResolveThreads(threads);
  Objective objective(held, spec, factory ? factory(held) : SimulationSamples(held, threads), threads);
  objective.SetNormalizers(normalizers);
  ValidationResult v;
  v.samples = held.samples();
  v.seeds_per_scenario = held.seeds;
  v.draws_per_scenario = held.draws;
  v.first_draw = held.draw_offset;
  v.first_seed_offset = held.seed_offset;
  for (const auto& s : held.scenarios) v.held_out = v.held_out && !s.noise;
  v.train_J_start = train_start.J;
  v.train_J_best = train_best.J;
  v.start = objective.Evaluate(train_start.x, /*check_bounds=*/false);
  v.start.phase = "validation start";
  v.best = objective.Evaluate(train_best.x, /*check_bounds=*/false);
  v.best.phase = "validation best";
  v.J_start = v.start.J;
  v.J_best = v.best.J;
  const std::vector<double> ci = PairedInterval(v.start.costs, v.best.costs);
  v.mean_difference = ci[0];
  v.ci_low = ci[1];
  v.ci_high = ci[2];
  v.best_feasible = v.best.feasible;
  v.validated = v.held_out && v.best_feasible && v.ci_high < 0;
  return v;
}

}  // namespace tra::optimize
