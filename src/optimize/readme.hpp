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

#include "optimize/heldout.hpp"
#include "optimize/report_data.hpp"

namespace tra::optimize {

struct ReadmeInputs {
  std::string command;      ///< the tra pareto command line that wrote it
  std::string regenerate;   ///< the command that regenerates everything (may be empty)
  ParetoDoc pareto;         ///< pareto.json
  /// result.json of each `tra optimize` run to include, with the folder's path relative to the README.
  std::vector<std::pair<std::string, OptimizeResultDoc>> optimized;
  /// summary.json of `tra montecarlo` runs of gain sets on one held-out set (title = the gain set), with the folder.
  std::vector<std::pair<std::string, HeldOutSummaryDoc>> heldout;
  /// CompareHeldOut of those folders: every gain set against the first, run by run (none without --heldout).
  std::optional<HeldOutComparison> heldout_paired;
  bool figures = true;
  /// Per front of `pareto`, the evaluations answered from the checkpoint of an interrupted sweep (--resume).
  std::vector<long> answered;
};

std::string OptimisationReadme(const ReadmeInputs& in);

}  // namespace tra::optimize
