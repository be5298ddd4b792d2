// Subset simulation (src/requirements/subset_simulation.cpp) against closed
// forms: a linear limit state g(x) = beta - a.x / |a| of standard normals
// has P(g < 0) = Phi(-beta) in any dimension, and its intermediate
// thresholds are known; frozen chains have the correlation factor 1/p0 - 1.
#include "requirements/subset_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/refusal.hpp"

namespace tra::requirements {
namespace {

using testing::RefusalOf;

double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

constexpr int kDimension = 10;

// g(x) = beta - a.x / |a| with a = (1, 2, ..., d): a.x / |a| is standard normal.
LimitState Linear(double beta, long* calls = nullptr) {
  return [beta, calls](const std::vector<double>& x) {
    if (calls) ++*calls;
    double dot = 0, norm2 = 0;
    for (size_t k = 0; k < x.size(); ++k) {
      const double a = static_cast<double>(k + 1);
      dot += a * x[k];
      norm2 += a * a;
    }
    return beta - dot / std::sqrt(norm2);
  };
}

// beta with Phi(-beta) = 1e-3 and 1e-6.
constexpr double kBeta3 = 3.090232306167813;
constexpr double kBeta6 = 4.753424308822899;

TEST(SubsetSimulationOptions, DefaultsValidateAndEachRuleIsNamed) {
  SubsetSimulationOptions o;
  EXPECT_NO_THROW(o.Validate());
  EXPECT_EQ(o.level_probability, 0.1);
  EXPECT_EQ(o.samples_per_level, 1000);
  const auto error = [](SubsetSimulationOptions o) { return RefusalOf([&] { o.Validate(); }); };
  SubsetSimulationOptions bad;
  bad.level_probability = 0.7;
  EXPECT_EQ(error(bad), "subset simulation: level_probability must be in (0, 0.5], is 0.7");
  bad.level_probability = 0;
  EXPECT_EQ(error(bad), "subset simulation: level_probability must be in (0, 0.5], is 0");
  bad = {};
  bad.level_probability = 0.3;
  EXPECT_EQ(error(bad),
            "subset simulation: samples_per_level * level_probability must be a whole number of chains that divides "
            "samples_per_level, is 1000 * 0.3 = 300");
  bad.samples_per_level = 999;
  bad.level_probability = 0.1;
  EXPECT_EQ(error(bad),
            "subset simulation: samples_per_level * level_probability must be a whole number of chains that divides "
            "samples_per_level, is 999 * 0.1 = 99.9");
  bad = {};
  bad.samples_per_level = 1;
  EXPECT_EQ(error(bad), "subset simulation: samples_per_level must be >= 2, is 1");
  bad = {};
  bad.max_levels = 0;
  EXPECT_EQ(error(bad), "subset simulation: max_levels must be >= 1, is 0");
  bad = {};
  bad.proposal_std = 0;
  EXPECT_EQ(error(bad), "subset simulation: proposal_std must be a finite number > 0, is 0");
  // Other whole divisions are fine: 0.2 * 1000 = 200 chains of 5, 0.5 * 10 = 5 chains of 2.
  SubsetSimulationOptions fine;
  fine.level_probability = 0.2;
  EXPECT_NO_THROW(fine.Validate());
  fine.level_probability = 0.5;
  fine.samples_per_level = 10;
  EXPECT_NO_THROW(fine.Validate());
}

TEST(SubsetSimulation, RefusesABadDimensionOrLimitState) {
  NormalStream random(1);
  const SubsetSimulationOptions o;
  EXPECT_EQ(RefusalOf([&] { SubsetSimulation(Linear(1), 0, o, random); }),
            "subset simulation: the dimension must be >= 1, is 0");
  EXPECT_EQ(RefusalOf([&] { SubsetSimulation([](const std::vector<double>&) { return NAN; }, 2, o, random); }),
            "subset simulation: the limit state is NaN at a point");
  EXPECT_EQ(RefusalOf([&] {
              SubsetSimulationOfBatches([](const std::vector<std::vector<double>>&) { return std::vector<double>(3); },
                                        2, o, random);
            }),
            "subset simulation: the limit state returned 3 values for 1000 points");
}

// Level 0 is plain Monte Carlo: for an event more likely than p0 the
// estimate is the failing fraction of the first N points drawn from the
// stream (N points of d coordinates each, in order), and its CV the binomial one.
TEST(SubsetSimulation, AFrequentEventStopsAtLevelZero) {
  const double beta = 0.5;  // P = Phi(-0.5) = 0.3085
  SubsetSimulationOptions o;
  NormalStream random(7);
  const SubsetSimulationResult r = SubsetSimulation(Linear(beta), kDimension, o, random);
  NormalStream replay(7);
  long failures = 0;
  for (long i = 0; i < o.samples_per_level; ++i) {
    std::vector<double> x(kDimension);
    for (double& v : x) v = replay.Next();
    failures += Linear(beta)(x) < 0;
  }
  const double p = static_cast<double>(failures) / 1000.0;
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.probability, p);
  EXPECT_DOUBLE_EQ(r.cov, std::sqrt((1 - p) / (1000.0 * p)));
  EXPECT_EQ(r.evaluations, 1000);
  EXPECT_TRUE(r.thresholds.empty());
  ASSERT_EQ(r.levels.size(), 1u);
  EXPECT_EQ(r.levels[0].gamma, 0.0);
  EXPECT_NEAR(p, Phi(-beta), 4 * std::sqrt(Phi(-beta) * (1 - Phi(-beta)) / 1000));
}

TEST(SubsetSimulation, IsDeterministicAndCountsItsEvaluations) {
  SubsetSimulationOptions o;
  long calls = 0;
  NormalStream a(11), b(11);
  const SubsetSimulationResult r = SubsetSimulation(Linear(kBeta3, &calls), kDimension, o, a);
  EXPECT_EQ(r.evaluations, calls);
  long level_sum = 0;
  for (const SubsetLevel& level : r.levels) level_sum += level.evaluations;
  EXPECT_EQ(level_sum, calls);
  // Level 0: N; each further level at most N - N p0 (a candidate equal to its state is not evaluated).
  EXPECT_EQ(r.levels[0].evaluations, 1000);
  for (size_t l = 1; l < r.levels.size(); ++l) EXPECT_LE(r.levels[l].evaluations, 900);
  // The same stream gives the same result, batched or not.
  const LimitState g = Linear(kBeta3);
  const SubsetSimulationResult again = SubsetSimulationOfBatches(
      [&](const std::vector<std::vector<double>>& points) {
        std::vector<double> out;
        for (const auto& p : points) out.push_back(g(p));
        return out;
      },
      kDimension, o, b);
  EXPECT_EQ(again.probability, r.probability);
  EXPECT_EQ(again.cov, r.cov);
  EXPECT_EQ(again.thresholds, r.thresholds);
  EXPECT_EQ(again.evaluations, r.evaluations);
}

// For the linear limit state, the region g <= b has probability Phi(b - beta),
// so the l-th threshold (probability p0^l) is b_l = beta + Phi^-1(p0^l):
// Phi^-1(1e-1, 1e-2, 1e-3, 1e-4, 1e-5) = -1.2816, -2.3263, -3.0902, -3.7190, -4.2649.
TEST(SubsetSimulation, IntermediateThresholdsAreTheLevelsQuantiles) {
  SubsetSimulationOptions o;
  NormalStream random(2024);
  const SubsetSimulationResult r = SubsetSimulation(Linear(kBeta6), kDimension, o, random);
  const std::vector<double> quantiles = {-1.2816, -2.3263, -3.0902, -3.7190, -4.2649};
  // P = p0^5 * 0.1: level 5 holds about N p0 = 100 failures, so the search
  // ends there or one level later.
  ASSERT_GE(r.thresholds.size(), 5u);
  ASSERT_LE(r.thresholds.size(), 6u);
  for (size_t l = 0; l < quantiles.size(); ++l) {
    // The quantile of N = 1000 samples of level l: its standard error for the
    // first level is sqrt(p0 (1 - p0) / N) / pdf(z) = 0.0095 / 0.1755 = 0.054, and
    // grows with the levels and the chains' correlation; 0.25 is about 4 of those.
    EXPECT_NEAR(r.thresholds[l], kBeta6 + quantiles[l], 0.25) << "level " << l + 1;
    if (l > 0) {
      EXPECT_LE(r.thresholds[l], r.thresholds[l - 1]);
    }
    EXPECT_GE(r.thresholds[l], 0.0);
  }
  EXPECT_TRUE(r.converged);
  ASSERT_EQ(r.levels.size(), r.thresholds.size() + 1);
  for (size_t l = 1; l < r.levels.size(); ++l) {
    EXPECT_GT(r.levels[l].acceptance, 0.1) << l;  // falls with the levels: 0.18 at the sixth
    EXPECT_LT(r.levels[l].acceptance, 1.0) << l;
    EXPECT_GE(r.levels[l].gamma, 0.0) << l;
  }
}

struct Spread {
  int inside = 0;         // seeds whose +-2 CV interval holds the exact P
  double mean_cov = 0;    // mean stated CV
  double sample_cov = 0;  // CV of the estimates over the seeds
  double mean_p = 0;
  double mean_evaluations = 0;
};

Spread OverSeeds(double beta, int seeds) {
  const double exact = Phi(-beta);
  Spread s;
  std::vector<double> estimates;
  for (int seed = 1; seed <= seeds; ++seed) {
    NormalStream random(static_cast<std::uint64_t>(1000 + seed));
    const SubsetSimulationResult r = SubsetSimulation(Linear(beta), kDimension, SubsetSimulationOptions{}, random);
    EXPECT_TRUE(r.converged);
    s.inside += std::fabs(r.probability - exact) <= 2 * r.cov * r.probability;
    s.mean_cov += r.cov / seeds;
    s.mean_p += r.probability / seeds;
    s.mean_evaluations += static_cast<double>(r.evaluations) / seeds;
    estimates.push_back(r.probability);
  }
  double var = 0;
  for (double p : estimates) var += (p - s.mean_p) * (p - s.mean_p) / (seeds - 1);
  s.sample_cov = std::sqrt(var) / s.mean_p;
  return s;
}

// 20 seeds: at least 16 estimates hold the exact P within +-2 of their own
// CVs; the stated CV agrees with the spread over the seeds (the sample CV of
// 20 estimates is itself uncertain by about 1/sqrt(2 * 19) = 16 %); the mean
// of the 20 lies within 3 of its standard errors.
Spread ExpectWithinItsOwnInterval(double beta, double exact) {
  const Spread s = OverSeeds(beta, 20);
  EXPECT_GE(s.inside, 16) << "of 20";
  EXPECT_GT(s.sample_cov, 0.5 * s.mean_cov);
  EXPECT_LT(s.sample_cov, 2.0 * s.mean_cov);
  EXPECT_NEAR(s.mean_p, exact, 3 * s.mean_cov * exact / std::sqrt(20.0));
  return s;
}

TEST(SubsetSimulation, EstimatesOneInAThousandWithinItsOwnInterval) { ExpectWithinItsOwnInterval(kBeta3, 1e-3); }

TEST(SubsetSimulation, EstimatesOneInAMillionFarBetterThanPlainMonteCarlo) {
  const Spread s = ExpectWithinItsOwnInterval(kBeta6, 1e-6);
  // Plain Monte Carlo with as many evaluations (about 5500) has CV
  // sqrt((1 - P) / (P n)) = 13.5: subset simulation's is below a tenth of it.
  const double plain = std::sqrt((1 - 1e-6) / (1e-6 * s.mean_evaluations));
  EXPECT_GT(plain, 10.0);
  EXPECT_LT(s.mean_cov, plain / 10);
  EXPECT_LT(s.mean_cov, 0.6);
}

// Chains that cannot move (a proposal far narrower than the distribution)
// repeat their seeds: level 1's N p0 = 100 lowest points are the 10 states
// of each of the 10 lowest chains, so each chain lies wholly inside or
// outside level 2, the indicator's autocorrelation is 1 at every lag
// (R(k) = 10 (10 - k) / (1000 - 100 k) - 0.1^2 = 0.09 = R(0)) and
// gamma = 2 sum_{k=1}^{9} (1 - k/10) = 9 (= 1/p0 - 1).
TEST(SubsetSimulation, FrozenChainsHaveTheLargestCorrelationFactor) {
  SubsetSimulationOptions o;
  o.proposal_std = 1e-12;
  o.max_levels = 3;
  NormalStream random(3);
  const SubsetSimulationResult r = SubsetSimulation(Linear(kBeta3), kDimension, o, random);
  ASSERT_EQ(r.levels.size(), 3u);
  EXPECT_EQ(r.levels[0].gamma, 0.0);
  EXPECT_NEAR(r.levels[1].gamma, 9.0, 1e-9);
}

TEST(SubsetSimulation, MaxLevelsStopsTheSearch) {
  SubsetSimulationOptions o;
  o.max_levels = 1;  // plain Monte Carlo with 1000 points: no failure of P = 1e-6 (P(any) = 1e-3)
  NormalStream random(5);
  const SubsetSimulationResult r = SubsetSimulation(Linear(kBeta6), kDimension, o, random);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.probability, 0.0);
  EXPECT_TRUE(std::isinf(r.cov));
  EXPECT_EQ(r.evaluations, 1000);
}

}  // namespace
}  // namespace tra::requirements
