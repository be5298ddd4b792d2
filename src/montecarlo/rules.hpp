// The decisions a Monte Carlo report states in words, as functions of the
// typed results: which input matters most, which controller loses control
// more often, whether the paper's effort claim holds, whether the nominal
// plant meets a requirement, how much control authority a sample has.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "model/params.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/sobol.hpp"
#include "montecarlo/study.hpp"
#include "montecarlo/summary.hpp"

namespace tra::montecarlo {

/// The index of the input named `option` in the study, or -1.
int InputIndex(const Study& study, const std::string& option);

/// The input with the largest |Spearman rho| with `metric` for one
/// controller (inputs without a finite rho skipped; the first on ties), or -1.
int StrongestInput(const Study& study, const ControllerSummary& controller, int metric);

/// Whether the other controller of the pair loses control alone on more
/// samples than the baseline loses it alone (the samples where both or
/// neither lose it say nothing about which is worse).
bool OtherLosesControlMoreOften(const PairSummary& pair);

/// Whether the paired samples contradict the claim that the other controller
/// tracks with less control effort: it uses less effort than the baseline in
/// fewer than half of the samples.
bool LessEffortClaimContradicted(const PairSummary& pair);

/// Whether the nominal run fails requirement `r`: it did not complete, or
/// its value of the metric violates the clause.
bool NominalFails(const Outcome& nominal, const Requirement& r);

/// One input in the ranking of a metric's Sobol indices.
struct RankedInput {
  std::string input;
  double value = kNaN;
  Interval ci95;
  /// The ranks it can take (RankRanges in sobol.hpp: ordered only where the
  /// intervals separate); {0, 0} without a finite interval.
  RankRange rank;
  /// Whether its interval lies wholly above the next input's, so that the
  /// order of the two is resolved (false for the last one).
  bool above_next = false;
  /// The base samples at which its interval and the next input's would
  /// separate if their widths shrink as 1/sqrt(N) (SeparatingSamples; at most
  /// the samples used when above_next; +inf when no N would; NaN for the last one).
  double separating_n = kNaN;
};

/// The inputs by `values` (file order), largest first (non-finite ones last,
/// file order on ties), with their intervals `ci95` estimated from `n` base samples.
std::vector<RankedInput> RankByInterval(const NamedValues& values,
                                        const std::vector<std::pair<std::string, Interval>>& ci95, double n);
/// RankByInterval of the total indices.
std::vector<RankedInput> RankByTotalIndex(const SobolMetricSummary& indices);
/// RankByInterval of the first-order indices (Saltelli 2010's estimator).
std::vector<RankedInput> RankByFirstOrder(const SobolMetricSummary& indices);

/// How a ranking at N compares with the ranking of the same study at 2N.
struct RankingChange {
  /// False when an order resolved at N (the two intervals separate) is the
  /// other way round by the estimates at 2N: the ranking moved.
  bool holds = true;
  /// (upper, lower) at N of the pairs resolved at N whose estimates swap at 2N.
  std::vector<std::pair<std::string, std::string>> reversed;
  /// (upper, lower) at 2N of the pairs not resolved at N that are at 2N.
  std::vector<std::pair<std::string, std::string>> resolved;
};
/// Compares every pair of inputs with finite intervals in both rankings.
RankingChange CompareRankings(const std::vector<RankedInput>& at_n, const std::vector<RankedInput>& at_2n);

/// A first-order index whose two estimates call for a remark: one of them
/// has an interval wholly below 0 (an index cannot be negative), or their
/// intervals do not overlap (the estimators disagree beyond their intervals).
struct FirstOrderRemark {
  std::string input;
  double saltelli = kNaN, jansen = kNaN;
  Interval saltelli_ci95, jansen_ci95;
  bool negative = false, disagree = false;
};
/// The remarks on the first-order indices of one metric, in file order (none
/// when the summary has no Jansen estimates).
std::vector<FirstOrderRemark> FirstOrderRemarks(const SobolMetricSummary& indices);

/// The largest value found by the worst-case search at its budget and at the
/// larger budget: how far it moved, and whether it holds.
struct WorstChange {
  double moved = kNaN;      ///< at the larger budget less at the budget (metric unit)
  double moved_pct = kNaN;  ///< moved / |at the budget| in %
  bool holds = false;       ///< |moved_pct| <= kWorstHoldsPct
};
inline constexpr double kWorstHoldsPct = 1.0;  ///< the 1 % within which the polishes are said to agree
WorstChange CompareWorst(double worst, double worst_at_larger_budget);

/// The control-authority ratio R = l_max m g / (J_m l u_max): the largest
/// disturbance (the mass at a stop, phi = 0) over the largest control
/// acceleration. Above 1 no controller can hold phi near 0 with the mass at
/// the wing tip.
double AuthorityRatio(const Params& p);

/// The edges of the report's bins of R and their number.
inline constexpr double kAuthorityEdges[] = {0.8, 1.0, 1.2};
inline constexpr std::size_t kAuthorityBins = 4;

/// The bin of R: 0 below 0.8, 1 in [0.8, 1), 2 in [1, 1.2), 3 from 1.2 on.
std::size_t AuthorityBin(double ratio);

/// "R < 0.8", "0.8 <= R < 1", ..., "R >= 1.2".
std::string AuthorityBinLabel(std::size_t bin);

}  // namespace tra::montecarlo
