// Sensor noise (src/model/noise.cpp): the noise of one run, from the seeded
// normal stream of base/normal_stream.hpp.
#include "model/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "model/params.hpp"
#include "support/bits.hpp"

namespace tra {
namespace {

using testing::Bits;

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
