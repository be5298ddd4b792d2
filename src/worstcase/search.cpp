#include "worstcase/search.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numeric>
#include <stdexcept>

#include <nlopt.hpp>

#include "base/number.hpp"
#include "base/parallel.hpp"
#include "montecarlo/random.hpp"
#include "montecarlo/sampler.hpp"

namespace tra::worstcase {
namespace {

// Keys of the design's Sobol shift and of the check's Latin hypercube, derived from worstcase.seed.
constexpr std::uint64_t kTagDesign = 0x7763646573000001ULL;  // "wcdes"
constexpr std::uint64_t kTagCheck = 0x7763636b00000002ULL;   // "wcck"

// The first step of a polish, in unit-cube coordinates (a tenth of every range).
constexpr double kPolishStep = 0.1;

// What every phase shares: the objective, the box, the history and the progress.
class Run {
 public:
  Run(const Objective& objective, const Box& box, const SearchOptions& options, const SearchProgress& progress)
      : objective_(objective), box_(box), options_(options), progress_(progress),
        threads_(ResolveThreads(options.threads)) {}

  // One evaluation at unit point t on `worker` (its index is set when it joins the history).
  Evaluation Evaluate(const std::vector<double>& t, Phase phase, int polish, int worker) {
    Evaluation e;
    e.phase = phase;
    e.polish = polish;
    e.inputs = box_.At(t);
    const Sample s = objective_(e.inputs, worker);
    e.status = s.status;
    e.reported = s.reported;
    e.stop = s.stop;
    if (s.usable()) {
      e.value = s.value;
    } else {
      e.status = s.status == Status::kOk ? Status::kNonFiniteMetric : s.status;
      e.message = s.message.empty() ? StatusName(e.status) : s.message;
    }
    const long done = ++done_;
    if (progress_) {
      double largest;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (std::isfinite(e.value) && !(e.value <= largest_)) largest_ = e.value;
        largest = largest_;
      }
      progress_(done, phase, largest);
    }
    return e;
  }

  // Evaluates the unit points in parallel; appends them to the history in
  // their order, up to the first that stops the search (points after one
  // known to stop it are not evaluated; those evaluated meanwhile are dropped).
  void Batch(const std::vector<std::vector<double>>& points, Phase phase) {
    if (result.stopped()) return;
    std::vector<Evaluation> evals(points.size());
    std::atomic<long> first_stop{std::numeric_limits<long>::max()};
    ParallelFor(static_cast<long>(points.size()), threads_, [&](long i, int worker) {
      if (i > first_stop.load()) return;
      evals[static_cast<size_t>(i)] = Evaluate(points[static_cast<size_t>(i)], phase, -1, worker);
      if (evals[static_cast<size_t>(i)].stop) LowerTo(first_stop, i);
    });
    for (long i = 0; i < static_cast<long>(evals.size()) && i <= first_stop.load(); ++i)
      Append(std::move(evals[static_cast<size_t>(i)]));
  }

  // Appends evaluations made in sequence (an NLopt run), up to the first that stops the search.
  void AppendAll(std::vector<Evaluation>& evals) {
    for (auto& e : evals)
      if (!result.stopped()) Append(std::move(e));
  }

  static void LowerTo(std::atomic<long>& target, long value) {
    long now = target.load();
    while (value < now && !target.compare_exchange_weak(now, value)) {
    }
  }

  void Append(Evaluation e) {
    e.index = static_cast<long>(result.history.size());
    if (e.stop && !result.stopped()) result.stopped_at = e.index;
    if (std::isfinite(e.value)) {
      ++result.evidence.usable;
      if (!result.found() || e.value > result.value) {
        result.value = e.value;
        result.inputs = e.inputs;
        result.index = e.index;
      }
    } else if (result.first_refusal.empty()) {
      result.first_refusal = e.message;
    }
    result.history.push_back(std::move(e));
  }

  // What NLopt sees for an unusable point: the smallest usable value of the
  // design, so that such points are never preferred yet distort no model by a huge value.
  double Floor() const {
    double floor = result.value;
    for (const auto& e : result.history)
      if (std::isfinite(e.value)) floor = std::min(floor, e.value);
    return floor;
  }

  // One NLopt run on the unit cube (maximising) from t; its evaluations in order, its stop reason.
  std::string Optimise(nlopt::algorithm algorithm, int evals, std::vector<double>& t, Phase phase, int polish,
                       int worker, std::vector<Evaluation>& out) {
    const unsigned n = static_cast<unsigned>(t.size());
    nlopt::opt opt(algorithm, n);
    struct Data {
      Run* run;
      nlopt::opt* opt;
      Phase phase;
      int polish, worker;
      double floor;
      std::vector<Evaluation>* out;
    } data{this, &opt, phase, polish, worker, Floor(), &out};
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_max_objective(
        [](unsigned k, const double* x, double* /*grad*/, void* p) {
          auto& d = *static_cast<Data*>(p);
          // A polish numbered after one that stopped the search is dropped from the history: it ends at once.
          if (d.phase == Phase::kPolish && d.polish > d.run->stopped_polish_.load()) {
            d.opt->force_stop();
            return d.floor;
          }
          d.out->push_back(d.run->Evaluate(std::vector<double>(x, x + k), d.phase, d.polish, d.worker));
          if (d.out->back().stop) {
            if (d.phase == Phase::kPolish) LowerTo(d.run->stopped_polish_, d.polish);
            d.opt->force_stop();
          }
          const double v = d.out->back().value;
          return std::isfinite(v) ? v : d.floor;
        },
        &data);
    opt.set_maxeval(evals);
    opt.set_xtol_abs(1e-6);
    if (algorithm != nlopt::GN_DIRECT_L) opt.set_initial_step(kPolishStep);
    std::string reason;
    try {
      double f = 0;
      opt.optimize(t, f);
      const char* name = nlopt_result_to_string(static_cast<nlopt_result>(opt.last_optimize_result()));
      reason = name ? name : "?";
    } catch (const nlopt::forced_stop&) {
      reason = "stopped by the objective";
    } catch (const std::exception& e) {
      reason = std::string("stopped: ") + e.what();
    }
    return std::string(algorithm == nlopt::GN_DIRECT_L ? "GN_DIRECT_L " : "LN_BOBYQA ") + reason;
  }

  // A polish from unit point t; its evaluations join the history afterwards (Append).
  // `polish`: its number among the polishes, -1 for the check's.
  Polish PolishFrom(const std::vector<double>& t0, int polish, int worker, std::vector<Evaluation>& out) {
    Polish p;
    std::vector<double> t = t0;
    const Phase phase = polish >= 0 ? Phase::kPolish : Phase::kCheckPolish;
    p.stop = Optimise(nlopt::LN_BOBYQA, options_.local_evals, t, phase, polish, worker, out);
    p.evaluations = static_cast<long>(out.size());
    p.end_value = -std::numeric_limits<double>::infinity();
    for (const auto& e : out)
      if (std::isfinite(e.value) && e.value > p.end_value) {
        p.end_value = e.value;
        p.end = box_.Unit(e.inputs);
      }
    return p;
  }

  std::size_t d() const { return box_.dimensions(); }
  const Box& box() const { return box_; }
  const SearchOptions& options() const { return options_; }
  int threads() const { return threads_; }

  Maximum result;

 private:
  const Objective& objective_;
  const Box& box_;
  const SearchOptions& options_;
  const SearchProgress& progress_;
  const int threads_;
  std::atomic<long> done_{0};
  std::atomic<long> stopped_polish_{std::numeric_limits<long>::max()};  // the first polish that stopped the search
  std::mutex mutex_;
  double largest_ = std::numeric_limits<double>::quiet_NaN();
};

std::vector<std::vector<double>> SamplerPoints(montecarlo::Sampling sampling, std::uint64_t key, long n, std::size_t d) {
  std::vector<std::vector<double>> points;
  if (n <= 0) return points;
  const montecarlo::Sampler sampler(sampling, key, static_cast<std::uint64_t>(n), d);
  for (long i = 0; i < n; ++i) points.push_back(sampler.Point(static_cast<std::uint64_t>(i)));
  return points;
}

// The usable evaluations so far, best first (ties: the earlier), that lie at
// least `distance` from every one taken before; at most `count`.
std::vector<long> DistinctBest(const Maximum& m, const Box& box, long count, double distance) {
  std::vector<long> order;
  for (const auto& e : m.history)
    if (std::isfinite(e.value)) order.push_back(e.index);
  std::stable_sort(order.begin(), order.end(), [&](long a, long b) {
    return m.history[static_cast<size_t>(a)].value > m.history[static_cast<size_t>(b)].value;
  });
  std::vector<long> taken;
  std::vector<std::vector<double>> units;
  for (long i : order) {
    if (static_cast<long>(taken.size()) >= count) break;
    const std::vector<double> u = box.Unit(m.history[static_cast<size_t>(i)].inputs);
    bool distinct = true;
    for (const auto& v : units) distinct = distinct && NormalisedDistance(u, v) >= distance;
    if (!distinct) continue;
    taken.push_back(i);
    units.push_back(u);
  }
  return taken;
}

// Single-linkage clusters of the polishes' end points (closer than `distance`
// is one maximum), numbered by their best value; returns their count.
long Cluster(std::vector<Polish>& polishes, double distance) {
  const size_t n = polishes.size();
  std::vector<size_t> parent(n);
  std::iota(parent.begin(), parent.end(), size_t{0});
  auto root = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if (!polishes[i].end.empty() && !polishes[j].end.empty() &&
          NormalisedDistance(polishes[i].end, polishes[j].end) < distance)
        parent[root(i)] = root(j);
  // Number the clusters by the best end value in each (ties: the earlier polish).
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return polishes[a].end_value > polishes[b].end_value; });
  std::vector<int> id(n, -1);
  int clusters = 0;
  for (size_t i : order) {
    const size_t r = root(i);
    if (id[r] < 0) id[r] = clusters++;
    polishes[i].cluster = id[r];
  }
  return clusters;
}

}  // namespace

std::vector<double> Box::At(const std::vector<double>& t) const {
  std::vector<double> x(t.size());
  for (size_t j = 0; j < t.size(); ++j) {
    const double tj = std::clamp(t[j], 0.0, 1.0);
    x[j] = tj >= 1 ? hi[j] : std::min(hi[j], lo[j] + tj * (hi[j] - lo[j]));
  }
  return x;
}

std::vector<double> Box::Unit(const std::vector<double>& x) const {
  std::vector<double> t(x.size());
  for (size_t j = 0; j < x.size(); ++j) t[j] = hi[j] > lo[j] ? (x[j] - lo[j]) / (hi[j] - lo[j]) : 0.5;
  return t;
}

bool Sample::usable() const { return status == Status::kOk && std::isfinite(value); }

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kCentre: return "centre";
    case Phase::kVertex: return "vertex";
    case Phase::kDesign: return "design";
    case Phase::kGlobal: return "global";
    case Phase::kPolish: return "polish";
    case Phase::kCheck: return "check";
    case Phase::kCheckPolish: return "check_polish";
  }
  return "?";
}

long VertexCount(const SearchOptions& options, std::size_t d) {
  if (d >= 31) return 0;
  const long vertices = 1L << d;
  return vertices <= options.max_vertices ? vertices : 0;
}

long EvaluationBudget(const SearchOptions& options, std::size_t d) {
  return 1 + VertexCount(options, d) + options.design_points + options.global_evals +
         static_cast<long>(options.polishes) * options.local_evals + options.check_points + options.local_evals;
}

double NormalisedDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t j = 0; j < a.size(); ++j) s += (a[j] - b[j]) * (a[j] - b[j]);
  return a.empty() ? 0 : std::sqrt(s / static_cast<double>(a.size()));
}

Maximum Maximise(const Objective& objective, const Box& box, const SearchOptions& options,
                 const SearchProgress& progress) {
  const size_t d = box.dimensions();
  if (d == 0 || box.hi.size() != d) throw std::invalid_argument("Maximise: the box has no dimension");
  for (size_t j = 0; j < d; ++j)
    if (!std::isfinite(box.lo[j]) || !std::isfinite(box.hi[j]) || !(box.lo[j] <= box.hi[j]) ||
        !std::isfinite(box.hi[j] - box.lo[j]))
      throw std::invalid_argument("Maximise: input " + std::to_string(j) + " has the range [" +
                                  FormatDouble(box.lo[j]) + ", " + FormatDouble(box.hi[j]) + "]");
  Run run(objective, box, options, progress);
  Maximum& m = run.result;
  Evidence& ev = m.evidence;

  // 1. The design: the centre, the vertices, the Sobol points.
  run.Batch({std::vector<double>(d, 0.5)}, Phase::kCentre);
  ev.vertices = VertexCount(options, d);
  std::vector<std::vector<double>> vertices;
  for (long k = 0; k < ev.vertices; ++k) {
    std::vector<double> t(d);
    for (size_t j = 0; j < d; ++j) t[j] = static_cast<double>((k >> j) & 1);
    vertices.push_back(t);
  }
  run.Batch(vertices, Phase::kVertex);
  run.Batch(SamplerPoints(montecarlo::Sampling::kSobol, montecarlo::Derive(options.seed, kTagDesign),
                          options.design_points, d),
            Phase::kDesign);
  ev.design_points = options.design_points;
  const auto done = [&]() -> Maximum& {
    ev.evaluations = static_cast<long>(m.history.size());
    return m;
  };
  if (!m.found() || m.stopped()) return done();

  // 2. The global search.
  if (options.global_evals > 0) {
    std::vector<double> t = box.Unit(m.inputs);
    std::vector<Evaluation> evals;
    m.stop = run.Optimise(nlopt::GN_DIRECT_L, options.global_evals, t, Phase::kGlobal, -1, 0, evals);
    ev.global_evals = static_cast<long>(evals.size());
    run.AppendAll(evals);
    if (m.stopped()) return done();
  }

  // 3. Polishes from the best distinct points, one per thread.
  if (options.polishes > 0 && options.local_evals > 0) {
    const std::vector<long> starts = DistinctBest(m, box, options.polishes, options.distinct_distance);
    m.polishes.resize(starts.size());
    std::vector<std::vector<Evaluation>> evals(starts.size());
    ParallelFor(static_cast<long>(starts.size()), run.threads(), [&](long i, int worker) {
      const auto k = static_cast<size_t>(i);
      const Evaluation& start = m.history[static_cast<size_t>(starts[k])];
      m.polishes[k] = run.PolishFrom(box.Unit(start.inputs), static_cast<int>(i), worker, evals[k]);
      m.polishes[k].start_index = start.index;
      m.polishes[k].start_value = start.value;
    });
    for (size_t k = 0; k < evals.size(); ++k) {
      if (m.stopped()) {  // the polishes after the one that stopped the search are left out
        m.polishes.resize(k);
        break;
      }
      run.AppendAll(evals[k]);
    }
    ev.polishes = static_cast<long>(m.polishes.size());
    ev.distinct_maxima = Cluster(m.polishes, options.distinct_distance);
    for (const Polish& p : m.polishes)
      if (std::isfinite(p.end_value) && p.end_value >= m.value - 0.01 * std::fabs(m.value)) ++ev.polishes_within_1pct;
    if (m.stopped()) return done();
  }

  // 4. The check, and a polish from its worst point if that beats the case found.
  Check& check = ev.check;
  check.found_before = m.value;
  if (options.check_points > 0) {
    const size_t first = m.history.size();
    run.Batch(SamplerPoints(montecarlo::Sampling::kLhs, montecarlo::Derive(options.seed, kTagCheck),
                            options.check_points, d),
              Phase::kCheck);
    check.points = static_cast<long>(m.history.size() - first);
    long worst = -1;
    for (size_t i = first; i < m.history.size(); ++i) {
      const double v = m.history[i].value;
      if (!std::isfinite(v)) continue;
      if (!(v <= check.largest)) {
        check.largest = v;
        worst = static_cast<long>(i);
      }
      if (v > check.found_before) ++check.worse_than_found;
    }
    if (check.worse_than_found > 0 && options.local_evals > 0 && !m.stopped()) {
      std::vector<Evaluation> evals;
      run.PolishFrom(box.Unit(m.history[static_cast<size_t>(worst)].inputs), -1, 0, evals);
      run.AppendAll(evals);
    }
    check.improved = m.value > check.found_before;
  }
  return done();
}

}  // namespace tra::worstcase
