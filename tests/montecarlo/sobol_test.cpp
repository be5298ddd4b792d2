// Sobol indices: the Saltelli design's points and the estimators on the
// Ishigami function, whose indices are known in closed form.
#include "montecarlo/sobol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "montecarlo/sampler.hpp"

namespace tra::montecarlo {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Ishigami (a = 7, b = 0.1) on x in (-pi, pi)^3.
double Ishigami(const double* u) {
  const double x1 = -kPi + 2 * kPi * u[0], x2 = -kPi + 2 * kPi * u[1], x3 = -kPi + 2 * kPi * u[2];
  return std::sin(x1) + 7 * std::sin(x2) * std::sin(x2) + 0.1 * std::pow(x3, 4) * std::sin(x1);
}

// Exact indices: V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2, V1 = (1 + b pi^4/5)^2 / 2,
// V2 = a^2/8, V13 = b^2 pi^8 (1/18 - 1/50); S1 = V1/V, S2 = V2/V, S3 = 0,
// ST1 = (V1 + V13)/V, ST2 = S2, ST3 = V13/V (Sobol' and Levitan 1999).
struct Exact {
  double s[3], st[3];
};
Exact IshigamiExact() {
  const double a = 7, b = 0.1, pi4 = std::pow(kPi, 4), pi8 = pi4 * pi4;
  const double v1 = 0.5 * std::pow(1 + b * pi4 / 5, 2), v2 = a * a / 8, v13 = b * b * pi8 * (1.0 / 18 - 1.0 / 50);
  const double v = v1 + v2 + v13;
  return {{v1 / v, v2 / v, 0}, {(v1 + v13) / v, v2 / v, v13 / v}};
}

// The indices of f of 3 inputs on (0, 1)^3 from the Saltelli design with n
// base samples (Sobol points keyed by `seed`).
template <class F>
SobolIndices DesignIndices(F f, std::uint64_t n, int replicates, std::uint64_t seed, std::uint64_t bootstrap_seed) {
  const Sampler sampler(Sampling::kSobol, seed, n * 5, 3, Design::kSaltelli);
  std::vector<double> f_a(n), f_b(n);
  std::vector<std::vector<double>> f_ab(3, std::vector<double>(n));
  double u[3];
  for (std::uint64_t b = 0; b < n; ++b) {
    sampler.Point(b * 5, u);
    f_a[b] = f(u);
    sampler.Point(b * 5 + 1, u);
    f_b[b] = f(u);
    for (int i = 0; i < 3; ++i) {
      sampler.Point(b * 5 + 2 + i, u);
      f_ab[i][b] = f(u);
    }
  }
  return EstimateSobol(f_a, f_b, f_ab, replicates, bootstrap_seed);
}

SobolIndices IshigamiIndices(std::uint64_t n, int replicates) { return DesignIndices(Ishigami, n, replicates, 17, 99); }

TEST(SobolTest, ExactIshigamiValues) {
  const Exact e = IshigamiExact();
  EXPECT_NEAR(e.s[0], 0.3139, 1e-4);
  EXPECT_NEAR(e.s[1], 0.4424, 1e-4);
  EXPECT_NEAR(e.st[0], 0.5576, 1e-4);
  EXPECT_NEAR(e.st[2], 0.2437, 1e-4);
}

TEST(SobolTest, IshigamiIndicesLieInTheirBootstrapIntervals) {
  const Exact e = IshigamiExact();
  const SobolIndices ix = IshigamiIndices(4096, 400);
  ASSERT_EQ(ix.n, 4096u);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_LE(ix.first_lo[i], e.s[i]);
    EXPECT_GE(ix.first_hi[i], e.s[i]);
    EXPECT_LE(ix.total_lo[i], e.st[i]);
    EXPECT_GE(ix.total_hi[i], e.st[i]);
    // and are close: the intervals are narrow at this N
    EXPECT_LT(ix.first_hi[i] - ix.first_lo[i], 0.12);
    EXPECT_NEAR(ix.first[i], e.s[i], 0.05);
    EXPECT_NEAR(ix.total[i], e.st[i], 0.05);
  }
}

// The second first-order estimator (Jansen 1999) on the same runs: it finds the
// closed-form S_i within its interval and within 0.04 at N = 2048, where a
// wrong factor (1/N in place of 1/2N gives 2 S_i - 1) or a lost "1 -" fails.
TEST(SobolTest, JansenFirstOrderFindsTheIshigamiValues) {
  const Exact e = IshigamiExact();
  const SobolIndices ix = IshigamiIndices(2048, 300);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(ix.first_jansen[i], e.s[i], 0.04);
    EXPECT_LE(ix.first_jansen_lo[i], e.s[i]);
    EXPECT_GE(ix.first_jansen_hi[i], e.s[i]);
    EXPECT_LT(ix.first_jansen_hi[i] - ix.first_jansen_lo[i], 0.15);
    // Both first-order estimates of the same runs overlap.
    EXPECT_LE(ix.first_lo[i], ix.first_jansen_hi[i]);
    EXPECT_LE(ix.first_jansen_lo[i], ix.first_hi[i]);
  }
  EXPECT_NEAR(e.s[2], 0.0, 1e-15);  // x3 acts only through its interaction with x1
}

// f = x1 + 2 x2^2 on (0, 1)^3 does not depend on x3: S3 = ST3 = 0 exactly.
// V1 = 1/12, V2 = 4 (1/5 - 1/9) = 16/45, V = V1 + V2; S1 = V1 / V, S2 = V2 / V.
TEST(SobolTest, BothFirstOrderEstimatorsFindAKnownZeroIndex) {
  auto f = [](const double* u) { return u[0] + 2 * u[1] * u[1]; };
  const SobolIndices ix = DesignIndices(f, 2048, 300, 5, 7);
  const double v1 = 1.0 / 12, v2 = 16.0 / 45, v = v1 + v2;
  EXPECT_NEAR(ix.first[0], v1 / v, 0.03);
  EXPECT_NEAR(ix.first_jansen[0], v1 / v, 0.03);
  EXPECT_NEAR(ix.first[1], v2 / v, 0.03);
  EXPECT_NEAR(ix.first_jansen[1], v2 / v, 0.03);
  // x3: f(A_B^3) = f(A), so Saltelli's S3 and ST3 are 0 exactly; Jansen's S3 is near 0 within its interval.
  EXPECT_EQ(ix.first[2], 0.0);
  EXPECT_EQ(ix.total[2], 0.0);
  EXPECT_LE(ix.first_jansen_lo[2], 0.0);
  EXPECT_GE(ix.first_jansen_hi[2], 0.0);
  EXPECT_LT(std::fabs(ix.first_jansen[2]), 0.03);
}

// Rank ranges: an index is above another only where the intervals separate.
TEST(SobolTest, RankRangesCountOnlySeparatedIntervals) {
  // a [0.5, 0.7], b [0.3, 0.55], c [0.05, 0.2], d NaN, e [0.1, 0.15]
  const std::vector<double> lo = {0.5, 0.3, 0.05, NAN, 0.1}, hi = {0.7, 0.55, 0.2, NAN, 0.15};
  const std::vector<RankRange> r = RankRanges(lo, hi);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[0].lo, 1);  // nothing wholly above a; c, e wholly below: 4 - 2
  EXPECT_EQ(r[0].hi, 2);
  EXPECT_EQ(r[1].lo, 1);
  EXPECT_EQ(r[1].hi, 2);
  EXPECT_EQ(r[2].lo, 3);  // a, b above c; nothing below
  EXPECT_EQ(r[2].hi, 4);
  EXPECT_EQ(r[3].lo, 0);  // not ranked
  EXPECT_EQ(r[4].lo, 3);
  EXPECT_EQ(r[4].hi, 4);
}

// The N at which two intervals would separate: at that N, with both
// half-widths scaled by sqrt(n / N), the lower end of the upper one meets
// the upper end of the lower one.
TEST(SobolTest, SeparatingSamplesIsWhereTheScaledIntervalsTouch) {
  const double n = 1000, upper = 0.6, upper_lo = 0.4, lower = 0.3, lower_hi = 0.5;
  const double at = SeparatingSamples(upper, upper_lo, lower, lower_hi, n);
  const double scale = std::sqrt(n / at);
  EXPECT_NEAR(upper - (upper - upper_lo) * scale, lower + (lower_hi - lower) * scale, 1e-12);
  EXPECT_NEAR(at, n * (0.4 / 0.3) * (0.4 / 0.3), 1e-9);
  EXPECT_LE(SeparatingSamples(0.6, 0.55, 0.3, 0.5, n), n);  // already separate
  EXPECT_TRUE(std::isinf(SeparatingSamples(0.3, 0.2, 0.3, 0.4, n)));  // equal estimates
  EXPECT_TRUE(std::isinf(SeparatingSamples(NAN, 0.2, 0.3, 0.4, n)));
}

// Quadrupling N halves the intervals (1 / sqrt(N)), within sampling noise.
TEST(SobolTest, IntervalsShrinkLikeOneOverSqrtN) {
  const SobolIndices small = IshigamiIndices(512, 300), large = IshigamiIndices(2048, 300);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const double ratio_s = (small.first_hi[i] - small.first_lo[i]) / (large.first_hi[i] - large.first_lo[i]);
    const double ratio_t = (small.total_hi[i] - small.total_lo[i]) / (large.total_hi[i] - large.total_lo[i]);
    EXPECT_GT(ratio_s, 1.6);
    EXPECT_LT(ratio_s, 2.5);
    EXPECT_GT(ratio_t, 1.6);
    EXPECT_LT(ratio_t, 2.5);
  }
}

// The design: slot 0 is A, slot 1 is B, slot 2 + i is A with column i from B.
TEST(SobolTest, SaltelliPointsTakeColumnsFromAAndB) {
  const double base[6] = {0.1, 0.2, 0.3, 0.7, 0.8, 0.9};
  double u[3];
  SaltelliPoint(base, 3, 0, u);
  EXPECT_EQ(std::vector<double>(u, u + 3), (std::vector<double>{0.1, 0.2, 0.3}));
  SaltelliPoint(base, 3, 1, u);
  EXPECT_EQ(std::vector<double>(u, u + 3), (std::vector<double>{0.7, 0.8, 0.9}));
  SaltelliPoint(base, 3, 3, u);
  EXPECT_EQ(std::vector<double>(u, u + 3), (std::vector<double>{0.1, 0.8, 0.3}));
  // The sampler's run r is slot r % (k + 2) of its base point r / (k + 2).
  const Sampler plain(Sampling::kSobol, 4, 10, 6), design(Sampling::kSobol, 4, 50, 3, Design::kSaltelli);
  const std::vector<double> b7 = plain.Point(7);
  double expected[3];
  SaltelliPoint(b7.data(), 3, 4, expected);
  EXPECT_EQ(design.Point(7 * 5 + 4), std::vector<double>(expected, expected + 3));
  EXPECT_THROW(Sampler(Sampling::kSobol, 4, 51, 3, Design::kSaltelli), std::invalid_argument);
}

// A base row with a missing value is dropped, not used.
TEST(SobolTest, RowsWithMissingValuesAreDropped) {
  std::vector<double> a = {1, 2, 3, NAN}, b = {2, 1, 4, 0};
  std::vector<std::vector<double>> ab = {{1, 2, 4, 0}};
  const SobolIndices ix = EstimateSobol(a, b, ab, 0, 1);
  EXPECT_EQ(ix.n, 3u);
  EXPECT_TRUE(std::isfinite(ix.first[0]));
  EXPECT_THROW(EstimateSobol(a, b, {{1, 2}}, 0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace tra::montecarlo
