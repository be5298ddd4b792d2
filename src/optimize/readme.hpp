// The Markdown report of `tra pareto` (reports/optimisation/README.md):
// the settings, the optimised gains of earlier `tra optimize` runs, the
// fronts, and the comparison of the controllers at equal effort. Built from
// the JSON the commands write, so every number in it is in those files.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tra::optimize {

struct ReadmeInputs {
  std::string command;      ///< the tra pareto command line that wrote it
  std::string regenerate;   ///< the command that regenerates everything (may be empty)
  nlohmann::json pareto;    ///< pareto.json
  /// result.json of each `tra optimize` run to include, with the folder's path relative to the README.
  std::vector<std::pair<std::string, nlohmann::json>> optimized;
  /// summary.json of `tra montecarlo` runs of gain sets on one held-out set (title = the gain set), with the folder.
  std::vector<std::pair<std::string, nlohmann::json>> heldout;
  /// CompareHeldOut of those folders: every gain set against the first, run by run (null without --heldout).
  nlohmann::json heldout_paired;
  bool figures = true;
};

std::string OptimisationReadme(const ReadmeInputs& in);

}  // namespace tra::optimize
