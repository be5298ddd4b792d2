// The distributions of [uncertain]: parsing and its errors, and each law's
// moments and marginal against the exact ones (Kolmogorov-Smirnov).
#include "montecarlo/distribution.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "montecarlo/random.hpp"
#include "montecarlo/sampler.hpp"

namespace tra::montecarlo {
namespace {

// n independent draws of `d` from the study sampler (random, seed 7).
std::vector<double> Draw(const Distribution& d, std::uint64_t n) {
  const Sampler sampler(Sampling::kRandom, 7, n, 1);
  std::vector<double> x(n);
  for (std::uint64_t i = 0; i < n; ++i) x[i] = d.Quantile(sampler.Point(i)[0]);
  return x;
}

// sup |F_n - F| of the sample against the exact CDF.
double KolmogorovSmirnov(std::vector<double> x, const Distribution& d) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double worst = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double f = d.Cdf(x[i]);
    worst = std::max({worst, std::fabs(f - static_cast<double>(i) / n), std::fabs(f - static_cast<double>(i + 1) / n)});
  }
  return worst;
}

void CheckLaw(const std::string& text) {
  SCOPED_TRACE(text);
  const Distribution d = Distribution::Parse(text);
  constexpr std::uint64_t kN = 20000;
  const std::vector<double> x = Draw(d, kN);
  double mean = 0;
  for (double v : x) mean += v;
  mean /= kN;
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= (kN - 1);
  // The sample mean is within 4 standard errors of the exact mean (a failure
  // with a correct law has probability 6e-5; the draws are fixed, so the
  // test is deterministic). The variance: within 5 % (its relative standard
  // error is sqrt((kurtosis - 1) / n) < 2 % for these laws).
  EXPECT_NEAR(mean, d.Mean(), 4 * std::sqrt(d.Variance() / kN));
  EXPECT_NEAR(var / d.Variance(), 1.0, 0.05);
  // KS: the 1 % critical value of sqrt(n) D is 1.63.
  EXPECT_LT(std::sqrt(static_cast<double>(kN)) * KolmogorovSmirnov(x, d), 1.63);
}

TEST(DistributionTest, MomentsAndMarginals) {
  CheckLaw("uniform(2.5, 3.5)");
  CheckLaw("normal(-0.1, 0.05)");
  CheckLaw("truncnormal(0.08, 0.02, 0.05, 0.2)");
  CheckLaw("truncnormal(0, 1, 1.5, 4)");     // both bounds in the upper tail
  CheckLaw("truncnormal(0, 1, -6, -2.5)");   // both bounds in the lower tail
  CheckLaw("lognormal(-2.16, 0.25)");
}

TEST(DistributionTest, TruncatedNormalExactMoments) {
  // Standard normal on [0, inf): mean sqrt(2/pi), variance 1 - 2/pi.
  const Distribution d = Distribution::Parse("truncnormal(0, 1, 0, 40)");
  EXPECT_NEAR(d.Mean(), std::sqrt(2 / 3.14159265358979323846), 1e-12);
  EXPECT_NEAR(d.Variance(), 1 - 2 / 3.14159265358979323846, 1e-12);
  // Samples stay inside the bounds, also at the extreme uniforms.
  const Distribution t = Distribution::Parse("truncnormal(0.08, 0.02, 0.05, 0.2)");
  for (double u : {1e-16, 1e-9, 0.5, 1 - 1e-9, 1 - 1e-16}) {
    EXPECT_GE(t.Quantile(u), 0.05);
    EXPECT_LE(t.Quantile(u), 0.2);
  }
}

TEST(DistributionTest, QuantileIsTheInverseCdf) {
  for (const char* text : {"uniform(-1, 3)", "normal(2, 0.5)", "truncnormal(1, 2, -1, 2)", "lognormal(0.3, 0.4)"}) {
    const Distribution d = Distribution::Parse(text);
    for (double u : {1e-6, 0.01, 0.3, 0.5, 0.77, 0.999})
      EXPECT_NEAR(d.Cdf(d.Quantile(u)), u, 1e-10 + 1e-9 * u) << text << " u=" << u;
  }
}

TEST(DistributionTest, ChoiceFrequencies) {
  // A repeated value weighs double: P(paper) = 2/3.
  const Distribution d = Distribution::Parse("choice(coulomb, paper, paper)");
  ASSERT_TRUE(d.is_choice());
  const Sampler sampler(Sampling::kRandom, 3, 30000, 1);
  std::map<std::string, int> count;
  for (std::uint64_t i = 0; i < 30000; ++i) ++count[d.choices()[d.ChoiceIndex(sampler.Point(i)[0])]];
  // Binomial standard error of 1/3 at n = 30000 is 0.0027: 4 of them.
  EXPECT_NEAR(count["coulomb"] / 30000.0, 1.0 / 3, 0.011);
  EXPECT_NEAR(count["paper"] / 30000.0, 2.0 / 3, 0.011);
  EXPECT_EQ(d.ChoiceIndex(1e-300), 0u);
  EXPECT_EQ(d.ChoiceIndex(1 - 1e-16), 2u);
}

TEST(DistributionTest, CanonicalTextRoundTrips) {
  // The canonical text: single spaces after commas, numbers in shortest
  // round-trip form (all 17 digits when they are needed).
  const std::pair<const char*, const char*> cases[] = {
      {"uniform(2.5,3.5)", "uniform(2.5, 3.5)"},
      {" normal( -0.1 , 0.05 ) ", "normal(-0.1, 0.05)"},
      {"truncnormal(0.08, 0.02, 0.05, 0.2)", "truncnormal(0.08, 0.02, 0.05, 0.2)"},
      {"lognormal(-2.16282315061889, 0.3)", "lognormal(-2.16282315061889, 0.3)"},
      {"uniform(0.1, 0.30000000000000004)", "uniform(0.1, 0.30000000000000004)"},
      {"choice(coulomb,  paper)", "choice(coulomb, paper)"},
      {"choice(1, 2.5, 4)", "choice(1, 2.5, 4)"}};
  for (const auto& [text, canonical] : cases) {
    const Distribution d = Distribution::Parse(text);
    EXPECT_EQ(d.ToString(), canonical) << text;
    const Distribution again = Distribution::Parse(d.ToString());
    EXPECT_EQ(again.ToString(), canonical) << text;
    EXPECT_EQ(again.parameters(), d.parameters()) << text;
    EXPECT_EQ(again.choices(), d.choices()) << text;
  }
  EXPECT_EQ(Distribution::Parse("uniform(0.1, 0.30000000000000004)").parameters()[1], 0.1 + 0.2);
  EXPECT_EQ(Distribution::Parse("choice(1, 2.5, 4)").choices(), (std::vector<std::string>{"1", "2.5", "4"}));
}

TEST(DistributionTest, BadTextNamesTheRule) {
  auto message = [](const std::string& text) {
    try {
      Distribution::Parse(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("uniform(3, 2)"), "uniform(a, b) needs a < b, has 'uniform(3, 2)'");
  EXPECT_EQ(message("normal(1, 0)"), "normal(mu, sigma) needs sigma > 0, has 'normal(1, 0)'");
  EXPECT_EQ(message("normal(1)"), "normal(mu, sigma) takes 2 numbers, found 1 in 'normal(1)'");
  EXPECT_EQ(message("gamma(1, 2)"),
            "unknown distribution 'gamma' (one of uniform, normal, truncnormal, lognormal, choice)");
  EXPECT_EQ(message("uniform 1 2"),
            "expected NAME(ARGS) with NAME one of uniform, normal, truncnormal, lognormal, choice, found 'uniform 1 2'");
  EXPECT_EQ(message("uniform(1, x)"), "uniform(a, b) argument 2 must be a number, is 'x'");
  EXPECT_EQ(message("truncnormal(0, 1, 2, 1)"),
            "truncnormal(mu, sigma, a, b) needs a < b, has 'truncnormal(0, 1, 2, 1)'");
  EXPECT_EQ(message("truncnormal(0, 1, 50, 60)"),
            "truncnormal(mu, sigma, a, b) needs [a, b] to hold some probability of N(mu, sigma^2), has "
            "'truncnormal(0, 1, 50, 60)'");
  EXPECT_EQ(message("choice()"), "choice(v1, v2, ...) needs at least one value");
  EXPECT_EQ(message("choice(a,,b)"), "choice(...): value 2 is empty");
  EXPECT_EQ(message("uniform(0, inf)"), "uniform(a, b) argument 2 must be a finite number, is 'inf'");
}

}  // namespace
}  // namespace tra::montecarlo

namespace tra::montecarlo {
namespace {

// Support() is the closed range every draw lies in: the extreme quantiles
// reach it, and a law with unbounded tails has an infinite end.
TEST(DistributionTest, SupportHoldsEveryDraw) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::map<std::string, std::pair<double, double>> expected = {
      {"uniform(2, 4)", {2, 4}},
      {"truncnormal(-0.1, 0.1, -0.45, 0.3)", {-0.45, 0.3}},
      {"lognormal(-2.2, 0.3)", {0, inf}},
      {"normal(-10, 1.5)", {-inf, inf}}};
  for (const auto& [text, range] : expected) {
    const Distribution d = Distribution::Parse(text);
    EXPECT_EQ(d.Support(), range) << text;
    for (double u : {1e-12, 0.5, 1 - 1e-12}) {
      EXPECT_GE(d.Quantile(u), d.Support().first) << text;
      EXPECT_LE(d.Quantile(u), d.Support().second) << text;
    }
  }
  EXPECT_THROW(Distribution::Parse("choice(a, b)").Support(), std::logic_error);
}

}  // namespace
}  // namespace tra::montecarlo
