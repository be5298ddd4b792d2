// Maximise on analytic objectives whose maxima are known in closed form: a
// spike on a vertex that DIRECT-L alone does not reach, a function with four
// separate maxima that the polishes must count, the space-filling check
// against a brute-force scan, a box where nothing is usable, the
// independence of the result from the thread count, and a stop asked for by
// the objective against the history of the search that does not stop.
#include "worstcase/search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <set>

namespace tra::worstcase {
namespace {

Box UnitBox(size_t d) {
  Box box;
  box.lo.assign(d, 0.0);
  box.hi.assign(d, 1.0);
  box.why.assign(d, "test");
  return box;
}

Objective Analytic(double (*f)(const std::vector<double>&)) {
  return [f](const std::vector<double>& x, int) {
    Sample s;
    s.status = Status::kOk;
    s.value = f(x);
    return s;
  };
}

// Options with the budget of each stage (vertices: max_vertices).
SearchOptions Budget(int vertices, int design, int global, int polishes, int local, int check, int threads) {
  SearchOptions o;
  o.max_vertices = vertices;
  o.design_points = design;
  o.global_evals = global;
  o.polishes = polishes;
  o.local_evals = local;
  o.check_points = check;
  o.threads = threads;
  return o;
}

// The search as it was before the design, the polishes and the check: GN_DIRECT_L
// with 300 evaluations, then one LN_BOBYQA polish of 100 from its best.
SearchOptions DirectThenOnePolish() { return Budget(0, 0, 300, 1, 100, 0, 1); }

// A wide hill of height 0 at (0.4, ..., 0.4) and, on the vertex
// (1, 0, 1, 0, 1, 1, 0, 1), a spike of height 2 that is zero beyond a
// max-norm distance 0.1. Its maximum is at that vertex: there the spike is 2
// and the hill -mean((v - 0.4)^2) = -(5 * 0.36 + 3 * 0.16) / 8 = -0.285, so
// f = 1.715; nearer the hill the spike falls by 20 per unit, far faster than
// the hill rises (by at most 2 * 0.6 / 8 = 0.15 per unit).
const std::vector<double> kSpikeVertex = {1, 0, 1, 0, 1, 1, 0, 1};
double HillAndVertexSpike(const std::vector<double>& t) {
  double hill = 0, far = 0;
  for (size_t j = 0; j < t.size(); ++j) {
    hill -= (t[j] - 0.4) * (t[j] - 0.4) / static_cast<double>(t.size());
    far = std::max(far, std::fabs(t[j] - kSpikeVertex[j]));
  }
  return hill + 2 * std::max(0.0, 1 - far / 0.1);
}
constexpr double kSpikeMaximum = 2 - (5 * 0.36 + 3 * 0.16) / 8;

TEST(Maximise, DirectAloneMissesTheVertexSpike) {
  // The premise of the next test: the search without a design ends on the hill.
  const Maximum m = Maximise(Analytic(HillAndVertexSpike), UnitBox(8), DirectThenOnePolish());
  EXPECT_LT(m.value, 0.01);
  EXPECT_EQ(m.evidence.vertices, 0);
}

TEST(Maximise, TheDesignFindsTheVertexSpike) {
  SearchOptions o;
  o.threads = 2;
  const Maximum m = Maximise(Analytic(HillAndVertexSpike), UnitBox(8), o);
  EXPECT_NEAR(m.value, kSpikeMaximum, 1e-12);
  EXPECT_EQ(m.inputs, kSpikeVertex);
  EXPECT_EQ(m.evidence.vertices, 256);
  EXPECT_EQ(m.history[static_cast<size_t>(m.index)].phase, Phase::kVertex);
  // The check's points do not reach it: none is worse.
  EXPECT_EQ(m.evidence.check.points, 512);
  EXPECT_EQ(m.evidence.check.worse_than_found, 0);
  EXPECT_LT(m.evidence.check.largest, m.value);
}

// Four separate peaks exp(-|t - c_k|^2 / (2 s^2)) h_k (their maximum, so each
// peak's top is exactly (c_k, h_k)), two of them within 1 % of each other.
struct Peak {
  double x, y, h;
};
const Peak kPeaks[] = {{0.2, 0.2, 1.0}, {0.8, 0.3, 0.995}, {0.3, 0.8, 0.8}, {0.75, 0.75, 0.6}};
double FourPeaks(const std::vector<double>& t) {
  double f = 0;
  for (const Peak& p : kPeaks) {
    const double r2 = (t[0] - p.x) * (t[0] - p.x) + (t[1] - p.y) * (t[1] - p.y);
    f = std::max(f, p.h * std::exp(-r2 / (2 * 0.08 * 0.08)));
  }
  return f;
}

TEST(Maximise, DistinctMaximaAreCountedAsThePeaksThePolishesReach) {
  const SearchOptions o = Budget(4096, 64, 0, 8, 300, 512, 2);
  const Maximum m = Maximise(Analytic(FourPeaks), UnitBox(2), o);
  ASSERT_EQ(m.polishes.size(), 8u);
  // Each polish ends on a peak's top; which one, found by the nearest centre.
  std::set<int> reached;
  long on_the_two_highest = 0;
  for (const Polish& p : m.polishes) {
    int nearest = 0;
    double best = 1e9;
    for (int k = 0; k < 4; ++k) {
      const double d = std::hypot(p.end[0] - kPeaks[k].x, p.end[1] - kPeaks[k].y);
      if (d < best) best = d, nearest = k;
    }
    EXPECT_LT(best, 1e-3) << "a polish ended off every peak";
    EXPECT_NEAR(p.end_value, kPeaks[nearest].h, 1e-6);
    reached.insert(nearest);
    if (nearest <= 1) ++on_the_two_highest;
  }
  EXPECT_GE(reached.size(), 3u);
  EXPECT_EQ(m.evidence.distinct_maxima, static_cast<long>(reached.size()));
  EXPECT_EQ(m.evidence.polishes_within_1pct, on_the_two_highest);
  EXPECT_NEAR(m.value, 1.0, 1e-9);
  // Polishes that reached the same peak share its cluster number; the best peak is number 0.
  for (size_t i = 0; i < m.polishes.size(); ++i)
    for (size_t j = 0; j < m.polishes.size(); ++j)
      EXPECT_EQ(m.polishes[i].cluster == m.polishes[j].cluster,
                NormalisedDistance(m.polishes[i].end, m.polishes[j].end) < 0.01);
  for (const Polish& p : m.polishes)
    if (std::hypot(p.end[0] - 0.2, p.end[1] - 0.2) < 1e-3) {
      EXPECT_EQ(p.cluster, 0);
    }
}

// A broad low hill and a narrow high peak off the axes: the true maximum is
// 1.5 at (0.7, 0.25, 0.6).
double HillAndNarrowPeak(const std::vector<double>& t) {
  const double a = (t[0] - 0.3) * (t[0] - 0.3) + (t[1] - 0.5) * (t[1] - 0.5) + (t[2] - 0.5) * (t[2] - 0.5);
  const double b = (t[0] - 0.7) * (t[0] - 0.7) + (t[1] - 0.25) * (t[1] - 0.25) + (t[2] - 0.6) * (t[2] - 0.6);
  return std::max(std::exp(-a / (2 * 0.3 * 0.3)), 1.5 * std::exp(-b / (2 * 0.1 * 0.1)));
}

double BruteForceMaximum(double (*f)(const std::vector<double>&), int n) {
  double best = -1e300;
  std::vector<double> t(3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k) {
        t = {static_cast<double>(i) / n, static_cast<double>(j) / n, static_cast<double>(k) / n};
        best = std::max(best, f(t));
      }
  return best;
}

TEST(Maximise, TheCheckAgreesWithABruteForceScan) {
  const double scan = BruteForceMaximum(HillAndNarrowPeak, 80);  // a grid of 81^3 points, step 1/80
  // At the defaults: at least as large as the scan's largest, and no check point worse.
  SearchOptions o;
  o.threads = 2;
  const Maximum m = Maximise(Analytic(HillAndNarrowPeak), UnitBox(3), o);
  EXPECT_GE(m.value, scan - 1e-12);
  EXPECT_NEAR(m.value, 1.5, 1e-9);
  EXPECT_EQ(m.evidence.check.worse_than_found, 0);
  EXPECT_LE(m.evidence.check.largest, scan);
  // A search of the centre alone stays on the hill: the check finds the points
  // that are worse, exactly those whose value exceeds the hill's top
  // (recomputed here), and its polish reaches the peak.
  const SearchOptions weak = Budget(0, 0, 0, 1, 60, 256, 2);
  const Maximum w = Maximise(Analytic(HillAndNarrowPeak), UnitBox(3), weak);
  const Check& c = w.evidence.check;
  EXPECT_NEAR(c.found_before, 1.0, 1e-6);
  long worse = 0, rows = 0;
  double largest = 0;
  std::vector<std::set<int>> strata(3);
  for (const Evaluation& e : w.history) {
    if (e.phase != Phase::kCheck) continue;
    ++rows;
    const double f = HillAndNarrowPeak(e.inputs);
    EXPECT_EQ(e.value, f);
    largest = std::max(largest, f);
    if (f > c.found_before) ++worse;
    for (int j = 0; j < 3; ++j) strata[static_cast<size_t>(j)].insert(static_cast<int>(e.inputs[static_cast<size_t>(j)] * 256));
  }
  EXPECT_EQ(rows, 256);
  EXPECT_GT(worse, 0);
  EXPECT_EQ(c.worse_than_found, worse);
  EXPECT_EQ(c.largest, largest);
  EXPECT_LE(c.largest, scan);
  // Space-filling: a Latin hypercube puts one point in each of the 256 strata of every input.
  for (const auto& s : strata) EXPECT_EQ(s.size(), 256u);
  EXPECT_TRUE(c.improved);
  EXPECT_NEAR(w.value, 1.5, 1e-6);
  EXPECT_EQ(w.history.back().phase, Phase::kCheckPolish);
}

TEST(Maximise, TheResultDoesNotDependOnTheThreadCount) {
  SearchOptions o = Budget(4096, 64, 100, 4, 50, 64, 1);
  const Maximum one = Maximise(Analytic(HillAndNarrowPeak), UnitBox(3), o);
  o.threads = 3;
  const Maximum three = Maximise(Analytic(HillAndNarrowPeak), UnitBox(3), o);
  ASSERT_EQ(one.history.size(), three.history.size());
  for (size_t i = 0; i < one.history.size(); ++i) {
    EXPECT_EQ(one.history[i].inputs, three.history[i].inputs) << i;
    EXPECT_EQ(one.history[i].phase, three.history[i].phase) << i;
  }
  EXPECT_EQ(one.value, three.value);
  EXPECT_EQ(one.evidence.distinct_maxima, three.evidence.distinct_maxima);
}

// An objective that asks to stop at the points `at`: the search must end at
// the first evaluation of one of them in the history of the search that runs
// to its end (the reference), with that history's prefix, whatever the threads.
TEST(Maximise, AStopEndsTheSearchAtTheFirstStoppingEvaluationOfTheFullHistory) {
  for (const SearchOptions& base : {Budget(4096, 64, 100, 4, 50, 64, 1), Budget(0, 0, 0, 1, 60, 256, 1)}) {
    const Maximum full = Maximise(Analytic(HillAndNarrowPeak), UnitBox(3), base);
    std::set<Phase> phases;
    for (const Evaluation& e : full.history) phases.insert(e.phase);
    // A point from the start, the middle and the end of every phase.
    std::vector<size_t> picks;
    for (Phase phase : phases) {
      std::vector<size_t> in;
      for (size_t i = 0; i < full.history.size(); ++i)
        if (full.history[i].phase == phase) in.push_back(i);
      picks.insert(picks.end(), {in.front(), in[in.size() / 2], in.back()});
    }
    for (size_t pick : picks) {
      const std::vector<double> at = full.history[pick].inputs;
      std::atomic<long> calls{0};
      const Objective stopping = [&at, &calls](const std::vector<double>& x, int) {
        ++calls;
        Sample s;
        s.status = Status::kOk;
        s.value = HillAndNarrowPeak(x);
        s.stop = x == at;
        return s;
      };
      size_t first = 0;
      while (full.history[first].inputs != at) ++first;
      for (int threads : {1, 3}) {
        SCOPED_TRACE(std::string(PhaseName(full.history[pick].phase)) + " evaluation " + std::to_string(pick) +
                     ", threads " + std::to_string(threads));
        SearchOptions o = base;
        o.threads = threads;
        calls = 0;
        const Maximum m = Maximise(stopping, UnitBox(3), o);
        // On one thread nothing is evaluated after the stop.
        if (threads == 1) {
          EXPECT_EQ(calls.load(), static_cast<long>(first + 1));
        }
        ASSERT_EQ(m.history.size(), first + 1);
        for (size_t i = 0; i <= first; ++i) {
          EXPECT_EQ(m.history[i].inputs, full.history[i].inputs) << i;
          EXPECT_EQ(m.history[i].phase, full.history[i].phase) << i;
        }
        EXPECT_TRUE(m.stopped());
        EXPECT_EQ(m.stopped_at, static_cast<long>(first));
        EXPECT_EQ(m.evidence.evaluations, static_cast<long>(first + 1));
        double best = -INFINITY;
        for (size_t i = 0; i <= first; ++i) best = std::max(best, full.history[i].value);
        EXPECT_EQ(m.value, best);
      }
    }
    EXPECT_FALSE(full.stopped());
  }
}

TEST(Maximise, ABoxWithNothingUsableStopsAfterTheDesign) {
  SearchOptions o;
  o.design_points = 16;
  o.threads = 2;
  const Objective refused = [](const std::vector<double>&, int) {
    Sample s;
    s.status = Status::kInvalidParameters;
    s.message = "mass.m must be >= 0";
    return s;
  };
  const Maximum m = Maximise(refused, UnitBox(3), o);
  EXPECT_FALSE(m.found());
  EXPECT_EQ(m.history.size(), 1u + 8u + 16u);  // the centre, the vertices, the design
  EXPECT_EQ(m.evidence.usable, 0);
  EXPECT_EQ(m.first_refusal, "mass.m must be >= 0");
}

TEST(Maximise, OneInputAndAScaledBox) {
  // -(x - 3)^2 on [2, 10]: the maximum 0 at x = 3, inside the box.
  Box box;
  box.lo = {2};
  box.hi = {10};
  box.why = {"test"};
  const SearchOptions o = Budget(4096, 8, 20, 2, 40, 16, 1);
  const Maximum m = Maximise(Analytic([](const std::vector<double>& x) { return -(x[0] - 3) * (x[0] - 3); }), box, o);
  EXPECT_NEAR(m.inputs[0], 3, 1e-4);
  for (const Polish& p : m.polishes) EXPECT_EQ(p.stop.find("stopped"), std::string::npos) << p.stop;
}

TEST(Maximise, ABoxThatIsNotFiniteIsRefused) {
  Box box = UnitBox(2);
  box.hi[1] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Maximise(Analytic(FourPeaks), box, SearchOptions()), std::invalid_argument);
  box.hi[1] = -1;
  EXPECT_THROW(Maximise(Analytic(FourPeaks), box, SearchOptions()), std::invalid_argument);
}

TEST(Maximise, BudgetBoundsTheEvaluations) {
  SearchOptions o;
  o.threads = 2;
  const Maximum m = Maximise(Analytic(HillAndNarrowPeak), UnitBox(3), o);
  EXPECT_LE(m.evidence.evaluations, EvaluationBudget(o, 3));
  EXPECT_EQ(m.evidence.evaluations, static_cast<long>(m.history.size()));
  EXPECT_EQ(VertexCount(o, 12), 4096);
  EXPECT_EQ(VertexCount(o, 13), 0);
}

}  // namespace
}  // namespace tra::worstcase
