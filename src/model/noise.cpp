#include "model/noise.hpp"

#include "model/params.hpp"

namespace tra {

std::vector<NoiseSample> GenerateNoise(const Params& params) {
  const long n = params.GridIntervals();
  NoiseGenerator gen(params.sensor.seed, DegToRad(params.sensor.noise_std_deg),
                     DegToRad(params.sensor.rate_noise_std_deg));
  std::vector<NoiseSample> out(static_cast<size_t>(n + 1));
  for (auto& sample : out) sample = gen.Next();
  return out;
}

}  // namespace tra
