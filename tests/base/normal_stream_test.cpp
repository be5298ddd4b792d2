// The seeded, platform-independent normal stream (src/base/normal_stream.cpp).
#include "base/normal_stream.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <random>
#include <vector>

#include "support/bits.hpp"

namespace tra {
namespace {

using testing::Bits;

std::vector<double> Draw(std::uint64_t seed, int n) {
  NormalStream s(seed);
  std::vector<double> out(n);
  for (auto& x : out) x = s.Next();
  return out;
}

TEST(NormalStream, SameSeedSameStreamOtherSeedDiffers) {
  const auto a = Draw(42, 1001);  // odd count: ends on the first of a pair
  const auto b = Draw(42, 1001);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(Bits(a[i]), Bits(b[i])) << i;
  const auto c = Draw(43, 1001);
  int same = 0;
  for (size_t i = 0; i < a.size(); ++i) same += (a[i] == c[i]);
  EXPECT_EQ(same, 0);
  const auto z = Draw(0, 10);  // seed 0 is a seed like any other
  for (double x : z) EXPECT_TRUE(std::isfinite(x));
}

// The stream documented in normal_stream.hpp, built independently here: the
// Marsaglia polar method on uniforms in (-1, 1) made from the top 53 bits of
// std::mt19937_64 (whose output the C++ standard fixes for every platform),
// two deviates per accepted pair, the first one first.
TEST(NormalStream, IsThePolarMethodOnMt19937_64) {
  for (std::uint64_t seed : {1ULL, 2ULL, 12345ULL, 0xFFFFFFFFFFFFFFFFULL}) {
    std::mt19937_64 engine(seed);
    std::vector<double> expected;
    while (expected.size() < 20) {
      const double u = 2.0 * std::ldexp(static_cast<double>(engine() >> 11), -53) - 1.0;
      const double v = 2.0 * std::ldexp(static_cast<double>(engine() >> 11), -53) - 1.0;
      const double q = u * u + v * v;
      if (q >= 1.0 || q == 0.0) continue;
      const double f = std::sqrt(-2.0 * std::log(q) / q);
      expected.push_back(u * f);
      expected.push_back(v * f);
    }
    const auto got = Draw(seed, 20);
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(Bits(got[i]), Bits(expected[i])) << "seed " << seed << " i " << i;
  }
  // The standard's own check value of mt19937_64 (the 10000th output for
  // the default seed), so the engine itself is the one named.
  std::mt19937_64 engine;
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042ULL);
}

TEST(NormalStream, MeanVarianceAndShape) {
  // n draws of N(0, 1): the standard error of the sample mean is 1/sqrt(n);
  // that of the sample variance is sqrt(Var(z^2)/n) = sqrt(2/n) (Var(z^2) = 2
  // for a standard normal). A correct generator passes 4 standard errors
  // with probability 1 - 6e-5 for each check; and the seed is fixed, so the
  // test is deterministic anyway.
  const int n = 200000;
  NormalStream s(2024);
  double sum = 0, sum2 = 0;
  long within1 = 0;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) {
    x[i] = s.Next();
    sum += x[i];
    if (std::fabs(x[i]) < 1.0) ++within1;
  }
  const double mean = sum / n;
  for (double v : x) sum2 += (v - mean) * (v - mean);
  const double var = sum2 / (n - 1);
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 4.0 * std::sqrt(2.0 / n));
  // P(|z| < 1) = erf(1/sqrt 2) = 0.682689...; SE of a fraction p is sqrt(p(1-p)/n).
  const double p = std::erf(1.0 / std::sqrt(2.0));
  EXPECT_NEAR(static_cast<double>(within1) / n, p, 4.0 * std::sqrt(p * (1 - p) / n));
}

// Uniform(): (k + 1/2) 2^-52 from the top 52 bits k of the engine's next
// output, built independently here; a deviate Next() holds back survives it.
TEST(NormalStream, UniformIsTheTop53BitsAndLeavesTheNormalPairAlone) {
  NormalStream s(77);
  std::mt19937_64 engine(77);
  for (int i = 0; i < 100; ++i) {
    const double expected = std::ldexp(static_cast<double>(engine() >> 12) + 0.5, -52);
    const double u = s.Uniform();
    ASSERT_EQ(Bits(u), Bits(expected)) << i;
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  // Next, Uniform, Next: the second Next is the spare of the first pair, as in a stream without the Uniform.
  NormalStream a(5), b(5);
  const double first = a.Next();
  a.Uniform();
  const double second = a.Next();
  EXPECT_EQ(Bits(first), Bits(b.Next()));
  EXPECT_EQ(Bits(second), Bits(b.Next()));
  // The extremes: k = 0 gives 2^-53, k = 2^52 - 1 gives 1 - 2^-53, both inside
  // (0, 1); with 53 bits, (2^53 - 1/2) 2^-53 would round to 1.
  EXPECT_EQ(std::ldexp(0.0 + 0.5, -52), std::ldexp(1.0, -53));
  EXPECT_EQ(std::ldexp(4503599627370495.0 + 0.5, -52), 1.0 - std::ldexp(1.0, -53));
  EXPECT_EQ(std::ldexp(9007199254740991.0 + 0.5, -53), 1.0);
}

}  // namespace
}  // namespace tra

namespace tra {
namespace {

// The pairs drawn together are the deviates of Next() one at a time, bit for bit, over many rejections, in
// chunks of every size and after a Uniform(); a stream holding a deviate back is refused.
TEST(NormalStream, NextPairsAreTheDeviatesOfNext) {
  for (std::uint64_t seed : {1ull, 2ull, 77ull, 123456789ull}) {
    NormalStream one(seed), pairs(seed);
    for (int n : {1, 2, 63, 64, 65, 200, 1000}) {
      std::vector<double> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
      pairs.NextPairs(n, a.data(), b.data());
      for (int i = 0; i < n; ++i) {
        const double x = one.Next(), y = one.Next();
        ASSERT_EQ(std::memcmp(&x, &a[static_cast<size_t>(i)], sizeof x), 0) << seed << " " << n << " " << i;
        ASSERT_EQ(std::memcmp(&y, &b[static_cast<size_t>(i)], sizeof y), 0) << seed << " " << n << " " << i;
      }
      EXPECT_EQ(one.Uniform(), pairs.Uniform());
    }
    one.Next();
    pairs.Next();
    double a = 0, b = 0;
    EXPECT_THROW(pairs.NextPairs(1, &a, &b), std::logic_error);
  }
}

}  // namespace
}  // namespace tra
