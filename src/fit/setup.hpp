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

/// Builds the problem.
/// @param invocation the loaded command line (for the sources of the values).
/// @throws UsageError naming the option (and FILE:LINE when it came from the study file) and the rule.
Problem BuildProblem(const config::Settings& invocation, FitOptions options, FitFamilies& families,
                     const Params& study, Setup* setup = nullptr);

/// A fit study file read as `tra fit FILE` reads it (without command-line options).
struct FitStudy {
  Setup setup;
  FitFamilies families;
  Problem problem;
};

/// @throws UsageError naming the file and line, or the option, and the rule.
FitStudy LoadFitStudy(const std::string& path);

}  // namespace tra::fit
