// From the command line and the study file to a Problem: the [optimize]
// options, the scenario files (each read on top of the defaults, then the
// command-line model options), the study's controller as the start.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/study.hpp"
#include "optimize/options.hpp"
#include "optimize/problem.hpp"

namespace tra::optimize {

/// `--section.key=value` / `--section.key value` model options in `args`, in order.
std::vector<std::pair<std::string, std::string>> ModelOverrides(const std::vector<std::string>& args);

/// Everything a study gives an optimisation.
struct Setup {
  OptimizeOptions options;
  Params study;            ///< the study: its [controller] is the start and the tuned controller's settings
  std::string study_file;  ///< empty when none was given
  std::vector<std::pair<std::string, std::string>> model_overrides;  ///< applied to every scenario
  std::vector<std::string> scenario_files;  ///< as resolved (paths that open)
};

/// Reads the options and resolves the scenario files.
/// @param default_scenarios used when optimize.scenarios is empty.
/// @throws UsageError naming the option.
Setup MakeSetup(const StudyArgs& study, const std::vector<std::string>& args,
                const std::vector<std::string>& default_scenarios);

/// Loads the scenarios of `setup` and builds the problem for `controller`
/// (default: the one the options select) with `params` (default: the options').
/// @param notes if given, receives a remark for each [controller] setting a
///        scenario file changes from the built-in default and that the tuned
///        controller (the study's) overrides.
/// @throws UsageError naming the option (a scenario that does not parse, a bad gain or bound).
Problem LoadProblem(const Setup& setup, std::optional<ControllerType> controller = std::nullopt,
                    std::optional<std::vector<std::string>> params = std::nullopt,
                    std::vector<std::string>* notes = nullptr);

}  // namespace tra::optimize
