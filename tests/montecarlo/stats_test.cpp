// The streaming statistics: moments, intervals and their coverage on known
// distributions, the quantile sketch's accuracy guarantee, ranks and
// Spearman's rho against direct computations.
#include "montecarlo/stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "montecarlo/distribution.hpp"
#include "montecarlo/sampler.hpp"

namespace tra::montecarlo {
namespace {

TEST(StatsTest, MomentsMatchTheTwoPassFormulas) {
  const std::vector<double> x = {3.5, -1.25, 7.0, 2.0, 2.0, 10.5, -4.0};
  Moments m;
  for (size_t i = 0; i < x.size(); ++i) m.Add(x[i], 100 + i);
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  EXPECT_EQ(m.count(), x.size());
  EXPECT_NEAR(m.mean(), mean, 1e-14);
  EXPECT_NEAR(m.variance(), ss / (x.size() - 1), 1e-13);
  EXPECT_EQ(m.min(), -4.0);
  EXPECT_EQ(m.argmin(), 106u);
  EXPECT_EQ(m.max(), 10.5);
  EXPECT_EQ(m.argmax(), 105u);
  // t(0.975, 6) = 2.446911851144969.
  double lo, hi;
  m.MeanInterval(0.95, lo, hi);
  EXPECT_NEAR(hi - mean, 2.446911851144969 * std::sqrt(ss / 6 / 7), 1e-12);
  EXPECT_NEAR(mean - lo, hi - mean, 1e-12);
  Moments empty;
  EXPECT_TRUE(std::isnan(empty.mean()));
  empty.Add(1, 0);
  EXPECT_TRUE(std::isnan(empty.variance()));
}

TEST(StatsTest, WilsonIntervalKnownValues) {
  double lo, hi;
  // 10 of 100 at z = 1.96: [0.0552, 0.1744] (Newcombe 1998, table I: 0.0552-0.1744).
  WilsonInterval(10, 100, 1.96, lo, hi);
  EXPECT_NEAR(lo, 0.0552, 5e-5);
  EXPECT_NEAR(hi, 0.1744, 5e-5);
  // 0 of 20: [0, 0.1611]; 20 of 20: [0.8389, 1].
  WilsonInterval(0, 20, 1.96, lo, hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 0.1611, 5e-5);
  WilsonInterval(20, 20, 1.96, lo, hi);
  EXPECT_NEAR(lo, 0.8389, 5e-5);
  EXPECT_EQ(hi, 1.0);
}

// The fraction of `reps` replications of n draws of `law` whose 95 % CI of
// the mean covers the exact mean. Draws from the study sampler, so the
// result is deterministic.
double MeanCoverage(const std::string& law, std::uint64_t n, std::uint64_t reps) {
  const Distribution d = Distribution::Parse(law);
  const Sampler sampler(Sampling::kRandom, 2024, n * reps, 1);
  std::uint64_t covered = 0;
  for (std::uint64_t r = 0; r < reps; ++r) {
    Moments m;
    for (std::uint64_t i = 0; i < n; ++i) m.Add(d.Quantile(sampler.Point(r * n + i)[0]), i);
    double lo, hi;
    m.MeanInterval(0.95, lo, hi);
    covered += lo <= d.Mean() && d.Mean() <= hi;
  }
  return static_cast<double>(covered) / static_cast<double>(reps);
}

TEST(StatsTest, MeanIntervalCoversAtTheNominalRate) {
  // 4000 replications: the coverage's standard error is 0.0034, so a correct
  // 95 % interval lands in [0.935, 0.965] with probability > 0.99.
  EXPECT_NEAR(MeanCoverage("normal(3, 0.3)", 10, 4000), 0.95, 0.015);   // exact for normal data
  EXPECT_NEAR(MeanCoverage("uniform(2.5, 3.5)", 30, 4000), 0.95, 0.015);
  // A skewed law with n = 200: the t interval is asymptotically right.
  EXPECT_NEAR(MeanCoverage("lognormal(0, 0.5)", 200, 2000), 0.95, 0.02);
}

TEST(StatsTest, WilsonIntervalCoversAtAboutTheNominalRate) {
  // Bernoulli(0.05) in 200 trials, 4000 replications. Wilson's coverage
  // oscillates with p and n around 0.95 (Brown, Cai and DasGupta 2001):
  // within 0.93 .. 0.97 here.
  const Sampler sampler(Sampling::kRandom, 77, 200 * 4000, 1);
  std::uint64_t covered = 0;
  for (std::uint64_t r = 0; r < 4000; ++r) {
    std::uint64_t k = 0;
    for (std::uint64_t i = 0; i < 200; ++i) k += sampler.Point(r * 200 + i)[0] < 0.05;
    double lo, hi;
    WilsonInterval(k, 200, kZ95, lo, hi);
    covered += lo <= 0.05 && 0.05 <= hi;
  }
  EXPECT_NEAR(covered / 4000.0, 0.95, 0.02);
}

TEST(StatsTest, SketchQuantilesAreWithinTheRelativeAccuracy) {
  const Distribution d = Distribution::Parse("lognormal(0, 1.5)");
  const Sampler sampler(Sampling::kRandom, 5, 50000, 1);
  std::vector<double> x;
  QuantileSketch sketch(1e-3);
  for (std::uint64_t i = 0; i < 50000; ++i) {
    // Both signs and some exact zeros.
    double v = d.Quantile(sampler.Point(i)[0]);
    if (i % 3 == 0) v = -v;
    if (i % 97 == 0) v = 0;
    x.push_back(v);
    sketch.Add(v);
  }
  std::sort(x.begin(), x.end());
  for (double q : {0.0, 0.01, 0.05, 0.3, 0.5, 0.95, 0.99, 1.0}) {
    const double exact = x[static_cast<size_t>(std::floor(q * (x.size() - 1)))];
    EXPECT_LE(std::fabs(sketch.Quantile(q) - exact), 1e-3 * std::fabs(exact) + 1e-300) << "q=" << q;
  }
  // Memory: bins, not values.
  EXPECT_LT(sketch.size(), 12000u);
  // The state survives an export and import exactly.
  QuantileSketch copy(1e-3);
  copy.Import(sketch.Export());
  EXPECT_EQ(copy.Export(), sketch.Export());
  EXPECT_EQ(copy.Quantile(0.37), sketch.Quantile(0.37));
  EXPECT_THROW(copy.Import({1, 2, 3}), std::invalid_argument);
}

TEST(StatsTest, SketchDoesNotDependOnTheOrder) {
  QuantileSketch a, b;
  std::vector<double> x;
  for (int i = 0; i < 1000; ++i) x.push_back(std::sin(i * 1.7) * 10);
  for (double v : x) a.Add(v);
  std::reverse(x.begin(), x.end());
  for (double v : x) b.Add(v);
  EXPECT_EQ(a.Export(), b.Export());
}

// Sketches of parts of the values, merged, hold the state of one sketch of
// all of them (what merging the envelopes of shards of a study relies on).
TEST(StatsTest, MergedSketchesEqualOneSketchOfAllValues) {
  QuantileSketch whole, parts[3], merged;
  for (int i = 0; i < 3000; ++i) {
    const double v = i % 101 == 0 ? 0.0 : std::sin(i * 0.37) * std::exp(i % 7);
    whole.Add(v);
    parts[i * 3 / 3000].Add(v);
  }
  for (const QuantileSketch& p : parts) merged.Merge(p);
  EXPECT_EQ(merged.Export(), whole.Export());
  EXPECT_EQ(merged.count(), 3000u);
  EXPECT_EQ(merged.Quantile(0.9), whole.Quantile(0.9));
  QuantileSketch coarse(1e-2);
  EXPECT_THROW(merged.Merge(coarse), std::invalid_argument);
}

TEST(StatsTest, MidRanksMatchExactRanks) {
  // Distinct values further apart than a bin: the sketch's mid-ranks are the
  // exact ranks; ties get the average rank.
  const std::vector<double> x = {5.0, -3.0, 0.0, 12.0, 7.5, -3.0, 100.0, 0.001};
  QuantileSketch s;
  for (double v : x) s.Add(v);
  const RankIndex index(s);
  // Sorted: -3 -3 0 0.001 5 7.5 12 100 -> ranks 1.5 1.5 3 4 5 6 7 8.
  EXPECT_EQ(s.MidRank(-3.0), 1.5);
  EXPECT_EQ(s.MidRank(0.0), 3.0);
  EXPECT_EQ(s.MidRank(0.001), 4.0);
  EXPECT_EQ(s.MidRank(100.0), 8.0);
  for (double v : x) EXPECT_EQ(index.MidRank(v), s.MidRank(v)) << v;
}

TEST(StatsTest, SpearmanFromSketchRanksMatchesTheExactValue) {
  // y = exp(x) + noise: compare rho from sketch mid-ranks with rho from exact ranks.
  const Sampler sampler(Sampling::kRandom, 8, 3000, 2);
  std::vector<double> x, y;
  QuantileSketch sx, sy;
  for (std::uint64_t i = 0; i < 3000; ++i) {
    const std::vector<double> u = sampler.Point(i);
    x.push_back(u[0] * 4 - 1);
    y.push_back(std::exp(x.back()) + 3 * NormalQuantile(u[1]));
    sx.Add(x.back());
    sy.Add(y.back());
  }
  auto ranks = [](const std::vector<double>& v) {
    std::vector<size_t> order(v.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
    std::vector<double> r(v.size());
    for (size_t k = 0; k < order.size(); ++k) r[order[k]] = static_cast<double>(k + 1);
    return r;
  };
  const std::vector<double> rx = ranks(x), ry = ranks(y);
  Correlation exact, sketched;
  const RankIndex ix(sx), iy(sy);
  for (size_t i = 0; i < x.size(); ++i) {
    exact.Add(rx[i], ry[i]);
    sketched.Add(ix.MidRank(x[i]), iy.MidRank(y[i]));
  }
  EXPECT_GT(exact.value(), 0.5);
  EXPECT_NEAR(sketched.value(), exact.value(), 2e-3);
}

// Spearman's rho the way the study computes it: Pearson's correlation of the
// sketches' mid-ranks.
double Spearman(const std::vector<double>& x, const std::vector<double>& y) {
  QuantileSketch sx, sy;
  for (double v : x) sx.Add(v);
  for (double v : y) sy.Add(v);
  const RankIndex ix(sx), iy(sy);
  Correlation rho;
  for (size_t i = 0; i < x.size(); ++i) rho.Add(ix.MidRank(x[i]), iy.MidRank(y[i]));
  return rho.value();
}

double Pearson(const std::vector<double>& x, const std::vector<double>& y) {
  Correlation r;
  for (size_t i = 0; i < x.size(); ++i) r.Add(x[i], y[i]);
  return r.value();
}

TEST(StatsTest, SpearmanOfAMonotoneFunctionIsOneAndOfHandRankedPairsTheFormula) {
  // Values further apart than a sketch bin (0.1 %), in no particular order.
  const std::vector<double> x = {0.5, -2.0, 3.0, 1.25, -0.75, 2.2, 4.0, -1.5, 0.0, 1.8};
  std::vector<double> up, down;
  for (double v : x) {
    up.push_back(std::exp(2 * v));       // strictly increasing, far from linear
    down.push_back(-v * v * v - 2 * v);  // strictly decreasing
  }
  EXPECT_NEAR(Spearman(x, up), 1.0, 1e-12);
  EXPECT_NEAR(Spearman(x, down), -1.0, 1e-12);
  // Pearson's r of the values is 0.63 and -0.88: rho must come from the ranks.
  EXPECT_LT(Pearson(x, up), 0.7);
  EXPECT_GT(Pearson(x, down), -0.9);
  // Hand-ranked pairs, rho = 1 - 6 sum d^2 / (n (n^2 - 1)) with n = 5, on
  // values whose Pearson's r is not rho (0.72, -0.75, 0.06):
  // ranks 1..5 against 2 1 4 3 5: sum d^2 = 4, rho = 1 - 24 / 120 = 0.8;
  const std::vector<double> a = {10, 20, 30, 40, 50};
  EXPECT_NEAR(Spearman(a, {2, 1, 400, 30, 5000}), 0.8, 1e-12);
  // against 5 4 3 2 1: sum d^2 = 16 + 4 + 0 + 4 + 16 = 40, rho = 1 - 240 / 120 = -1;
  EXPECT_NEAR(Spearman(a, {900, 70, 5, 0.3, 0.01}), -1.0, 1e-12);
  // against 1 3 5 2 4: sum d^2 = 0 + 1 + 4 + 4 + 1 = 10, rho = 1 - 60 / 120 = 0.5.
  EXPECT_NEAR(Spearman(a, {1, 30, 5000, 2, 400}), 0.5, 1e-12);
  // A tie: x = 1 2 2 3 has mid-ranks 1 2.5 2.5 4 against y's 1 2 3 4. With
  // deviations (-1.5 0 0 1.5) and (-1.5 -0.5 0.5 1.5): rho = 4.5 / sqrt(4.5 * 5) = sqrt(0.9).
  EXPECT_NEAR(Spearman({1, 2, 2, 3}, {1, 2, 3, 4}), std::sqrt(0.9), 1e-12);
}

}  // namespace
}  // namespace tra::montecarlo
