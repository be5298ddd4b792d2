// Sensor noise generated from a seed (base/normal_stream.hpp), reproducible
// on every platform. (A recorded sequence is read and written by
// src/io/noise_file.)
#pragma once

#include <cstdint>
#include <vector>

#include "base/normal_stream.hpp"

namespace tra {

struct Params;

/// Noise added at sample k: y_k = phi(t_k) + n_phi, r_k = omega(t_k) + n_rate.
struct NoiseSample {
  double n_phi = 0;   ///< [rad]
  double n_rate = 0;  ///< [rad/s]
};

/// The noise of one run. At each sample both channels are drawn (angle
/// first), whatever their standard deviations, so that changing one channel's
/// level never shifts the other's stream.
class NoiseGenerator {
 public:
  NoiseGenerator(std::uint64_t seed, double std_phi_rad, double std_rate_rad)
      : normal_(seed), std_phi_(std_phi_rad), std_rate_(std_rate_rad) {}
  NoiseSample Next() {
    const double a = normal_.Next();
    const double b = normal_.Next();
    return {std_phi_ * a, std_rate_ * b};
  }

 private:
  NormalStream normal_;
  double std_phi_, std_rate_;
};

/// The N+1 samples the sampled controller of `params` uses when no noise
/// file is given (sensor.seed, sensor.noise_std_deg, sensor.rate_noise_std_deg).
std::vector<NoiseSample> GenerateNoise(const Params& params);

}  // namespace tra
