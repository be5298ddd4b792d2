// The Poisson bootstrap: its weights, its intervals against the classical
// ones, and the support of a non-negative quantity's interval.
#include "montecarlo/bootstrap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "montecarlo/random.hpp"
#include "montecarlo/stats.hpp"

namespace tra::montecarlo {
namespace {

TEST(BootstrapTest, PoissonOneIsTheInverseCdf) {
  // P(K = 0) = e^-1 = 0.3679, P(K <= 1) = 2 e^-1 = 0.7358, P(K <= 2) = 2.5 e^-1 = 0.9197.
  EXPECT_EQ(PoissonOne(0.36), 0);
  EXPECT_EQ(PoissonOne(0.37), 1);
  EXPECT_EQ(PoissonOne(0.735), 1);
  EXPECT_EQ(PoissonOne(0.736), 2);
  EXPECT_EQ(PoissonOne(0.919), 2);
  EXPECT_EQ(PoissonOne(0.92), 3);
  // Mean and variance 1 over many uniforms.
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double k = PoissonOne(Unit(Derive(7, static_cast<std::uint64_t>(i))));
    sum += k;
    sum2 += k * k;
  }
  EXPECT_NEAR(sum / n, 1.0, 0.01);
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0, 0.02);
}

// For normal data the bootstrap interval of the mean is close to the t interval.
TEST(BootstrapTest, IntervalMatchesTheClassicalOneForNormalData) {
  PoissonBootstrap boot(11, 2000, 1);
  Moments m;
  for (std::uint64_t i = 0; i < 400; ++i) {
    const double x = 5.0 + 2.0 * std::sqrt(-2 * std::log(Unit(Derive(1, i)))) * std::cos(6.283185307 * Unit(Derive(2, i)));
    boot.Begin(i);
    boot.Add(0, x);
    m.Add(x, i);
  }
  double lo, hi, tlo, thi;
  boot.Interval(0, 0.95, lo, hi);
  m.MeanInterval(0.95, tlo, thi);
  const double half = 0.5 * (thi - tlo);
  EXPECT_NEAR(lo, tlo, 0.15 * half);
  EXPECT_NEAR(hi, thi, 0.15 * half);
}

// A skewed non-negative sample (mostly zeros, a few huge values) where
// mean - t s / sqrt(n) is negative: the bootstrap interval stays >= 0 and holds the mean.
TEST(BootstrapTest, IntervalOfANonNegativeQuantityStaysNonNegative) {
  PoissonBootstrap boot(3, 1000, 2);
  Moments m;
  double mean = 0;
  for (std::uint64_t i = 0; i < 200; ++i) {
    const double x = i % 100 == 7 ? 5000.0 : 0.0;
    boot.Begin(i);
    boot.Add(1, x);
    m.Add(x, i);
    mean += x / 200;
  }
  double lo, hi, tlo, thi;
  m.MeanInterval(0.95, tlo, thi);
  ASSERT_LT(tlo, 0.0);  // the classical interval leaves the support
  boot.Interval(1, 0.95, lo, hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_LE(lo, mean);
  EXPECT_GE(hi, mean);
  boot.Interval(0, 0.95, lo, hi);  // a group without values
  EXPECT_TRUE(std::isnan(lo) && std::isnan(hi));
}

TEST(BootstrapTest, WeightsDependOnSeedAndRunOnly) {
  // Runs added in another order give the same intervals.
  PoissonBootstrap a(5, 300, 1), b(5, 300, 1);
  for (std::uint64_t i = 0; i < 50; ++i) {
    a.Begin(i);
    a.Add(0, static_cast<double>(i * i));
  }
  for (std::uint64_t k = 0; k < 50; ++k) {
    const std::uint64_t i = 49 - k;
    b.Begin(i);
    b.Add(0, static_cast<double>(i * i));
  }
  double alo, ahi, blo, bhi;
  a.Interval(0, 0.95, alo, ahi);
  b.Interval(0, 0.95, blo, bhi);
  EXPECT_NEAR(alo, blo, 1e-9 * ahi);
  EXPECT_NEAR(ahi, bhi, 1e-9 * ahi);
}

}  // namespace
}  // namespace tra::montecarlo
