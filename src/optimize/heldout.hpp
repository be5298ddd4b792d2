// Gain sets compared run by run on one held-out Monte Carlo set: each gain set
// is one `tra montecarlo` folder per case, on the same samples and noise as
// the baseline's folder of that case (same study, seed and sampling), so run i
// of a case is the same plant under every gain set; the first gain set is the
// baseline (the paper's gains). Per controller
// and gain set: the paired RMSE difference to the baseline with its 95 %
// bootstrap interval, and a non-inferiority bound on the difference in
// loss-of-control probability from the matched pairs, with the smallest
// difference the sample could detect. Paired differences cancel the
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
  /// Lost control: the runs.csv column lost_control (the project's sustained-departure rule) is 1, or the
  /// run did not complete; a runs.csv without that column: failed.
  bool lost = false;
  double tv_u = 0, effort = 0;  ///< NaN if the simulation did not complete
  /// The sample the run drew: its run index in its folder. Runs of one sample in several cases share
  /// it, so the bootstrap resamples a sample with all its cases (they share the plant).
  std::uint64_t sample = 0;
};

/// A controller's runs in run order, and the sample each run drew (the
/// uncertain inputs and the seed as written), to check that folders pair.
struct HeldOutRuns {
  std::vector<std::string> controllers;          ///< in the order of the file
  std::vector<std::vector<HeldOutRun>> runs;     ///< [controller][run]
  std::vector<std::string> samples;              ///< [run]: seed and inputs as one string
  std::vector<long> sample_lines;                ///< [run]: the line of runs.csv it was read from
  std::string path;                              ///< the runs.csv read
};

/// Reads DIR/runs.csv of a `tra montecarlo` study.
/// @throws UsageError "OPTION: PATH:LINE: ..." for a file that cannot be read or is malformed.
HeldOutRuns ReadHeldOutRuns(const std::string& dir, const std::string& option = "--heldout");

/// The non-inferiority margin on p(set) - p(base), the loss-of-control probabilities: 2 percentage points.
constexpr double kLossMargin = 0.02;

/// The difference in loss-of-control probability of two gain sets on matched runs.
struct LossOfControlBound {
  double diff = 0;        ///< (only_set - only_base) / n
  double upper = 0;       ///< the upper end of its one-sided 95 % interval (Agresti-Min adjusted Wald)
  double detectable = 0;  ///< the smallest difference a one-sided 5 % test detects with 80 % power at this n
  double margin = kLossMargin;
  bool non_inferior = false;  ///< upper < margin
};

/// The one-sided 95 % bound of p(set) - p(base) from n matched pairs of which
/// only_set lose control under set alone and only_base under base alone:
/// the Wald interval of the paired difference with 1/2 added to each cell of
/// the 2 x 2 table (Agresti and Min 2005), d' = (b' - c') / n', se =
/// sqrt(b' + c' - (b' - c')^2 / n') / n' with b' = b + 1/2, c' = c + 1/2,
/// n' = n + 2; upper = d' + 1.645 se. The detectable difference is
/// (1.645 + 0.842) sqrt(q / n) with q = (b + c + 1) / (n + 2), the discordant fraction.
/// @throws std::invalid_argument when only_set + only_base > n or n < 1.
LossOfControlBound LossOfControlNonInferiority(long only_set, long only_base, long n, double margin = kLossMargin);

/// The paired comparison of `set` with `base` for one controller.
struct PairedComparison {
  long pairs = 0;                  ///< runs completed under both
  double mean_diff = 0;            ///< mean of rmse(set) - rmse(base) over the pairs [deg]
  double lo = 0, hi = 0;           ///< its 95 % Poisson-bootstrap interval
  long better = 0, worse = 0;      ///< pairs with a lower (higher) RMSE under set
  long fail_only_set = 0;          ///< runs that lose control (HeldOutRun::lost) under set and not under base
  long fail_only_base = 0;         ///< runs that lose control under base and not under set
  long runs = 0;                   ///< the runs of both (the pairs of the loss-of-control comparison)
  LossOfControlBound loss;         ///< p(set) - p(base): its one-sided bound against kLossMargin
  /// The RMSE is lower under set: the 95 % interval lies below zero.
  bool rmse_improved() const { return std::isfinite(hi) && hi < 0; }
  /// Not shown to lose control at most kLossMargin more often than the baseline.
  bool loss_of_control_worse() const { return !loss.non_inferior; }
};

/// One gain set against the baseline, per controller: pooled over the cases, and per case.
struct SetComparison {
  std::string dir, title;  ///< dir: the gain set's folders, comma-separated
  std::map<std::string, PairedComparison> controllers;
  std::vector<std::map<std::string, PairedComparison>> cases;  ///< [case]: the same per case
};

/// Every gain set after the first against the first (the baseline), run by run.
struct HeldOutComparison {
  std::string baseline, baseline_title;  ///< empty when fewer than two gain sets were compared
  std::vector<SetComparison> sets;
  /// The comparison of gain set `title` for `controller`, or null (the baseline itself, or none).
  const PairedComparison* Of(const std::string& title, const std::string& controller) const;
};

/// pareto.json's heldout_paired ({"baseline", "baseline_title", "method", "sets": [...]}; {} when empty).
void to_json(nlohmann::json& j, const HeldOutComparison& c);

/// Compares `set` with `base`, run by run, for one controller (each run's bootstrap weight drawn by its
/// HeldOutRun::sample).
/// @throws std::invalid_argument if the two have different numbers of runs.
PairedComparison ComparePaired(const std::vector<HeldOutRun>& base, const std::vector<HeldOutRun>& set,
                               std::uint64_t seed, int replicates = 4000);

/// One gain set on a held-out set: its runs of each case, in the baseline's order of cases.
struct HeldOutGainSet {
  std::string title;                ///< the gain set (mc.title)
  std::vector<std::string> labels;  ///< its folders as the report names them, one per case
  std::vector<HeldOutRuns> cases;   ///< ReadHeldOutRuns of each folder
};

/// The runs of `controller` over every case of `set`, case after case; empty if a case lacks it.
std::vector<HeldOutRun> PooledRuns(const HeldOutGainSet& set, const std::string& controller);

/// Every gain set after the first against the first, per controller, pooled over the cases.
/// @param option the option that named the folders ("--heldout"), for messages.
/// @throws UsageError "OPTION: ..." if a gain set has other cases than the baseline, a folder's runs are not
///         the samples of the baseline's folder of its case (run, line and field named), or a controller is missing.
HeldOutComparison CompareHeldOut(const std::vector<HeldOutGainSet>& sets, const std::string& option);

}  // namespace tra::optimize
