// An optimisation problem: the gains varied with their bounds and start, and
// the scenario set (scenarios x seeds) each candidate is simulated on.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "model/noise.hpp"
#include "model/params.hpp"
#include "optimize/gains.hpp"
#include "optimize/options.hpp"

namespace tra::optimize {

/// One scenario: a study file's plant, mass, reference, sensor and
/// integrator, with the tuned controller's settings.
struct Scenario {
  std::string name;     ///< the file's stem, made unique within the set
  std::string file;     ///< as given in optimize.scenarios
  Params params;        ///< the file, the command-line model options, then the study's [controller]
  /// The replayed sensor.noise_file of a sampled scenario, read once; null when none.
  std::shared_ptr<const std::vector<NoiseSample>> noise;
};

/// What is optimised over what.
struct Problem {
  ControllerType controller = ControllerType::kAismc;
  std::vector<const GainSpec*> gains;  ///< the variables, in this order
  std::vector<double> lower, upper;    ///< bounds, per gain
  std::vector<double> start;           ///< the study's gains
  std::vector<Scenario> scenarios;
  long seeds = 1;                      ///< K per scenario

  long samples() const { return static_cast<long>(scenarios.size()) * seeds; }
  long ScenarioOf(long sample) const { return sample / seeds; }
  /// The noise seed of `sample`: the scenario's sensor.seed + (sample mod K).
  std::uint64_t SeedOf(long sample) const;
  /// The parameters of one simulation: scenario, seed and gains x.
  Params SampleParams(long sample, const std::vector<double>& x) const;
  /// The names of the gains, in order.
  std::vector<std::string> GainNameList() const;
};

/// Builds the problem from the options and the study (whose [controller] is
/// the start and the tuned controller's settings); `scenarios` hold the
/// scenario files' parameters (their [controller] is replaced here).
/// @throws std::invalid_argument naming the option: unknown or inactive gain,
///         lower > upper, a bound outside the gain's valid domain, the start
///         outside the bounds, a scenario that does not validate.
Problem BuildProblem(const OptimizeOptions& options, const Params& study, std::vector<Scenario> scenarios);

/// The controller `options` selects: optimize.controller, else the study's.
ControllerType SelectedController(const OptimizeOptions& options, const Params& study);

}  // namespace tra::optimize
