#include "optimize/findings.hpp"

#include <algorithm>

#include "base/format.hpp"

namespace tra::optimize {

FrontComparison CompareFronts(const std::vector<EqualCostRow>& rows) {
  FrontComparison q;
  for (const auto& row : rows) {
    const double r = row.pid_rmse_deg / row.aismc_rmse_deg;
    if (r < q.lo) {
      q.lo = r;
      q.e_pid_best = row.cost;
    }
    if (r > q.hi) {
      q.hi = r;
      q.e_smc_best = row.cost;
    }
    q.pid_better += r < 1;
    q.smc_better += r > 1;
    q.close += std::fabs(r - 1) < 0.01;
    ++q.n;
  }
  return q;
}

ClaimDecision DecideClaim(const std::vector<EqualCostRow>& rows) {
  ClaimDecision d;
  if (rows.empty()) return d;
  const FrontComparison q = CompareFronts(rows);
  d.q = q;
  if (q.smc_better == q.n) {
    d.shape = FrontShape::kAismcAhead;
    d.lead_lo = 100 * (1 - 1 / q.lo);
    d.lead_hi = q.smc_adv();
    d.verdict = d.lead_hi >= kMaterialPct ? ClaimVerdict::kYes : ClaimVerdict::kNotMaterial;
  } else if (q.pid_better == q.n) {
    d.shape = FrontShape::kPidAhead;
    d.lead_lo = 100 * (1 - q.hi);
    d.lead_hi = q.pid_adv();
    d.verdict = d.lead_hi >= kMaterialPct ? ClaimVerdict::kNo : ClaimVerdict::kNotMaterial;
  } else {
    d.shape = FrontShape::kCrossing;
    const double smc = q.smc_adv(), pid = q.pid_adv();
    if (std::max(smc, pid) < kMaterialPct) d.verdict = ClaimVerdict::kNotMaterial;
    else if (pid >= kMaterialPct && smc < kMaterialPct) d.verdict = ClaimVerdict::kNo;
    else if (smc >= kMaterialPct && pid < kMaterialPct) d.verdict = ClaimVerdict::kMostlyYes;
    else d.verdict = ClaimVerdict::kDepends;
  }
  return d;
}

double FrontRmseAt(const FrontDoc& front, double e) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& p : front.points)
    if (p.feasible && !p.dominated) pts.emplace_back(p.effort, p.rmse_deg);
  std::sort(pts.begin(), pts.end());
  if (pts.empty() || e < pts.front().first || e > pts.back().first) return std::nan("");
  for (size_t i = 0; i + 1 < pts.size(); ++i)
    if (e >= pts[i].first && e <= pts[i + 1].first) {
      if (pts[i + 1].first == pts[i].first) return std::min(pts[i].second, pts[i + 1].second);
      const double t = (e - pts[i].first) / (pts[i + 1].first - pts[i].first);
      return pts[i].second + t * (pts[i + 1].second - pts[i].second);
    }
  return pts.back().second;
}

const FrontPointDoc* LeastRmsePoint(const FrontDoc& front) {
  const FrontPointDoc* best = nullptr;
  for (const auto& pt : front.points)
    if (pt.feasible && !pt.dominated && (!best || pt.rmse_deg < best->rmse_deg)) best = &pt;
  return best;
}

double CheapestWithin(const FrontDoc& front, double target) {
  double e = HUGE_VAL;
  for (const auto& pt : front.points)
    if (pt.feasible && pt.rmse_deg <= target) e = std::min(e, pt.effort);
  return e;
}

double LargestSeedSpread(const ParetoDoc& pareto) {
  double worst = 0;
  for (const auto& f : pareto.fronts)
    for (const auto& pt : f.points)
      if (std::isfinite(pt.seed_lo_deg) && pt.rmse_deg > 0)
        worst = std::max(worst, (pt.seed_hi_deg - pt.seed_lo_deg) / pt.rmse_deg);
  return worst;
}

const OptimizeResultDoc* ResultOfGainSet(const GainSetRow& row,
                                         const std::vector<std::pair<std::string, OptimizeResultDoc>>& optimized) {
  for (const auto& [dir, r] : optimized) {
    if (r.controller != row.controller || r.best_gains.empty()) continue;
    bool same = true;
    for (const auto& [name, value] : r.best_gains) {
      const auto it = row.gains.find(name);
      same = same && it != row.gains.end() && it->second == value;
    }
    if (same) return &r;
  }
  return nullptr;
}

std::string ConditionalStabilityWarning(const OptimizeResultDoc& result) {
  std::string text;
  for (size_t s = 0; s < result.best_margins.size() && s < result.start_margins.size(); ++s) {
    const MarginsDoc& b = result.best_margins[s];
    if (!b.conditionally_stable || result.start_margins[s].conditionally_stable || !b.effectiveness_lower) continue;
    text += std::string(text.empty() ? "" : "; ") + "conditionally stable in " + b.scenario +
            " (stable only for actuator effectiveness above " + Sig(*b.effectiveness_lower, 3) +
            (b.lower_gain_margin_db ? ", lower gain margin " + Sig(*b.lower_gain_margin_db, 3) + " dB" : "") +
            "), where the start is not";
  }
  return text;
}

std::optional<BudgetCheck> BudgetCheckOf(const OptimizeResultDoc& r,
                                         const std::vector<std::pair<std::string, OptimizeResultDoc>>& optimized) {
  for (const auto& [dir, d] : optimized) {
    if (d.design_key != r.design_key || d.plan.max_evals != 2 * r.plan.max_evals ||
        d.plan.polish_max_evals != 2 * r.plan.polish_max_evals || r.plan.max_evals <= 0)
      continue;
    BudgetCheck c;
    c.doubled = &d;
    c.dir = dir;
    c.change_pct = 100 * (d.best_J - r.best_J) / r.best_J;
    for (const auto& [name, value] : r.best_gains) {
      const auto it = d.best_gains.find(name);
      if (it == d.best_gains.end()) continue;
      const double scale = value != 0 ? std::fabs(value) : std::fabs(it->second);
      const double pct = scale > 0 ? 100 * (it->second - value) / scale : 0;
      if (c.gain.empty() || std::fabs(pct) > std::fabs(c.gain_change_pct)) {
        c.gain = name;
        c.gain_change_pct = pct;
      }
    }
    c.holds = std::fabs(c.change_pct) <= kBudgetTolerancePct;
    return c;
  }
  return std::nullopt;
}

bool IsDoubledBudget(const OptimizeResultDoc& r, const std::vector<std::pair<std::string, OptimizeResultDoc>>& optimized) {
  for (const auto& [dir, d] : optimized) {
    const auto c = BudgetCheckOf(d, optimized);
    if (c && c->doubled == &r) return true;
  }
  return false;
}

std::optional<GainPick::Why> RuleFails(const GainSetRow& set, const GainSetRow& base, const PairedComparison& p) {
  if (!p.rmse_improved()) return GainPick::Why::kRmse;
  if (p.loss_of_control_worse()) return GainPick::Why::kLossOfControl;
  if (!(set.m.tv_mean <= 2 * base.m.tv_mean)) return GainPick::Why::kChatter;
  return std::nullopt;
}

ConfirmedPick ConfirmPick(const GainPick& pick, const std::vector<GainSetRow>& rows, const HeldOutComparison& paired) {
  ConfirmedPick c;
  if (!pick.taken) return c;
  for (const auto& r : rows)
    if (r.controller == pick.controller) {
      if (r.set == pick.taken->set) c.row = &r;
      if (r.set == paired.baseline_title) c.baseline = &r;
    }
  if (!c.row || !c.baseline || c.row == c.baseline) return c;
  c.paired = paired.Of(pick.taken->set, pick.controller);
  if (c.paired) c.fails = RuleFails(*c.row, *c.baseline, *c.paired);
  return c;
}

GainPick PickGainSet(const std::string& controller, const std::vector<GainSetRow>& rows,
                     const HeldOutComparison* paired) {
  GainPick pick;
  pick.controller = controller;
  const std::string baseline = paired ? paired->baseline_title : std::string();
  for (const auto& r : rows)
    if (r.controller == controller && r.set == baseline) pick.baseline = &r;
  if (!pick.baseline) {  // no paired comparison: the least loss of control, then the least median RMSE
    for (const auto& r : rows)
      if (r.controller == controller &&
          (!pick.taken || r.m.fail_probability < pick.taken->m.fail_probability ||
           (r.m.fail_probability == pick.taken->m.fail_probability && r.m.rmse_p50 < pick.taken->m.rmse_p50)))
        pick.taken = &r;
    return pick;
  }
  const GainSetRow* base = pick.baseline;
  for (const auto& r : rows) {
    if (r.controller != controller || &r == base) continue;
    const PairedComparison* p = paired->Of(r.set, controller);
    if (!p) continue;
    if (const auto why = RuleFails(r, *base, *p)) pick.refused.push_back({&r, p, *why});
    else if (!pick.paired || r.m.rmse_p50 < pick.taken->m.rmse_p50) {
      pick.taken = &r;
      pick.paired = p;
    }
  }
  if (!pick.taken) pick.taken = base;
  return pick;
}

}  // namespace tra::optimize
