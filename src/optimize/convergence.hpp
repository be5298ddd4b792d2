// Whether an optimisation converged: NLopt's stop reason of each stage and how
// much the best J still fell over the stage's last evaluations. A stage that
// ran out of budget (MAXEVAL_REACHED, MAXTIME_REACHED) while its best J fell by
// more than kStillFallingThreshold over that window has not converged.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "optimize/driver.hpp"

namespace tra::optimize {

/// The relative fall of the best J over the window above which a stage stopped by its budget is still falling.
constexpr double kStillFallingThreshold = 1e-3;
/// The window: the last max(kWindowEvaluations, kWindowFraction x the stage's evaluations) evaluations.
constexpr long kWindowEvaluations = 50;
constexpr double kWindowFraction = 0.1;

/// What one stage did at its end.
struct StageConvergence {
  std::string phase, algorithm, stop_reason;
  long evaluations = 0;
  long window = 0;               ///< the evaluations the change is measured over (the stage's last ones)
  double relative_change = 0;    ///< (best J before the window - best J at the end) / |best J at the end|; inf: became feasible
  bool budget_exhausted = false; ///< stopped by max_evals or max_time
  bool still_falling = false;    ///< budget_exhausted and relative_change > kStillFallingThreshold
  bool decides = true;           ///< counts for the run's verdict (not a stage a final polish started after)
  /// "polish LN_BOBYQA stopped at MAXEVAL_REACHED with the best J still falling (2.3 % over its last 50
  /// evaluations, above 0.1 %)".
  std::string Text() const;
};

/// A run's verdict: converged unless a stage is still falling.
struct Convergence {
  bool converged = true;
  std::vector<StageConvergence> stages;
  /// "converged" or "NOT converged: polish LN_BOBYQA stopped at MAXEVAL_REACHED with the best J still falling
  /// (2.3 % over its last 50 evaluations, above 0.1 %)".
  std::string Text() const;
};

/// The window of a stage of n evaluations: max(50, 10 % of n), at most n - 1.
long ConvergenceWindow(long n);

/// One stage of `history`: [stage.first, stage.end). The best J before the
/// window is the best of history[from, end - window) (from = 0: the best so
/// far of the whole run, as for a polish that starts from the best of the
/// main stages; from = stage.first: the stage's own, as for a Pareto point
/// whose objective is its own).
StageConvergence AssessStage(const std::vector<Evaluation>& history, const StageResult& stage, long from);

/// Every stage of an optimisation (the best so far of the whole run). When the
/// last stage is a polish it alone decides (it starts from the best of the
/// stages before it); otherwise every stage does.
Convergence AssessRun(const std::vector<Evaluation>& history, const std::vector<StageResult>& stages);

/// The rule in words (result.json and pareto.json).
const char* ConvergenceRule();
nlohmann::json StageConvergenceJson(const StageConvergence& s);
/// result.json's "convergence": the rule, the threshold and each stage.
nlohmann::json ConvergenceJson(const Convergence& c);

}  // namespace tra::optimize
