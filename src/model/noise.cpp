#include "model/noise.hpp"

#include <cmath>

#include "model/params.hpp"

namespace tra {

double NormalStream::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Uniform on (-1, 1) from the top 53 bits of the engine's output.
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  double u, v, q;
  do {
    u = 2.0 * static_cast<double>(engine_() >> 11) * kScale - 1.0;
    v = 2.0 * static_cast<double>(engine_() >> 11) * kScale - 1.0;
    q = u * u + v * v;
  } while (q >= 1.0 || q == 0.0);
  const double f = std::sqrt(-2.0 * std::log(q) / q);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

std::vector<NoiseSample> GenerateNoise(const Params& params) {
  const long n = params.GridIntervals();
  NoiseGenerator gen(params.sensor.seed, DegToRad(params.sensor.noise_std_deg),
                     DegToRad(params.sensor.rate_noise_std_deg));
  std::vector<NoiseSample> out(static_cast<size_t>(n + 1));
  for (auto& sample : out) sample = gen.Next();
  return out;
}

}  // namespace tra
