// From the command line and the study file to a fitting problem: the
// parameters with their bounds and starts, the data file, the targets and
// their cases, the sigmas and the enumerated choices, every rule checked
// where the value entered (a broken one is a UsageError naming the file and
// line, or the option).
#pragma once

#include <string>
#include <vector>

#include "config/settings.hpp"
#include "fit/options.hpp"
#include "fit/problem.hpp"
#include "model/params.hpp"

namespace tra::fit {

/// Everything `tra fit` was given.
struct Setup {
  FitOptions options;
  Params study;            ///< the study file with the command line's model options
  std::string study_file;  ///< "" when none
  /// Model options given on the command line: applied on top of every case file.
  std::vector<std::pair<std::string, std::string>> model_overrides;
  std::vector<std::string> case_names;  ///< of fit.cases, in order ("study" without fit.cases)
  std::vector<Params> cases;            ///< their parameters
};

/// The option structs `tra fit` fills and the groups that fill them: the
/// model's options, the [fit] table and its open-ended families. The groups
/// point into the object, which therefore does not move.
class FitInputs {
 public:
  FitInputs();
  FitInputs(const FitInputs&) = delete;
  FitInputs& operator=(const FitInputs&) = delete;

  Params params;
  FitOptions options;
  FitFamilies families;

  /// Every group, for cli::ParseArgs and config::Settings::Load.
  const std::vector<config::Group*>& Groups() const { return groups_; }

 private:
  config::TableGroup<Params> model_;
  config::TableGroup<FitOptions> fit_;
  std::vector<config::Group*> groups_;
};

/// Builds the problem.
/// @param invocation the loaded command line (for the sources of the values).
/// @throws UsageError naming the option (and FILE:LINE when it came from the study file) and the rule.
Problem BuildProblem(const config::Settings& invocation, FitOptions options, const FitFamilies& families,
                     const Params& study, Setup* setup = nullptr);

/// A fit as given: what was set, where, and the problem it makes.
struct FitStudy {
  Setup setup;
  FitFamilies families;
  Problem problem;
};

/// The study of settings already loaded into `inputs` (Settings::Load with inputs.Groups()).
/// @throws UsageError naming the file and line, or the option, and the rule.
FitStudy BuildStudy(const config::Settings& loaded, const FitInputs& inputs);

/// A fit study file read as `tra fit FILE` reads it (without command-line options).
/// @throws UsageError naming the file and line, or the option, and the rule.
FitStudy LoadFitStudy(const std::string& path);

}  // namespace tra::fit
