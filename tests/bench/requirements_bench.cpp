// tra_bench_requirements: what evaluating requirements costs next to the
// simulation of a Monte Carlo run (Case 1, studies/case1.ini, with the
// integrator of a Monte Carlo study: 10,001 rows). Prints the median thread
// CPU time of the simulation, of building the signals from its rows and of
// each requirement's robustness, and the share of three requirements in the
// simulation's cost against the target (under 10 %).
//
//   tra_bench_requirements [--quick]
//
// Not a test: ctest runs `--quick` as a smoke test and asserts nothing about times.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "bench/measure.hpp"
#include "io/study.hpp"
#include "montecarlo/study.hpp"
#include "requirements/stl.hpp"
#include "sim/simulator.hpp"

namespace {

using tra::bench::Summarize;
using tra::bench::ThreadCpuSeconds;
namespace rq = tra::requirements;

constexpr double kTargetShare = 0.10;  // of the simulation's cost, for three requirements

// The median thread CPU time of one call of fn [s], from `samples` samples of
// `calls` calls each (so that one sample is well above the clock's resolution).
template <class Fn>
double MedianSeconds(int samples, int calls, Fn&& fn) {
  std::vector<double> times;
  for (int s = 0; s < samples; ++s) {
    const double t0 = ThreadCpuSeconds();
    for (int c = 0; c < calls; ++c) fn();
    times.push_back((ThreadCpuSeconds() - t0) / calls);
  }
  return Summarize(times).median;
}

// The signals of a run from its rows: one pass over the rows into the eleven columns.
rq::Signals SignalsOf(const std::vector<tra::TrajectoryRow>& rows) {
  std::vector<double> t(rows.size());
  std::vector<std::vector<double>> c(rq::kColumnCount, std::vector<double>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    const tra::TrajectoryRow& r = rows[i];
    t[i] = r.t;
    const double values[rq::kColumnCount] = {r.phi, r.phi_dot, r.l_m, r.l_m_dot, r.phi_ref, r.phi_meas,
                                             r.u_cmd, r.u, r.s, r.f_hat, r.f_r};
    for (int k = 0; k < rq::kColumnCount; ++k) c[static_cast<size_t>(k)][i] = values[k];
  }
  rq::Signals s(std::move(t));
  for (int k = 0; k < rq::kColumnCount; ++k) s.Set(static_cast<rq::Signal>(k), std::move(c[static_cast<size_t>(k)]));
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc == 2 && !std::strcmp(argv[1], "--quick");
  if (argc > 2 || (argc == 2 && !quick)) {
    std::fprintf(stderr, "usage: tra_bench_requirements [--quick]\n");
    return 2;
  }
  try {
    tra::Params params = tra::LoadStudyFile(std::string(TRA_SOURCE_DIR) + "/studies/case1.ini");
    params.sim.method = tra::montecarlo::kEnsembleMethod;
    params.Validate();
    std::vector<tra::TrajectoryRow> rows;
    tra::Simulator simulator;
    const tra::SimResult result = simulator.Run(params, [&](const tra::TrajectoryRow& r) { rows.push_back(r); });
    if (!result.ok()) throw std::runtime_error("the simulation failed: " + result.message);

    const int samples = quick ? 3 : 31;
    const double simulation = MedianSeconds(samples, 1, [&] { simulator.Run(params); });
    const double signals_cost = MedianSeconds(samples, quick ? 1 : 20, [&] { SignalsOf(rows); });
    const rq::Signals signals = SignalsOf(rows);

    struct Requirement {
      const char* name;
      const char* text;
      bool counted;  // one of the three whose share is the target's
    };
    const std::vector<Requirement> requirements = {
        {"track", "always[2,] abs(e_deg) < 1", true},
        {"settle", "eventually[0,3] always[0,] abs(e_deg) < 0.5", true},
        {"recover", "always[0,] (abs(e_deg) > 1 implies eventually[0,0.5] abs(e_deg) < 0.2)", true},
        {"hold", "always[0,] (abs(u) < 30 until[0,1] abs(e_deg) < 2)", false},
    };
    std::printf("Case 1 (studies/case1.ini), sim.method=%s: %zu rows; median thread CPU time\n",
                tra::MethodName(params.sim.method), rows.size());
    std::printf("  %-36s %9.1f us\n", "simulation", 1e6 * simulation);
    std::printf("  %-36s %9.1f us\n", "signals from the rows (11 columns)", 1e6 * signals_cost);
    double three = 0;
    for (const Requirement& r : requirements) {
      const rq::Formula formula = rq::ParseRequirement(r.name, r.text);
      const double rho = rq::Robustness(formula, signals);
      const double cost = MedianSeconds(samples, quick ? 1 : 200, [&] { rq::Robustness(formula, signals); });
      if (r.counted) three += cost;
      std::printf("  %-36s %9.1f us   robustness %-8.4g  %s\n", r.name, 1e6 * cost, rho, r.text);
    }
    const double share = three / simulation;
    std::printf("three requirements (track, settle, recover): %.1f us = %.2f %% of the simulation "
                "(target: under %.0f %%): %s\n",
                1e6 * three, 100 * share, 100 * kTargetShare, share < kTargetShare ? "met" : "NOT met");
    std::printf("with the signals built from the rows: %.1f us = %.2f %%\n", 1e6 * (three + signals_cost),
                100 * (three + signals_cost) / simulation);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tra_bench_requirements: %s\n", e.what());
    return 1;
  }
}
