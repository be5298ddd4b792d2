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
    if (next_ == kBlock) Refill();
    const size_t k = next_++;
    return {std_phi_ * a_[k], std_rate_ * b_[k]};
  }

 private:
  // The deviates are drawn kBlock samples ahead (NormalStream::NextPairs), the same as pairs of Next().
  static constexpr size_t kBlock = 64;
  void Refill() {
    normal_.NextPairs(static_cast<int>(kBlock), a_, b_);
    next_ = 0;
  }
  NormalStream normal_;
  double std_phi_, std_rate_;
  double a_[kBlock], b_[kBlock];
  size_t next_ = kBlock;
};

/// The N+1 samples the sampled controller of `params` uses when no noise
/// file is given (sensor.seed, sensor.noise_std_deg, sensor.rate_noise_std_deg).
std::vector<NoiseSample> GenerateNoise(const Params& params);

}  // namespace tra
