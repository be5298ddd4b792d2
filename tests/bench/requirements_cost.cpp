#include "bench/requirements_cost.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "montecarlo/run.hpp"
#include "montecarlo/sampler.hpp"
#include "montecarlo/study.hpp"
#include "sim/simulator.hpp"

namespace tra::bench {
namespace {

// studies/requirements.ini with an uncertain mass (and, quick, 1 s runs), with or without its [requirements].
montecarlo::Study CostStudy(bool with_requirements, bool quick) {
  std::ifstream in(std::string(TRA_SOURCE_DIR) + "/studies/requirements.ini");
  std::ostringstream text;
  text << in.rdbuf();
  std::string ini = text.str();
  if (!with_requirements) ini.erase(ini.find("[requirements]"));
  ini = std::string(quick ? "[sim]\nt_end = 1\n\n" : "") + "[uncertain]\nmass.m = uniform(2.7, 3.3)\n\n" + ini;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("tra_bench_requirements_" + std::to_string(::getpid()) + ".ini")).string();
  std::ofstream(path) << ini;
  montecarlo::Study study = montecarlo::ReadStudy(path);
  std::filesystem::remove(path);
  return study;
}

}  // namespace

RequirementsCost MeasureRequirementsCost(bool quick, bool verbose) {
  const montecarlo::Study with = CostStudy(true, quick), plain = CostStudy(false, quick);
  const montecarlo::Sampler sampler_with = montecarlo::StudySampler(with), sampler_plain = montecarlo::StudySampler(plain);
  const std::vector<double> envelope_with = montecarlo::EnvelopeTimes(with), envelope_plain = montecarlo::EnvelopeTimes(plain);
  RequirementsCost cost;
  cost.runs = quick ? 4 : 200;
  cost.requirements = static_cast<int>(with.requirements.size());
  Simulator simulator;
  std::vector<double> t_plain, t_with, ratio;
  for (int r = -1; r < cost.runs; ++r) {  // run -1: a warm-up of both (buffers, caches), not counted
    const std::uint64_t run = static_cast<std::uint64_t>(std::max(r, 0));
    // The order alternates so that neither pays the other's cache misses more often.
    double a = 0, b = 0;
    for (int k = 0; k < 2; ++k) {
      const bool first_plain = (r % 2 == 0) == (k == 0);
      const double t0 = ThreadCpuSeconds();
      if (first_plain) {
        montecarlo::SimulateSample(plain, sampler_plain, run, simulator, envelope_plain);
      } else {
        montecarlo::SimulateSample(with, sampler_with, run, simulator, envelope_with);
      }
      (first_plain ? a : b) = ThreadCpuSeconds() - t0;
    }
    if (r < 0) continue;
    t_plain.push_back(a);
    t_with.push_back(b);
    ratio.push_back(b / a);
  }
  cost.plain = Summarize(t_plain);
  cost.with = Summarize(t_with);
  cost.added = Summarize(ratio).median - 1;
  if (verbose)
    std::fprintf(stderr, "requirements: %d samples, plain %.3g ms, with %d requirements %.3g ms, added %.2f %%\n",
                 cost.runs, 1e3 * cost.plain.median, cost.requirements, 1e3 * cost.with.median, 100 * cost.added);
  return cost;
}

std::string RequirementsCostSection(const RequirementsCost& c) {
  std::ostringstream md;
  md.precision(3);
  md << "## Cost of requirements in a Monte Carlo run\n\n"
     << "The samples of `studies/requirements.ini` with `mass.m = uniform(2.7, 3.3)` uncertain "
        "(`montecarlo::SimulateSample`, both controllers, the study's integrator and envelope), each simulated with "
        "the study's " << c.requirements << " requirements (its three and `kept_control`, the loss-of-control rule "
        "every study with requirements has) and without its `[requirements]`, the two interleaved sample by "
        "sample; CPU time of the thread. The added fraction is the median over the " << c.runs
     << " samples of (with / without) - 1; target under " << 100 * c.target << " %.\n\n"
     << "| samples | without (median) | with (median) | added | target | met |\n"
     << "|---|---|---|---|---|---|\n"
     << "| " << c.runs << " | " << 1e3 * c.plain.median << " ms | " << 1e3 * c.with.median << " ms | "
     << 100 * c.added << " % | < " << 100 * c.target << " % | " << (c.added < c.target ? "yes" : "no") << " |\n\n"
     << "Medians of CPU time on one thread: on a shared machine a figure within a few points of its target is no "
        "clear margin; run the benchmark again.\n\n";
  return md.str();
}

}  // namespace tra::bench
