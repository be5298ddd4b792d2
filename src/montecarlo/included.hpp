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
  std::string headline;                 ///< what the search showed, one sentence ("" if the summary has none)
};

/// What the report shows of DIR/worstcase/summary.json.
struct WorstcaseSummary {
  std::string study_hash;  ///< StudyHash of the study searched ("" if the summary has none)
  std::string metric;
  /// The requirement of a requirement search (worstcase.requirement: the least
  /// rho found, no metric's worst case), "" for a metric's search; such a summary is read no further.
  std::string requirement;
  double sigma_bound = kNaN;
  double wall_s = kNaN;
  long budget = 0;  ///< the most evaluations per controller its options allow (0 if the summary has none)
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
  /// The same Sobol study at twice its base samples, DIR/sobol/double (DIR/double
  /// when the study is its own Sobol study): read only with the study's hash
  /// and twice the base samples of the Sobol study reported.
  std::optional<StudySummary> sobol_double;
  /// The same search at a larger budget, DIR/worstcase/double: read only with
  /// the study's hash, the same metric and box, and a larger budget.
  std::optional<WorstcaseSummary> worstcase_double;
  /// Why DIR/sobol, DIR/worstcase or their double/ is there but not reported,
  /// one sentence each ("" when there is nothing to say): a folder of another
  /// study (its study_hash differs from the study's), one without a hash, one
  /// without its summary.json (a search or study that did not finish), a
  /// double/ not at twice the base samples or not at a larger budget.
  std::string sobol_refused, worstcase_refused, sobol_double_refused, worstcase_double_refused;
};

/// The included folders of study folder `dir` whose own summary is `own`:
/// each read only when its summary.json carries own.study_hash, so that a
/// folder of another study is not reported as if it belonged to this one.
/// @throws UsageError naming the file that cannot be read (damaged JSON, a key missing).
IncludedStudies ReadIncludedStudies(const std::string& dir, const StudySummary& own);

}  // namespace tra::montecarlo
