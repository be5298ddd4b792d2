// The fit checked on synthetic data: simulate with known parameters, add
// white noise of a known level to the measured columns, fit from a perturbed
// start, and count how often the 95 % intervals hold the true values. If the
// intervals are right, each holds its true value with probability 0.95.
//
// The set-up (fixed, so that the figure is reproducible): docs/model.md's Case 1
// with the PID (its droop under the mass makes J_m visible in phi) over
// `t_end` seconds, integrated by sim.method=dopri5 (a fifth of CVODE's time
// here, 3e-12 rad from the reference solution); fitted: mass.J_m (true
// 1.25), mass.mu_k+mass.mu_s (0.08) and mass.l_init (-0.1 m); data every
// 10 ms: phi with sigma 0.002 rad and l_m with sigma 0.002 m, both given to
// the fit (fit.sigma.*); the sensor noise of the data's run is known (the
// same sensor.seed, as when it is replayed from sensor.noise_file).
// Repetition i draws its data noise and its start (each parameter the truth
// times 1 + 0.2 (2u - 1), u uniform) from NormalStream(kCoverageSeed + i).
//
// The default t_end = 1 s ends before the mass reaches the -l_max stop
// (t = 1.09 s): the residuals are then smooth in the parameters, as the
// Gauss-Newton intervals assume. Past the impact, the l_m samples near it are
// not differentiable in the parameters (the stop time moves across them),
// which the intervals do not know about.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/problem.hpp"

namespace tra::fit {

constexpr std::uint64_t kCoverageSeed = 20240601;

struct CoverageSettings {
  long repetitions = 50;
  double t_end = 1.0;  ///< [s]
  int threads = 0;     ///< repetitions at a time (0 = one per hardware thread)
};

struct CoverageParameter {
  std::string name;
  double truth = 0;
  long covered = 0;  ///< repetitions whose 95 % interval holds the truth
  long flagged = 0;  ///< repetitions that reported it not identifiable (not covered)
};

struct CoverageResult {
  CoverageSettings settings;
  long failed = 0;                          ///< repetitions whose fit failed (not covered)
  std::vector<CoverageParameter> parameters;
  long all_covered = 0;                     ///< repetitions where every interval holds its truth
  std::vector<double> fit_wall_s;           ///< per repetition: the fit and its analysis [s]
  std::vector<long> evaluations;            ///< per repetition
  double wall_s = 0;
};

/// The synthetic problem of one repetition: the data made from `truth_rows`
/// (the run with the true parameters) plus its noise, the start perturbed.
Problem SyntheticProblem(const CoverageSettings& settings, long repetition, const std::vector<TrajectoryRow>& truth_rows);

/// The parameters of the synthetic run with the true values.
Params SyntheticTruth(const CoverageSettings& settings);

/// Runs the repetitions (each fit single-threaded, `settings.threads` at a time).
/// @throws SimulationFailure if the true run fails.
CoverageResult RunCoverage(const CoverageSettings& settings);

/// coverage.json: the settings, the counts, and per repetition its fit's wall time and evaluations.
nlohmann::ordered_json CoverageJson(const CoverageResult& result);

/// The terminal summary: per parameter how often its interval held the truth, and the fits' times.
void PrintCoverage(const CoverageResult& result, std::ostream& out);

}  // namespace tra::fit
