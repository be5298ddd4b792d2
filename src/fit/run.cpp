#include "fit/run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>

#include "base/errors.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"

namespace tra::fit {
namespace {

// Points within this fraction of every range of each other are the same minimum.
constexpr double kSameTolerance = 1e-3;
// Local fits from a profile's lowest point, at most, per combination; and how much lower (in
// units of the profile threshold) that point must be.
constexpr int kMaxPolish = 3;
constexpr double kPolishGain = 1e-3;

// The lowest cost among the evaluated starts, the earliest on ties.
long BestStart(const std::vector<StartResult>& starts) {
  long best = -1;
  for (size_t i = 0; i < starts.size(); ++i)
    if (starts[i].start_ok && (best < 0 || starts[i].cost < starts[static_cast<size_t>(best)].cost))
      best = static_cast<long>(i);
  return best;
}

// Whether y lies inside the 95 % intervals of the minimum at x (analysis a) in every parameter.
bool Inside(const std::vector<Parameter>& parameters, const std::vector<double>& x, const Analysis& a,
            const std::vector<double>& y) {
  for (size_t j = 0; j < parameters.size(); ++j) {
    const ParameterStats& s = a.parameters[j];
    const bool in = (y[j] >= s.gn_lower95 && y[j] <= s.gn_upper95) ||
                    std::fabs(y[j] - x[j]) <= kSameTolerance * parameters[j].range();
    if (!in) return false;
  }
  return true;
}

class Combination {
 public:
  Combination(const Evaluator& evaluator, const FitOptions& options, int threads, long& evaluations)
      : evaluator_(evaluator), options_(options), threads_(threads), evaluations_(evaluations) {}

  // The distinct minima of the local fits' end points (the header's rule), the lowest cost first.
  std::vector<Minimum> Minima(const std::vector<StartResult>& starts) {
    std::vector<long> order;
    for (size_t i = 0; i < starts.size(); ++i)
      if (starts[i].start_ok) order.push_back(static_cast<long>(i));
    std::stable_sort(order.begin(), order.end(), [&](long a, long b) {
      return starts[static_cast<size_t>(a)].cost < starts[static_cast<size_t>(b)].cost;
    });
    std::vector<Minimum> minima;
    for (long i : order) Add(minima, starts, i);
    return minima;
  }

  // The end point of local fit i joins a minimum or starts one; the minima stay sorted by cost.
  void Add(std::vector<Minimum>& minima, const std::vector<StartResult>& starts, long i) {
    const std::vector<Parameter>& parameters = evaluator_.parameters();
    const std::vector<double>& y = starts[static_cast<size_t>(i)].x;
    for (Minimum& m : minima) {
      if (!Inside(parameters, m.x, m.analysis, y)) continue;
      m.starts.push_back(i);
      return;
    }
    Minimum candidate = Analysed(y);
    if (!candidate.at.ok) return;  // not reproducible (cannot happen for a deterministic model)
    for (Minimum& m : minima) {
      if (!Inside(parameters, y, candidate.analysis, m.x)) continue;
      m.starts.push_back(i);
      return;
    }
    candidate.starts.push_back(i);
    minima.push_back(std::move(candidate));
    std::stable_sort(minima.begin(), minima.end(),
                     [](const Minimum& a, const Minimum& b) { return a.cost() < b.cost(); });
  }

  // Checks the best minimum's intervals; while a profile meets a lower chi2, a local fit from
  // there joins the starts and the new best is checked in turn.
  void CheckBest(CombinationFit& fit) {
    for (int round = 0; round <= kMaxPolish && !fit.minima.empty(); ++round) {
      Minimum& best = fit.minima.front();
      if (!best.checked) Check(best);
      const Analysis& a = best.analysis;
      size_t lowest = a.parameters.size();
      for (size_t j = 0; j < a.parameters.size(); ++j) {
        const Profile& p = a.parameters[j].profile;
        if (p.computed && p.lowest_chi2 < best.cost() - kPolishGain * a.threshold &&
            (lowest == a.parameters.size() || p.lowest_chi2 < a.parameters[lowest].profile.lowest_chi2))
          lowest = j;
      }
      if (lowest == a.parameters.size() || round == kMaxPolish) return;
      StartResult r = LocalFit(evaluator_, a.parameters[lowest].profile.lowest_x, options_, threads_);
      r.origin = "the profile of " + evaluator_.parameters()[lowest].name;
      evaluations_ += r.evaluations;
      fit.starts.push_back(std::move(r));
      const long i = static_cast<long>(fit.starts.size()) - 1;
      if (fit.starts.back().cost < fit.starts[static_cast<size_t>(fit.best)].cost) fit.best = i;
      Add(fit.minima, fit.starts, i);
    }
  }

  void Check(Minimum& m) {
    evaluations_ += CheckIntervals(evaluator_, m.x, m.at, options_, threads_, m.analysis);
    m.checked = true;
  }

 private:
  Minimum Analysed(const std::vector<double>& x) {
    Minimum m;
    m.x = x;
    m.at = evaluator_.Evaluate(x, threads_);
    ++evaluations_;
    if (!m.at.ok) return m;
    m.jacobian = ComputeJacobian(evaluator_, x, m.at, options_, threads_);
    evaluations_ += m.jacobian.evaluations;
    m.analysis = Analyse(evaluator_.parameters(), evaluator_.problem().absolute_sigma(), x, m.at, m.jacobian, options_);
    m.diagnostics = ResidualDiagnostics(evaluator_.problem(), m.at.residuals);
    return m;
  }

  const Evaluator& evaluator_;
  const FitOptions& options_;
  int threads_;
  long& evaluations_;
};

// The rivals of the best minimum over every combination (the header's rule).
Uniqueness Compare(const FitOutcome& outcome) {
  Uniqueness u;
  const Minimum& best = outcome.Best().Best();
  const Analysis& a = best.analysis;
  u.scale = std::isfinite(a.residual_variance) && a.residual_variance > 0 ? a.residual_variance : 1.0;
  for (size_t c = 0; c < outcome.combinations.size(); ++c) {
    const CombinationFit& fit = outcome.combinations[c];
    for (size_t m = 0; m < fit.minima.size(); ++m) {
      if (static_cast<long>(c) == outcome.best && m == 0) continue;
      Rival r;
      r.combination = c;
      r.minimum = m;
      r.delta_chi2 = fit.minima[m].cost() - best.cost();
      r.scaled = r.delta_chi2 / u.scale;
      if (r.scaled < u.threshold) u.rivals.push_back(r);
    }
  }
  std::sort(u.rivals.begin(), u.rivals.end(), [](const Rival& l, const Rival& r) { return l.delta_chi2 < r.delta_chi2; });
  u.unique = u.rivals.empty();
  return u;
}

}  // namespace

std::string UniquenessRule() {
  return "two minima explain the data equally when their chi2 differ by less than chi2_1(0.95) = 3.84 times s^2 "
         "(the best minimum's scale: 1 with the sigmas given and no misfit, chi2/dof when estimated or scaled); "
         "minima are distinct when each lies outside the other's 95 % intervals";
}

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
    results[static_cast<size_t>(job)].origin = s == 0 ? "the study's values" : "Sobol point " + std::to_string(s);
    if (progress) progress(++done, jobs);
  });

  std::vector<Combination> analysers;
  for (size_t c = 0; c < combinations.size(); ++c) {
    analysers.emplace_back(*evaluators[c], options, outcome.threads, outcome.evaluations);
    CombinationFit fit;
    fit.assignment = combinations[c];
    fit.starts.assign(results.begin() + static_cast<long>(c * starts.size()),
                      results.begin() + static_cast<long>((c + 1) * starts.size()));
    for (const StartResult& s : fit.starts) outcome.evaluations += s.evaluations;
    fit.best = BestStart(fit.starts);
    fit.at_start = evaluators[c]->Evaluate(problem.Start(), outcome.threads);
    ++outcome.evaluations;
    if (fit.best >= 0) fit.minima = analysers[c].Minima(fit.starts);
    analysers[c].CheckBest(fit);
    if (fit.ok() && (outcome.best < 0 || fit.cost() < outcome.combinations[static_cast<size_t>(outcome.best)].cost()))
      outcome.best = static_cast<long>(c);
    outcome.combinations.push_back(std::move(fit));
  }
  if (outcome.best < 0) {
    const StartResult& first = outcome.combinations.front().starts.front();
    throw SimulationFailure("no start of any combination could be simulated; the first: " + first.message);
  }
  outcome.uniqueness = Compare(outcome);
  for (size_t c = 0; c < outcome.combinations.size(); ++c) {
    std::vector<Minimum>& minima = outcome.combinations[c].minima;
    for (size_t m = 0; m < minima.size(); ++m) {
      bool rival = false;
      for (const Rival& r : outcome.uniqueness.rivals) rival = rival || (r.combination == c && r.minimum == m);
      if (minima[m].checked) continue;
      if (rival)
        analysers[c].Check(minima[m]);
      else
        MarkUnchecked(minima[m].analysis);
    }
  }
  outcome.simulations = outcome.evaluations * static_cast<long>(problem.runs.size());
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return outcome;
}

}  // namespace tra::fit
