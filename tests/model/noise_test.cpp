// Sensor noise (src/model/noise.cpp): a seeded, platform-independent normal
// stream and the noise of one run.
#include "model/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "model/params.hpp"

namespace tra {
namespace {

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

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

// The stream documented in noise.hpp, built independently here: the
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

TEST(NoiseGenerator, DrawsBothChannelsFromOneStream) {
  NormalStream s(9);
  NoiseGenerator g(9, 2.0, 3.0);
  for (int k = 0; k < 50; ++k) {
    const double a = s.Next(), b = s.Next();
    const NoiseSample n = g.Next();
    EXPECT_EQ(n.n_phi, 2.0 * a);
    EXPECT_EQ(n.n_rate, 3.0 * b);
  }
}

TEST(GenerateNoise, LengthSeedAndScale) {
  Params p;  // t_end 10, Ts 0.001: N = 10000
  p.sensor.rate_noise_std_deg = 0.5;
  const std::vector<NoiseSample> noise = GenerateNoise(p);
  ASSERT_EQ(noise.size(), 10001u);

  // Sample standard deviations: the relative standard error of a sample
  // std is about 1/sqrt(2n); allow 4 of them.
  const double n = static_cast<double>(noise.size());
  double sp = 0, sr = 0;
  for (const auto& s : noise) {
    sp += s.n_phi * s.n_phi;
    sr += s.n_rate * s.n_rate;
  }
  const double std_phi = std::sqrt(sp / n), std_rate = std::sqrt(sr / n);
  const double rel = 4.0 / std::sqrt(2.0 * n);
  EXPECT_NEAR(std_phi / DegToRad(0.115), 1.0, rel);
  EXPECT_NEAR(std_rate / DegToRad(0.5), 1.0, rel);

  // Deterministic from the seed; the same as the generator; another seed differs.
  const std::vector<NoiseSample> again = GenerateNoise(p);
  NoiseGenerator g(p.sensor.seed, DegToRad(0.115), DegToRad(0.5));
  for (size_t k = 0; k < noise.size(); ++k) {
    ASSERT_EQ(Bits(noise[k].n_phi), Bits(again[k].n_phi));
    ASSERT_EQ(Bits(noise[k].n_rate), Bits(again[k].n_rate));
    const NoiseSample s = g.Next();
    ASSERT_EQ(Bits(noise[k].n_phi), Bits(s.n_phi));
    ASSERT_EQ(Bits(noise[k].n_rate), Bits(s.n_rate));
  }
  Params q = p;
  q.sensor.seed = 2;
  EXPECT_NE(GenerateNoise(q)[0].n_phi, noise[0].n_phi);

  // Changing one channel's level never shifts the other channel's stream.
  Params r = p;
  r.sensor.rate_noise_std_deg = 0;
  const std::vector<NoiseSample> quiet = GenerateNoise(r);
  for (size_t k = 0; k < noise.size(); ++k) {
    ASSERT_EQ(Bits(quiet[k].n_phi), Bits(noise[k].n_phi));
    ASSERT_EQ(quiet[k].n_rate, 0.0);
  }
}

TEST(GenerateNoise, LengthFollowsTheGrid) {
  Params p;
  p.sim.t_end = 2;
  EXPECT_EQ(GenerateNoise(p).size(), 2001u);
  p.controller.sample_time = 0.01;
  EXPECT_EQ(GenerateNoise(p).size(), 201u);
}

}  // namespace
}  // namespace tra
