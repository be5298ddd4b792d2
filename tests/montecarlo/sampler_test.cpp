// The sampling engine: counter-based uniforms, Latin hypercube strata,
// Sobol points against the published sequence and an independent
// Bratley-Fox construction, the digital shift.
#include "montecarlo/sampler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "montecarlo/random.hpp"

namespace tra::montecarlo {
namespace {

constexpr double kTwoPow64 = 18446744073709551616.0;

TEST(RandomTest, UnitIsInsideTheOpenInterval) {
  EXPECT_GT(Unit(0), 0.0);
  EXPECT_LT(Unit(~std::uint64_t{0}), 1.0);
  EXPECT_EQ(Unit(0), 0x1p-53);
  EXPECT_EQ(Unit(~std::uint64_t{0}), 1 - 0x1p-53);
}

TEST(RandomTest, SplitMix64KnownValue) {
  // splitmix64 seeded with 0: first output 0xe220a8397b1dcdaf (the reference
  // implementation by Vigna, prng.di.unimi.it/splitmix64.c).
  EXPECT_EQ(Mix(0), 0xe220a8397b1dcdafULL);
}

TEST(RandomTest, PermutationIsABijection) {
  for (std::uint64_t n : {1u, 2u, 3u, 17u, 256u, 1000u, 4097u}) {
    for (std::uint64_t key : {0ull, 1ull, 0xdeadbeefull}) {
      const Permutation p(n, key);
      std::vector<bool> hit(n, false);
      for (std::uint64_t i = 0; i < n; ++i) {
        const std::uint64_t v = p(i);
        ASSERT_LT(v, n);
        ASSERT_FALSE(hit[v]) << "n=" << n << " value " << v << " hit twice";
        hit[v] = true;
      }
    }
  }
  // Not the identity, and keys differ.
  const Permutation a(1000, 1), b(1000, 2);
  int fixed = 0, same = 0;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    fixed += a(i) == i;
    same += a(i) == b(i);
  }
  EXPECT_LT(fixed, 10);
  EXPECT_LT(same, 10);
}

TEST(RandomTest, NoiseSeedsDependOnSeedAndRun) {
  std::set<std::uint64_t> seeds;
  for (std::uint64_t i = 0; i < 1000; ++i) seeds.insert(RunNoiseSeed(1, i));
  EXPECT_EQ(seeds.size(), 1000u);
  EXPECT_NE(RunNoiseSeed(1, 5), RunNoiseSeed(2, 5));
  EXPECT_EQ(RunNoiseSeed(1, 5), RunNoiseSeed(1, 5));
}

TEST(SamplerTest, SobolFirstPointsMatchThePublishedSequence) {
  // Joe and Kuo's directions, textbook Gray-code order (also scipy's
  // Sobol(scramble=False)): dimensions 1 to 3, points 0 to 9.
  const double expected[10][3] = {{0, 0, 0},          {0.5, 0.5, 0.5},       {0.75, 0.25, 0.25},
                                  {0.25, 0.75, 0.75}, {0.375, 0.375, 0.625}, {0.875, 0.875, 0.125},
                                  {0.625, 0.125, 0.875}, {0.125, 0.625, 0.375}, {0.1875, 0.3125, 0.9375},
                                  {0.6875, 0.8125, 0.4375}};
  for (std::uint64_t i = 0; i < 10; ++i) {
    std::uint64_t x[3];
    SobolPoint(i, 3, x);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(static_cast<double>(x[j]) / kTwoPow64, expected[i][j]) << i << "," << j;
  }
}

// An independent Sobol generator (Bratley and Fox 1988, Gray-code order)
// with Joe and Kuo's new-joe-kuo-6.21201 parameters for dimensions 2 to 6.
struct JoeKuo {
  unsigned s, a;
  std::vector<std::uint64_t> m;
};
std::vector<std::uint64_t> Directions(const JoeKuo& p) {
  std::vector<std::uint64_t> m(64);
  for (unsigned k = 0; k < p.s; ++k) m[k] = p.m[k];
  for (unsigned k = p.s; k < 64; ++k) {
    std::uint64_t v = m[k - p.s] ^ (m[k - p.s] << p.s);
    for (unsigned r = 1; r < p.s; ++r)
      if ((p.a >> (p.s - 1 - r)) & 1) v ^= m[k - r] << r;
    m[k] = v;
  }
  std::vector<std::uint64_t> v(64);
  for (unsigned k = 0; k < 64; ++k) v[k] = m[k] << (63 - k);  // m_k / 2^(k+1) as a 64-bit fraction
  return v;
}

TEST(SamplerTest, SobolMatchesAnIndependentConstruction) {
  std::vector<std::vector<std::uint64_t>> v;
  v.push_back(Directions({1, 0, {1}}));  // dimension 1: van der Corput
  for (const JoeKuo& p : {JoeKuo{1, 0, {1}}, JoeKuo{2, 1, {1, 3}}, JoeKuo{3, 1, {1, 3, 1}}, JoeKuo{3, 2, {1, 1, 1}},
                          JoeKuo{4, 1, {1, 1, 3, 3}}})
    v.push_back(Directions(p));
  // Dimension 1 is the degree-0 case: all m_k = 1.
  for (unsigned k = 0; k < 64; ++k) v[0][k] = std::uint64_t{1} << (63 - k);
  const size_t d = v.size();
  std::vector<std::uint64_t> state(d, 0), got(d);
  for (std::uint64_t i = 0; i < 4096; ++i) {
    if (i > 0) {
      // Gray code: point i flips direction number of the lowest zero bit of i - 1.
      unsigned c = 0;
      while ((i - 1) >> c & 1) ++c;
      for (size_t j = 0; j < d; ++j) state[j] ^= v[j][c];
    }
    SobolPoint(i, d, got.data());
    for (size_t j = 0; j < d; ++j) ASSERT_EQ(got[j], state[j]) << "point " << i << " dimension " << j + 1;
  }
}

void ExpectOnePerStratum(const Sampler& sampler, std::uint64_t n) {
  for (size_t j = 0; j < sampler.dimensions(); ++j) {
    std::vector<int> hits(n, 0);
    for (std::uint64_t i = 0; i < n; ++i) {
      const double u = sampler.Point(i)[j];
      ASSERT_GT(u, 0.0);
      ASSERT_LT(u, 1.0);
      ++hits[static_cast<size_t>(std::floor(u * static_cast<double>(n)))];
    }
    for (std::uint64_t k = 0; k < n; ++k) ASSERT_EQ(hits[k], 1) << "dimension " << j << " stratum " << k;
  }
}

TEST(SamplerTest, LatinHypercubeHitsEachStratumOnce) {
  for (std::uint64_t n : {1u, 2u, 7u, 100u, 1000u}) ExpectOnePerStratum(Sampler(Sampling::kLhs, 42, n, 5), n);
}

TEST(SamplerTest, ShiftedSobolKeepsItsStrata) {
  // The random digital shift keeps the (0, m, 1)-net of every coordinate.
  for (std::uint64_t n : {2u, 64u, 1024u}) ExpectOnePerStratum(Sampler(Sampling::kSobol, 9, n, 6), n);
}

TEST(SamplerTest, PointsAreFunctionsOfSeedAndIndex) {
  for (Sampling s : {Sampling::kRandom, Sampling::kSobol}) {
    const Sampler a(s, 5, 100, 4), b(s, 5, 5000, 4), other(s, 6, 100, 4);
    for (std::uint64_t i = 0; i < 100; ++i) {
      EXPECT_EQ(a.Point(i), b.Point(i));  // the run count does not matter
      EXPECT_NE(a.Point(i), other.Point(i));
    }
  }
  // LHS depends on the run count (the strata), and still on the seed.
  EXPECT_NE(Sampler(Sampling::kLhs, 5, 100, 2).Point(3), Sampler(Sampling::kLhs, 6, 100, 2).Point(3));
  EXPECT_EQ(Sampler(Sampling::kLhs, 5, 100, 2).Point(3), Sampler(Sampling::kLhs, 5, 100, 2).Point(3));
}

TEST(SamplerTest, EveryMethodGivesUniformCoordinates) {
  // Means of the coordinates and of their squares; and independence of two
  // coordinates (mean of the product). Tolerances: 5 standard errors of
  // iid sampling (LHS and Sobol are more precise than that).
  constexpr std::uint64_t kN = 8192;
  for (Sampling s : {Sampling::kRandom, Sampling::kLhs, Sampling::kSobol}) {
    const Sampler sampler(s, 11, kN, 3);
    double m[3] = {0, 0, 0}, q[3] = {0, 0, 0}, p01 = 0;
    for (std::uint64_t i = 0; i < kN; ++i) {
      const std::vector<double> u = sampler.Point(i);
      for (int j = 0; j < 3; ++j) {
        m[j] += u[j] / kN;
        q[j] += u[j] * u[j] / kN;
      }
      p01 += u[0] * u[1] / kN;
    }
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(m[j], 0.5, 5 * std::sqrt(1.0 / 12 / kN)) << SamplingName(s);
      EXPECT_NEAR(q[j], 1.0 / 3, 5 * std::sqrt(4.0 / 45 / kN)) << SamplingName(s);
    }
    EXPECT_NEAR(p01, 0.25, 5 * std::sqrt(7.0 / 144 / kN)) << SamplingName(s);
  }
}

TEST(SamplerTest, SamplingNames) {
  for (Sampling s : {Sampling::kRandom, Sampling::kLhs, Sampling::kSobol}) EXPECT_EQ(ParseSampling(SamplingName(s)), s);
  EXPECT_THROW(ParseSampling("halton"), std::invalid_argument);
}

}  // namespace
}  // namespace tra::montecarlo
