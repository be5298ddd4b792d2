// The folders a study's report includes besides its own results: the Sobol
// study in DIR/sobol (the same study with mc.sensitivity=sobol) and the worst
// case of `tra worstcase` in DIR/worstcase, read as types.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "montecarlo/summary.hpp"

namespace tra::montecarlo {

/// One controller of a worst-case summary.json.
struct WorstcaseController {
  std::string name;
  double nominal = kNaN, worst = kNaN;  ///< the metric at the nominal inputs and at the worst found
  NamedValues inputs;                   ///< the worst inputs found
  long evaluations = 0;
  std::optional<Extreme> worst_sample;  ///< the worst Monte Carlo sample compared
};

/// What the report shows of DIR/worstcase/summary.json.
struct WorstcaseSummary {
  std::string metric;
  double sigma_bound = kNaN;
  double wall_s = kNaN;
  std::vector<WorstcaseController> controllers;
  /// The controller named `name`, or nullptr.
  const WorstcaseController* find(const std::string& name) const;
};

/// Reads a worst-case summary.json through InputFile.
/// @throws UsageError naming PATH and what is wrong.
WorstcaseSummary ReadWorstcaseSummary(const std::string& path);

/// The folders a report includes.
struct IncludedStudies {
  /// The summary that holds the Sobol indices: the study's own
  /// (mc.sensitivity=sobol), or DIR/sobol's; none without either.
  std::optional<StudySummary> sobol;
  bool sobol_is_own = false;
  std::optional<WorstcaseSummary> worstcase;  ///< DIR/worstcase's, if there
};

/// The included folders of study folder `dir` whose own summary is `own`.
/// @throws UsageError naming the file that cannot be read.
IncludedStudies ReadIncludedStudies(const std::string& dir, const StudySummary& own);

}  // namespace tra::montecarlo
