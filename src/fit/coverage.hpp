// The fit checked on synthetic data: for each of N truths drawn in a box,
// simulate, add white noise of a known level to the measured columns, fit
// at the defaults from a start 30 % off, and count how often the 95 %
// intervals hold the true values. If the intervals are right, each holds its
// true value with probability 0.95; the check PASSES when every parameter's
// interval holds its truth in at least 90 % of the repetitions.
//
// The set-up (fixed, so that the figure is reproducible): docs/model.md's Case 1
// with the PID (its droop under the mass makes J_m visible in phi) over
// `t_end` seconds, integrated by sim.method=dopri5 (a fifth of CVODE's time
// here, 3e-12 rad from the reference solution); fitted: mass.J_m in
// [0.8, 2.5], mass.mu_k+mass.mu_s in [0.02, 0.2] and mass.l_init in
// [-0.3, 0.1] m, the box the truths are drawn from; data every 10 ms: phi
// with sigma 0.002 rad and l_m with sigma 0.002 m, both given to the fit
// (fit.sigma.*); the sensor noise of the data's run is known (the same
// sensor.seed, as when it is replayed from sensor.noise_file).
// Repetition i draws, from NormalStream(kCoverageSeed + i) in this order: its
// truth (each parameter lower + u (upper - lower), u uniform), its start (each
// parameter truth (1 +- 0.3), the sign drawn, clamped into the box) and its
// data noise. Every fit runs at FitOptions' defaults unless `fit` says
// otherwise (`tra fit --coverage N --fit.starts=K` measures another budget).
//
// The default t_end = 1 s ends before the mass reaches the -l_max stop for
// most truths (t = 1.09 s for J_m = 1.25, mu = 0.08, l_init = -0.1): the
// residuals are then smooth in the parameters. Past the impact, the l_m
// samples near it are not differentiable in the parameters (the stop time
// moves across them), which the Gauss-Newton intervals do not know about
// and the profile does.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/options.hpp"
#include "fit/problem.hpp"

namespace tra::fit {

constexpr std::uint64_t kCoverageSeed = 20240601;
/// The share of repetitions whose interval must hold the truth, per parameter.
constexpr double kCoverageRequired = 0.9;
/// The start's offset from the truth, as a fraction of it.
constexpr double kCoverageStartOffset = 0.3;

struct CoverageSettings {
  long repetitions = 20;
  double t_end = 1.0;  ///< [s]
  int threads = 0;     ///< repetitions at a time (0 = one per hardware thread)
  FitOptions fit;      ///< how each repetition is fitted (its threads are ignored: one each)
};

struct CoverageParameter {
  std::string name;
  double lower = 0, upper = 0;  ///< the box of the truths and of the fit
  long covered = 0;  ///< repetitions whose 95 % interval holds the truth
  long flagged = 0;  ///< repetitions that found it not identifiable (covered or not)
  long no_interval = 0;  ///< repetitions that gave it no interval at all (not covered)
};

struct CoverageRepetition {
  std::vector<double> truth, start, fitted, lower95, upper95;
  std::vector<bool> identifiable;
  bool failed = false;  ///< the fit failed (nothing covered)
  double fit_wall_s = 0;
  long evaluations = 0;
};

struct CoverageResult {
  CoverageSettings settings;
  long failed = 0;                          ///< repetitions whose fit failed (not covered)
  std::vector<CoverageParameter> parameters;
  long all_covered = 0;                     ///< repetitions where every interval holds its truth
  std::vector<CoverageRepetition> repetitions;
  double wall_s = 0;

  /// Every parameter's interval held its truth in at least kCoverageRequired of the repetitions.
  bool Pass() const;
  /// The longest fit of a repetition [s].
  double LongestFit() const;
};

/// The truth of one repetition, one value per fitted parameter, drawn in the box.
std::vector<double> DrawTruth(long repetition);

/// The parameters of the synthetic run with the values `truth`.
Params SyntheticTruth(const CoverageSettings& settings, const std::vector<double>& truth);

/// The synthetic problem of one repetition: the data made from `truth_rows`
/// (the run with its true parameters) plus its noise, the start 30 % off.
Problem SyntheticProblem(const CoverageSettings& settings, long repetition, const std::vector<TrajectoryRow>& truth_rows);

/// Runs the repetitions (each fit single-threaded, `settings.threads` at a time).
/// @throws SimulationFailure if a true run fails.
CoverageResult RunCoverage(const CoverageSettings& settings);

/// coverage.json: the settings, the counts, the verdict, and per repetition its truth, start, fitted values,
/// intervals, its fit's wall time and evaluations.
nlohmann::ordered_json CoverageJson(const CoverageResult& result);

/// The terminal summary: per parameter how often its interval held the truth, the fits' times, the verdict.
void PrintCoverage(const CoverageResult& result, std::ostream& out);

}  // namespace tra::fit
