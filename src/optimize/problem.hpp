// An optimisation problem: the gains varied with their bounds and start, and
// the scenario set (scenarios x seeds) each candidate is simulated on.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/study_requirements.hpp"
#include "model/noise.hpp"
#include "montecarlo/sampler.hpp"
#include "montecarlo/study.hpp"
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

/// The uncertain inputs of a robust objective (optimize.uncertain): what is
/// sampled, how, and what counts as a failed sample.
struct RobustSet {
  std::string file;                                  ///< the study file of the [uncertain] section
  std::vector<montecarlo::UncertainInput> inputs;
  montecarlo::Sampling sampling = montecarlo::Sampling::kSobol;
  std::uint64_t seed = 1;                            ///< optimize.uncertain_seed
  std::vector<montecarlo::Requirement> fail_if;      ///< optimize.fail_if (empty: only a failed simulation fails)
};

/// What is optimised over what.
struct Problem {
  ControllerType controller = ControllerType::kAismc;
  std::vector<const GainSpec*> gains;  ///< the variables, in this order
  std::vector<double> lower, upper;    ///< bounds, per gain
  std::vector<double> start;           ///< the study's gains
  std::vector<Scenario> scenarios;
  long seeds = 1;                      ///< K per scenario
  std::uint64_t seed_offset = 0;       ///< added to every seed: 0 for training, > 0 for a held-out set

  /// The robust objective's uncertain inputs; null: nominal scenarios.
  std::shared_ptr<const RobustSet> robust;
  long draws = 1;                      ///< M uncertain samples per scenario (1 when nominal)
  long draw_offset = 0;                ///< the first sampler index: 0 for training, > 0 for a held-out set
  /// The study's requirements that optimize.max_violation / min_robustness name, in the study's order: every
  /// sample's run gives their robustness (SampleOutcome::robustness); empty: none is computed.
  requirements::StudyRequirements requirements;

  /// Samples are scenario-major, then draw, then seed.
  long PerScenario() const { return draws * seeds; }
  long samples() const { return static_cast<long>(scenarios.size()) * PerScenario(); }
  long ScenarioOf(long sample) const { return sample / PerScenario(); }
  /// The sampler index of the uncertain inputs of `sample`: draw_offset + its draw.
  long DrawOf(long sample) const { return draw_offset + (sample % PerScenario()) / seeds; }
  /// The noise seed of `sample`: the scenario's sensor.seed + seed_offset + (sample mod K).
  std::uint64_t SeedOf(long sample) const;
  /// The parameters of one nominal simulation: scenario, seed and gains x
  /// (with uncertain inputs: the scenario's nominal values, not the sample's).
  Params SampleParams(long sample, const std::vector<double>& x) const;
  /// The names of the gains, in order.
  std::vector<std::string> GainNameList() const;
};

/// Which bound of its box a gain lies at.
enum class BoundSide { kNone, kLower, kUpper };
/// "", "lower", "upper".
std::string BoundSideName(BoundSide side);

/// The bound x lies within tol * (upper - lower) of (the lower one first; a
/// zero-width range counts as at its lower bound), or kNone.
BoundSide AtBound(double x, double lower, double upper, double tol);

/// The tolerance (fraction of the range) of a gain ON its bound ("at upper
/// bound"), as against near it (within optimize.bound_tol: "near upper bound").
inline constexpr double kOnBoundTol = 1e-9;

/// AtBound of each gain.
std::vector<BoundSide> AtBounds(const std::vector<double>& lower, const std::vector<double>& upper,
                                const std::vector<double>& x, double tol);

/// True when gain `i` of the problem may take `value` (the scenarios' Params::Validate accepts it).
bool IsValidGainValue(const Problem& problem, size_t i, double value);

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
