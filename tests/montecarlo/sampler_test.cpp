// The sampling engine: counter-based uniforms, Latin hypercube strata,
// Sobol points against the published sequence and an independent
// Bratley-Fox construction, the digital shift; the derivations of
// random.hpp against values computed independently (Python).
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
  // The derivation of random.hpp, Derive(Derive(seed, kTagNoise), run),
  // evaluated with an independent splitmix64 (Python integers): these are
  // also the seeds that runs.csv records for runs 0 and 5 of a study with
  // mc.seed = 1 and for run 0 of one with mc.seed = 2024.
  EXPECT_EQ(RunNoiseSeed(1, 0), 12741374968897995697ULL);
  EXPECT_EQ(RunNoiseSeed(1, 5), 1584927238956472309ULL);
  EXPECT_EQ(RunNoiseSeed(2024, 0), 6661750477342527100ULL);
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
  EXPECT_NE(Sampler(Sampling::kLhs, 5, 100, 2).Point(3), Sampler(Sampling::kLhs, 5, 101, 2).Point(3));
}

// The cell index k of a value Unit(w) = (k + 1/2) / 2^52: exact, since
// k + 1/2 < 2^52 has 53 significant bits.
std::uint64_t CellOf(double u) { return static_cast<std::uint64_t>(u * 0x1p52); }

TEST(SamplerTest, RandomPointsFollowTheirDerivation) {
  // u_ij = Unit(Derive(Derive(Derive(seed, kTagSample), i), j)) (random.hpp),
  // evaluated with an independent splitmix64 in Python for seed 5.
  const Sampler sampler(Sampling::kRandom, 5, 10, 2);
  EXPECT_EQ(sampler.Point(0), (std::vector<double>{0.5520540268207318, 0.6370396244906823}));
  EXPECT_EQ(sampler.Point(3), (std::vector<double>{0.26346863087069095, 0.4737182184670431}));
}

TEST(SamplerTest, LatinHypercubePointsFollowTheirDerivation) {
  // u_ij = (P_j(i) + v_ij) / n with P_j the permutation keyed by
  // Derive(Derive(seed, kTagLhs), j) and v_ij = Unit(Derive(Derive(Derive(seed,
  // kTagLhsJitter), i), j)) (random.hpp). The values of run 3 of 100 and of 101
  // with seed 5 come from a Python port of the Feistel permutation: the same
  // strata 31 and 47, other positions (the jitter is divided by n).
  EXPECT_EQ(Sampler(Sampling::kLhs, 5, 100, 2).Point(3),
            (std::vector<double>{0.3118334169711396, 0.4739830365631038}));
  EXPECT_EQ(Sampler(Sampling::kLhs, 5, 101, 2).Point(3),
            (std::vector<double>{0.30874595739716787, 0.4692901352109939}));
  // Every run of a study, in forward and in reverse order and alone from a
  // fresh sampler: the same point, made of its stratum and its own jitter.
  constexpr std::uint64_t kRuns = 37;
  const Sampler forward(Sampling::kLhs, 8, kRuns, 3), backward(Sampling::kLhs, 8, kRuns, 3);
  std::vector<std::vector<double>> points(kRuns);
  for (std::uint64_t i = 0; i < kRuns; ++i) points[i] = forward.Point(i);
  for (std::uint64_t i = kRuns; i-- > 0;) ASSERT_EQ(backward.Point(i), points[i]) << "run " << i;
  EXPECT_EQ(Sampler(Sampling::kLhs, 8, kRuns, 3).Point(20), points[20]);
  for (std::size_t j = 0; j < 3; ++j) {
    const Permutation strata(kRuns, Derive(Derive(8, kTagLhs), j));
    for (std::uint64_t i = 0; i < kRuns; ++i) {
      const double jitter = Unit(Derive(Derive(Derive(8, kTagLhsJitter), i), j));
      EXPECT_EQ(points[i][j], (static_cast<double>(strata(i)) + jitter) / kRuns) << "run " << i << " dimension " << j;
    }
  }
}

TEST(SamplerTest, SobolPointsAreTheSequenceXorOneShiftPerDimension) {
  // Point 0 of the sequence is the origin, so the shifted point 0 is the
  // shift itself: Unit(Derive(Derive(seed, kTagSobol), j)), evaluated in
  // Python for seed 2024. (A study with mc.seed = 2024 records its run 0 as
  // mass.m = uniform(2.4, 3.6) at 2.4 + 1.2 * 0.9012080187687345 = 3.481449622522481.)
  constexpr std::uint64_t kRuns = 64;
  const Sampler sampler(Sampling::kSobol, 2024, kRuns, 6);
  const std::vector<double> origin = sampler.Point(0);
  EXPECT_EQ(origin[0], 0.9012080187687345);
  EXPECT_EQ(origin[1], 0.7146034751932059);
  EXPECT_EQ(origin[2], 0.6419056711667107);
  // Point 1 of the sequence is (1/2, ..., 1/2): the top bit flips, each
  // coordinate moves by exactly 1/2 around the circle.
  const std::vector<double> one = sampler.Point(1);
  for (std::size_t j = 0; j < 6; ++j) EXPECT_EQ(one[j], origin[j] < 0.5 ? origin[j] + 0.5 : origin[j] - 0.5) << j;
  // Every point XOR point 0 is the unshifted point (its top 52 bits).
  for (std::uint64_t i = 0; i < kRuns; ++i) {
    const std::vector<double> u = sampler.Point(i);
    std::uint64_t x[6];
    SobolPoint(i, 6, x);
    for (std::size_t j = 0; j < 6; ++j)
      ASSERT_EQ(CellOf(u[j]) ^ CellOf(origin[j]), x[j] >> 12) << "point " << i << " dimension " << j;
  }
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
