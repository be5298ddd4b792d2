// The Markdown report of `tra pareto` (reports/optimisation/README.md): the
// gain set to take per controller from held-out Monte Carlo runs, the answer
// to the paper's claim at equal effort, the optimised gains of earlier `tra
// optimize` runs and the fronts. The document is written from the typed
// results (optimize/report_data.hpp), so every number in it is in those
// files; what it concludes is decided by optimize/findings.hpp.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "optimize/heldout_set.hpp"
#include "optimize/report_data.hpp"

namespace tra::optimize {

struct ReadmeInputs {
  std::string command;      ///< the tra pareto command line that wrote it
  std::string regenerate;   ///< the command that regenerates everything (may be empty)
  ParetoDoc pareto;         ///< pareto.json
  /// result.json of each `tra optimize` run to include, with the folder's path relative to the README.
  std::vector<std::pair<std::string, OptimizeResultDoc>> optimized;
  /// The selection set (--heldout): `tra montecarlo` runs of every gain set on which the gains are picked.
  std::optional<HeldOutSet> selection;
  /// The confirmation set (--confirm): the same gain sets and cases on other samples; the improvement of the
  /// gains picked is stated on it. None: the report says that the improvement is measured where it was chosen.
  std::optional<HeldOutSet> confirmation;
  bool figures = true;
  /// Per front of `pareto`, the evaluations answered from the checkpoint of an interrupted sweep (--resume).
  std::vector<long> answered;
};

std::string OptimisationReadme(const ReadmeInputs& in);

}  // namespace tra::optimize
