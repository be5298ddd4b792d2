// A held-out set of the optimisation report: gain sets, each simulated by
// `tra montecarlo` on the same samples in one folder per case. The folders of
// one gain set share its mc.title; the first title given is the baseline. Its
// rows are the gain sets' figures pooled over the cases, from runs.csv; its
// comparison is every gain set against the baseline, run by run within each
// case. A report picks gains on one such set (the selection set) and states
// their improvement on another (the confirmation set: other seeds, so other
// samples and noise, the same gain sets and cases).
#pragma once

#include <string>
#include <vector>

#include "optimize/findings.hpp"
#include "optimize/heldout.hpp"
#include "optimize/report_data.hpp"

namespace tra::optimize {

struct HeldOutFolder {
  std::string dir;  ///< relative to the report
  HeldOutSummaryDoc summary;
};

struct HeldOutSet {
  std::string option;                  ///< the option that named it ("--heldout", "--confirm")
  std::vector<HeldOutFolder> folders;  ///< as given
  std::vector<std::string> titles;     ///< the gain sets in order of first appearance; the first is the baseline
  std::vector<std::string> cases;      ///< the case of each of the baseline's folders (HeldOutSummaryDoc::case_label)
  long runs_per_case = 0;              ///< samples per folder
  long seed = 0;                       ///< mc.seed of the folders (one for all)
  std::vector<GainSetRow> rows;        ///< per gain set and controller (pid, aismc), pooled over the cases
  HeldOutComparison paired;            ///< every gain set against the first, pooled over the cases
};

/// Reads the `tra montecarlo` folders `dirs` (paths as given; the report names them relative to readme_dir).
/// @throws UsageError "OPTION: ..." for a folder that cannot be read, a gain set with a case twice or another
///         case than the baseline's, folders of different mc.seed, or folders that do not pair run by run.
HeldOutSet ReadHeldOutSet(const std::vector<std::string>& dirs, const std::string& readme_dir,
                          const std::string& option);

/// The figures of one controller's runs: RMSE mean, median and 95th percentile (type 7) and TV(u) and effort
/// means over the runs that completed; loss of control over all runs, with its Wilson 95 % interval.
HeldOutControllerDoc PooledFigures(const std::vector<HeldOutRun>& runs);

/// Checks that `confirmation` can confirm what `selection` chose: the same gain sets and cases, another mc.seed.
/// @throws UsageError "--confirm: ..." naming what differs.
void CheckConfirmation(const HeldOutSet& selection, const HeldOutSet& confirmation);

}  // namespace tra::optimize
