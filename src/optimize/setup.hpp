// From the command line and the study file to a Problem: the [optimize]
// options, the scenario files (each read on top of the defaults, then the
// command-line model options), the study's controller as the start.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "config/settings.hpp"
#include "optimize/driver.hpp"
#include "optimize/objective.hpp"
#include "optimize/options.hpp"
#include "optimize/problem.hpp"

namespace tra::optimize {

/// Everything a study gives an optimisation.
struct Setup {
  OptimizeOptions options;
  Params study;            ///< the study: its [controller] is the start and the tuned controller's settings
  std::string study_file;  ///< empty when none was given
  std::vector<std::pair<std::string, std::string>> model_overrides;  ///< applied to every scenario
  std::vector<std::string> scenario_files;  ///< as resolved (paths that open)
  requirements::StudyRequirements requirements;  ///< the study's [requirements]
};

/// Checks the options and resolves the scenario files (relative ones from the
/// study file are already relative to its folder: config::Settings::Load).
/// @param invocation the loaded command line: its model options on the command line apply to every scenario.
/// @param default_scenarios used when optimize.scenarios is empty.
/// @throws UsageError naming the option.
Setup MakeSetup(const config::Settings& invocation, const OptimizeOptions& options, const Params& study,
                const std::vector<std::string>& default_scenarios);

/// Under mpirun (ranks > 1) every rank runs the same optimiser, so the stop
/// must not depend on time: optimize.max_time is refused.
/// @throws UsageError naming optimize.max_time.
void CheckRanks(const OptimizeOptions& options, int ranks);

/// The uncertain inputs of optimize.uncertain (its [uncertain] section, read
/// as tra montecarlo reads it), the sampler and optimize.fail_if.
/// @throws UsageError naming the option: a file that does not parse, no [uncertain] section, a bad clause.
std::shared_ptr<const RobustSet> LoadRobustSet(const OptimizeOptions& options);

/// Loads the scenarios of `setup` and builds the problem for `controller`
/// (default: the one the options select) with `params` (default: the options').
/// @param notes if given, receives a remark for each [controller] setting a
///        scenario file changes from the built-in default and that the tuned
///        controller (the study's) overrides.
/// @throws UsageError naming the option (a scenario that does not parse, a bad gain or bound).
Problem LoadProblem(const Setup& setup, std::optional<ControllerType> controller = std::nullopt,
                    std::optional<std::vector<std::string>> params = std::nullopt,
                    std::vector<std::string>* notes = nullptr);

/// An optimisation ready to run: the set-up, the problem, the objective and
/// the stages, every rule checked; `notes` are remarks for the user (a
/// scenario setting the study's [controller] replaces, a constraint that cannot bind).
struct Study {
  Setup setup;
  Problem problem;
  ObjectiveSpec spec;
  DriverPlan plan;
  std::vector<std::string> notes;
};

/// MakeSetup, LoadProblem, the objective and the stages; the requirements that optimize.max_violation.NAME
/// and optimize.min_robustness.NAME name (each must be one of `requirements`) become the problem's.
/// @throws UsageError naming the option and the rule (also: such a constraint with a gradient algorithm).
Study PrepareStudy(const config::Settings& invocation, const OptimizeOptions& options, const Params& study,
                   const std::vector<std::string>& default_scenarios,
                   const requirements::StudyRequirements& requirements = {});

}  // namespace tra::optimize
