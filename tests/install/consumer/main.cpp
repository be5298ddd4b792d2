// Runs one simulation through the installed library: the study file given,
// as `tra simulate` would (1 s of it), and prints its RMSE as summary.json writes it.
#include <cstdio>
#include <exception>

#include "base/number.hpp"
#include "io/noise_file.hpp"
#include "io/study.hpp"
#include "sim/simulator.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer STUDY.ini\n");
    return 2;
  }
  try {
    tra::Params params = tra::LoadStudyFile(argv[1]);
    params.sim.t_end = 1.0;
    params.Validate();
    const auto noise = tra::ReadRunNoise(params);
    const tra::SimResult r = tra::Simulate(params, {}, noise ? &*noise : nullptr);
    if (!r.ok()) return 3;
    std::printf("%s\n", tra::FormatDouble(r.metrics.rmse_rad).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
