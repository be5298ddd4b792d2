// Gain sets compared run by run on one held-out Monte Carlo set: each folder
// is a `tra montecarlo` study of one gain set on the same samples and noise
// (same study, seed and sampling), so run i of every folder is the same
// plant; the first folder is the baseline (the paper's gains). Per controller
// and gain set: the paired RMSE difference to the baseline with its 95 %
// bootstrap interval, and the runs that lose control under one gain set but
// not the other with the exact McNemar test. Paired differences cancel the
// sample-to-sample spread that dominates the unpaired means (most of the RMSE
// variance is the plant, not the gains).
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tra::optimize {

/// One run of one controller in a runs.csv: its RMSE (NaN if the simulation
/// did not complete) and whether it failed (mc.fail_if or not completed).
struct HeldOutRun {
  double rmse_deg = 0;
  bool failed = false;
};

/// A controller's runs in run order, and the sample each run drew (the
/// uncertain inputs and the seed as written), to check that folders pair.
struct HeldOutRuns {
  std::vector<std::string> controllers;          ///< in the order of the file
  std::vector<std::vector<HeldOutRun>> runs;     ///< [controller][run]
  std::vector<std::string> samples;              ///< [run]: seed and inputs as one string
  std::vector<long> sample_lines;                ///< [run]: the line of runs.csv it was read from
};

/// Reads DIR/runs.csv of a `tra montecarlo` study.
/// @throws UsageError "--heldout: PATH:LINE: ..." for a file that cannot be read or is malformed.
HeldOutRuns ReadHeldOutRuns(const std::string& dir);

/// The paired comparison of `set` with `base` for one controller.
struct PairedComparison {
  long pairs = 0;                  ///< runs completed under both
  double mean_diff = 0;            ///< mean of rmse(set) - rmse(base) over the pairs [deg]
  double lo = 0, hi = 0;           ///< its 95 % Poisson-bootstrap interval
  long better = 0, worse = 0;      ///< pairs with a lower (higher) RMSE under set
  long fail_only_set = 0;          ///< runs that fail under set and not under base
  long fail_only_base = 0;         ///< runs that fail under base and not under set
  double mcnemar_p = 1;            ///< exact two-sided McNemar p-value of those two counts
  /// The RMSE is lower under set: the 95 % interval lies below zero.
  bool rmse_improved() const { return std::isfinite(hi) && hi < 0; }
  /// Control is lost significantly more often under set (McNemar at 5 %).
  bool loss_of_control_worse() const { return fail_only_set > fail_only_base && mcnemar_p < 0.05; }
};

/// One gain set against the baseline, per controller.
struct SetComparison {
  std::string dir, title;
  std::map<std::string, PairedComparison> controllers;
};

/// Every gain set after the first against the first (the baseline), run by run.
struct HeldOutComparison {
  std::string baseline, baseline_title;  ///< empty when fewer than two folders were compared
  std::vector<SetComparison> sets;
  /// The comparison of gain set `title` for `controller`, or null (the baseline itself, or none).
  const PairedComparison* Of(const std::string& title, const std::string& controller) const;
};

/// pareto.json's heldout_paired ({"baseline", "baseline_title", "method", "sets": [...]}; {} when empty).
void to_json(nlohmann::json& j, const HeldOutComparison& c);

/// Compares `set` with `base`, run by run, for one controller.
/// @throws std::invalid_argument if the two have different numbers of runs.
PairedComparison ComparePaired(const std::vector<HeldOutRun>& base, const std::vector<HeldOutRun>& set,
                               std::uint64_t seed, int replicates = 4000);

/// Exact two-sided McNemar test: P(a result at least as unbalanced as b
/// against c) under Binomial(b + c, 1/2); 1 when b + c = 0.
double McNemarExact(long b, long c);

/// Every folder after the first against the first, per controller.
/// @param titles the gain sets' names (the studies' mc.title), one per folder.
/// @throws UsageError "--heldout: ..." if a folder's runs are not the baseline's samples (run, line and
///         field named), or a controller is missing.
HeldOutComparison CompareHeldOut(const std::vector<std::string>& dirs, const std::vector<std::string>& labels,
                              const std::vector<std::string>& titles);

}  // namespace tra::optimize
