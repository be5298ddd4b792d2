#include "optimize/convergence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "base/format.hpp"

namespace tra::optimize {

namespace {

// The best of history[from, to): Better's order (feasible first, then J).
long BestOf(const std::vector<Evaluation>& history, long from, long to) {
  long best = -1;
  for (long i = from; i < to; ++i)
    if (best < 0 || Better(history[static_cast<size_t>(i)], history[static_cast<size_t>(best)])) best = i;
  return best;
}

// How much `after` improves on `before`, relative: of J when both are
// feasible, of the violation when neither is; infinite when only after is.
double RelativeFall(const Evaluation& before, const Evaluation& after) {
  if (after.feasible != before.feasible) return after.feasible ? std::numeric_limits<double>::infinity() : 0.0;
  const double a = after.feasible ? after.J : after.MaxViolation();
  const double b = before.feasible ? before.J : before.MaxViolation();
  if (!std::isfinite(a)) return 0.0;
  if (!std::isfinite(b)) return std::numeric_limits<double>::infinity();
  return (b - a) / std::max(std::fabs(a), 1e-300);
}

std::string Percent(double fraction) {
  return std::isfinite(fraction) ? General(100 * fraction, 3) + " %" : std::string("from infeasible to feasible");
}

}  // namespace

long ConvergenceWindow(long n) {
  const long w = std::max(kWindowEvaluations, static_cast<long>(std::ceil(kWindowFraction * static_cast<double>(n))));
  return std::max(0L, std::min(w, n - 1));
}

StageConvergence AssessStage(const std::vector<Evaluation>& history, const StageResult& stage, long from) {
  StageConvergence c;
  c.phase = stage.phase;
  c.algorithm = stage.algorithm;
  c.stop_reason = stage.code_name;
  c.budget_exhausted = stage.code_name == "MAXEVAL_REACHED" || stage.code_name == "MAXTIME_REACHED";
  const long first = std::max(0L, stage.first), end = std::min<long>(stage.end, static_cast<long>(history.size()));
  c.evaluations = std::max(0L, end - first);
  c.window = ConvergenceWindow(c.evaluations);
  if (c.window <= 0) return c;
  const long before = BestOf(history, std::min(from, first), end - c.window);
  const long after = BestOf(history, std::min(from, first), end);
  if (before < 0 || after < 0) return c;
  c.relative_change = RelativeFall(history[static_cast<size_t>(before)], history[static_cast<size_t>(after)]);
  c.still_falling = c.budget_exhausted && c.relative_change > kStillFallingThreshold;
  return c;
}

Convergence AssessRun(const std::vector<Evaluation>& history, const std::vector<StageResult>& stages) {
  Convergence c;
  for (const auto& s : stages) c.stages.push_back(AssessStage(history, s, 0));
  // A final polish starts from the best of every stage before it: it alone decides.
  const auto polish = [](const std::string& phase) {
    return phase.size() >= 6 && phase.compare(phase.size() - 6, 6, "polish") == 0;
  };
  const size_t from = !c.stages.empty() && polish(c.stages.back().phase) ? c.stages.size() - 1 : 0;
  for (size_t k = 0; k < c.stages.size(); ++k) {
    c.stages[k].decides = k >= from;
    c.converged = c.converged && !(c.stages[k].decides && c.stages[k].still_falling);
  }
  return c;
}

std::string Convergence::Text() const {
  if (converged) return "converged";
  std::string text = "NOT converged:";
  bool first = true;
  for (const auto& s : stages)
    if (s.still_falling && s.decides) {
      text += std::string(first ? " " : "; ") + s.Text();
      first = false;
    }
  return text;
}

const char* ConvergenceRule() {
  return "a stage stopped by its budget (MAXEVAL_REACHED, MAXTIME_REACHED) has not converged when the best J fell by "
         "more than the threshold over its last window evaluations (max(50, 10 % of its evaluations)); a final "
         "polish alone decides, else every stage";
}

std::string StageConvergence::Text() const {
  return phase + " " + algorithm + " stopped at " + stop_reason + " with the best J still falling (" +
         Percent(relative_change) + " over its last " + std::to_string(window) + " evaluations, above " +
         Percent(kStillFallingThreshold) + ")";
}

nlohmann::json StageConvergenceJson(const StageConvergence& s) {
  return {{"phase", s.phase},
          {"algorithm", s.algorithm},
          {"stop_reason", s.stop_reason},
          {"evaluations", s.evaluations},
          {"window", s.window},
          {"relative_change",
           std::isfinite(s.relative_change) ? nlohmann::json(s.relative_change) : nlohmann::json("inf")},
          {"budget_exhausted", s.budget_exhausted},
          {"still_falling", s.still_falling},
          {"decides", s.decides}};
}

nlohmann::json ConvergenceJson(const Convergence& c) {
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : c.stages) stages.push_back(StageConvergenceJson(s));
  return {{"rule", ConvergenceRule()},
          {"threshold", kStillFallingThreshold},
          {"converged", c.converged},
          {"text", c.Text()},
          {"stages", stages}};
}

}  // namespace tra::optimize
