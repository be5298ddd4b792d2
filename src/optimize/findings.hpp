// The decisions the optimisation report states, as functions of the typed
// results (optimize/report_data.hpp): the answer to the paper's claim from
// the comparison of the fronts at equal effort, and the gain set to take per
// controller from the held-out Monte Carlo runs. The report's text says what
// these decide; it decides nothing itself.
#pragma once

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "optimize/heldout.hpp"
#include "optimize/report_data.hpp"

namespace tra::optimize {

/// An advantage at equal effort smaller than this share of the other's RMSE
/// [%] is not called one: the fronts' points are local optima of the sweep (a
/// change in the last digits of the simulation can send a local search to
/// another one), the noise seeds move each point too, and no engineer would
/// choose a control law for a few per cent of RMSE.
inline constexpr double kMaterialPct = 5;

/// The ratio PID RMSE / AISMC RMSE over the rows of the comparison at equal effort.
struct FrontComparison {
  double lo = HUGE_VAL, hi = -HUGE_VAL;   ///< least and largest ratio
  double e_pid_best = 0, e_smc_best = 0;  ///< the costs where they occur
  int pid_better = 0, smc_better = 0;     ///< rows where the ratio is < 1, > 1
  int close = 0;                          ///< rows where it is within 1 % of 1
  int n = 0;                              ///< rows compared
  double smc_adv() const { return 100 * (1 - 1 / hi); }  ///< the AISMC's largest advantage, % of the PID's RMSE
  double pid_adv() const { return 100 * (1 - lo); }      ///< the PID's largest advantage, % of the AISMC's RMSE
};

FrontComparison CompareFronts(const std::vector<EqualCostRow>& rows);

/// How the two fronts lie against each other at equal effort.
enum class FrontShape {
  kNoOverlap,    ///< no effort both cover
  kAismcAhead,   ///< the AISMC's RMSE is lower at every effort compared
  kPidAhead,     ///< the PID's at every effort
  kCrossing,     ///< each is ahead somewhere (or they tie)
};

/// The answer to "at equal effort, does the AISMC track better?".
enum class ClaimVerdict {
  kNone,         ///< no comparison (the fronts do not overlap)
  kYes,          ///< the AISMC ahead everywhere, by kMaterialPct or more somewhere
  kMostlyYes,    ///< crossing: the AISMC ahead by kMaterialPct or more somewhere, the PID never
  kNo,           ///< the PID ahead everywhere by kMaterialPct or more somewhere, or crossing with the PID's advantage the material one
  kNotMaterial,  ///< neither is ahead by kMaterialPct anywhere
  kDepends,      ///< crossing: each is ahead by kMaterialPct or more somewhere
};

struct ClaimDecision {
  FrontShape shape = FrontShape::kNoOverlap;
  ClaimVerdict verdict = ClaimVerdict::kNone;
  FrontComparison q;
  /// kAismcAhead / kPidAhead: the leader's advantage over the efforts compared,
  /// least and largest [% of the other's RMSE].
  double lead_lo = 0, lead_hi = 0;
};

/// The decision of the comparison at equal effort (kMaterialPct decides).
ClaimDecision DecideClaim(const std::vector<EqualCostRow>& rows);

/// The front's RMSE [deg] at cost `e` by linear interpolation over its
/// feasible non-dominated points; NaN outside their range.
double FrontRmseAt(const FrontDoc& front, double e);
/// The least-RMSE feasible non-dominated point of a front, or null.
const FrontPointDoc* LeastRmsePoint(const FrontDoc& front);
/// The least effort of a feasible point of the front with RMSE <= target [deg], or HUGE_VAL.
double CheapestWithin(const FrontDoc& front, double target);
/// The largest spread over the seeds of a front point, relative to its RMSE.
double LargestSeedSpread(const ParetoDoc& pareto);

/// One gain set's held-out figures for one controller.
struct GainSetRow {
  std::string set, controller;
  HeldOutControllerDoc m;
  std::map<std::string, double> gains;  ///< the gains the set ran with
};

/// The gain set to take for one controller.
struct GainPick {
  std::string controller;
  /// The baseline's row (the first folder, the paper's gains); null without a paired comparison.
  const GainSetRow* baseline = nullptr;
  /// The set taken: the qualifying set of least median RMSE, else the baseline;
  /// without a baseline, the set of least loss of control, then of least median RMSE. Null: no rows.
  const GainSetRow* taken = nullptr;
  const PairedComparison* paired = nullptr;  ///< taken against the baseline; null when taken is the baseline
  enum class Why {
    kRmse,           ///< its RMSE change has an interval that does not lie below zero
    kLossOfControl,  ///< not shown to lose control at most kLossMargin more often (non-inferiority bound)
    kChatter,        ///< its mean TV(u) is more than twice the baseline's
  };
  struct Refusal {
    const GainSetRow* row;
    const PairedComparison* paired;
    Why why;
  };
  std::vector<Refusal> refused;  ///< the sets not taken, in row order
};

/// The `tra optimize` result whose optimised gains are those `row` ran with
/// (every gain it optimised equal), or null: the margins of a gain set taken.
const OptimizeResultDoc* ResultOfGainSet(const GainSetRow& row,
                                         const std::vector<std::pair<std::string, OptimizeResultDoc>>& optimized);

/// "conditionally stable in case1 (stable only for actuator effectiveness above 0.167, lower gain margin
/// -15.6 dB), where the start is not; ..." for each scenario in which `result`'s optimised gains are
/// conditionally stable and its start's are not; empty when there is none.
std::string ConditionalStabilityWarning(const OptimizeResultDoc& result);

/// The relative change of the best J at twice the budget within which a design holds [%].
constexpr double kBudgetTolerancePct = 1.0;

/// A design against the same design searched with twice the evaluations (every stage's limit doubled).
struct BudgetCheck {
  const OptimizeResultDoc* doubled = nullptr;
  std::string dir;                ///< the doubled result's folder
  double change_pct = 0;          ///< its best J against this one's [%]
  std::string gain;               ///< the gain that moved most
  double gain_change_pct = 0;     ///< its change relative to this result's value [%] (to the doubled one's where that is 0)
  bool holds = false;             ///< |change_pct| <= kBudgetTolerancePct
};

/// The result among `optimized` that is `r`'s design with twice its budget, compared with `r`; none when
/// there is no such result.
std::optional<BudgetCheck> BudgetCheckOf(const OptimizeResultDoc& r,
                                         const std::vector<std::pair<std::string, OptimizeResultDoc>>& optimized);

/// Whether `r` is itself the doubled budget of another result among `optimized`.
bool IsDoubledBudget(const OptimizeResultDoc& r, const std::vector<std::pair<std::string, OptimizeResultDoc>>& optimized);

/// Why `set` does not qualify to replace `base` on a held-out set by the rule of PickGainSet, or nothing
/// when it qualifies.
std::optional<GainPick::Why> RuleFails(const GainSetRow& set, const GainSetRow& base, const PairedComparison& p);

/// The gains picked on the selection set, on the confirmation set (the same gain sets on other samples).
struct ConfirmedPick {
  const GainSetRow* row = nullptr;       ///< the pick's row on the confirmation set; null: none
  const GainSetRow* baseline = nullptr;  ///< the baseline's row there
  const PairedComparison* paired = nullptr;  ///< the pick against the baseline there; null when the pick is the baseline
  /// Why the pick does not meet the rule on the confirmation set (nothing: confirmed).
  std::optional<GainPick::Why> fails;
};

/// The confirmation of `pick` on a set's `rows` and `paired` comparison (which it points into).
ConfirmedPick ConfirmPick(const GainPick& pick, const std::vector<GainSetRow>& rows, const HeldOutComparison& paired);

/// The decision for `controller`: a set other than the baseline qualifies
/// when its paired RMSE difference has a 95 % interval below zero, it does not
/// lose control significantly more often and its mean TV(u) is at most twice
/// the baseline's. `paired` (null: none) and `rows` must outlive the pick, which points into them.
GainPick PickGainSet(const std::string& controller, const std::vector<GainSetRow>& rows,
                     const HeldOutComparison* paired);

}  // namespace tra::optimize
