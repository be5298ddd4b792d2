#include "optimize/readme.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/format.hpp"
#include "base/text.hpp"
#include "model/params.hpp"
#include "optimize/convergence.hpp"
#include "optimize/findings.hpp"
#include "optimize/pareto.hpp"
#include "optimize/problem.hpp"

namespace tra::optimize {
namespace {

// Four significant digits, in exponent form for magnitudes below 1e-3 (where
// fixed notation would need many zeros): a notation of this report's own.
std::string Num(double v) { return v != 0 && std::fabs(v) < 1e-3 ? General(v, 3, "n/a") : Sig(v, 4); }

std::string Label(const std::string& controller) { return controller == "pid" ? "PID" : "AISMC"; }

// A change in percent with its sign and unit; "n/a" (without the unit) when it is not finite.
std::string Pct(double change) {
  if (!std::isfinite(change)) return "n/a";
  return (change > 0 ? "+" : "") + Fixed(change, 1) + " %";
}

std::string GainsText(const std::map<std::string, double>& gains) {
  std::string out;
  for (const auto& [name, value] : gains) out += (out.empty() ? "" : ", ") + name + " = " + Num(value);
  return out;
}

// "kP at its upper bound 2000, ..." for the gains of `gains` on a bound of `bounds` (kOnBoundTol); empty if none.
std::string OnBoundsText(const std::map<std::string, double>& gains, const std::map<std::string, BoundsDoc>& bounds) {
  std::string out;
  for (const auto& [name, v] : gains) {
    const auto b = bounds.find(name);
    if (b == bounds.end()) continue;
    const BoundSide side = AtBound(v, b->second.lower, b->second.upper, kOnBoundTol);
    if (side == BoundSide::kNone) continue;
    out += (out.empty() ? "" : ", ") + name + " at its " + BoundSideName(side) + " bound " +
           Num(side == BoundSide::kUpper ? b->second.upper : b->second.lower);
  }
  return out;
}

std::string StatisticText(const OptimizeResultDoc::Objective& o) {
  if (o.statistic == "mean") return "the mean over scenarios × seeds";
  if (o.statistic == "worst") return "the worst over scenarios × seeds";
  if (o.statistic == "quantile") return "a quantile over scenarios × seeds";
  return "mean + " + Sig(o.std_k, 3) + "·std over scenarios × seeds";
}

// The headline of an optimisation: J's change, and beside it whether the optimum chatters.
void Headline(std::ostringstream& md, const OptimizeResultDoc& r) {
  const double J0 = r.start_J, J1 = r.best_J;
  md << "**J " << Sig(J0, 4) << " → " << Sig(J1, 5) << " (" << Pct(100 * (J1 - J0) / J0) << "), "
     << (r.best_feasible ? "feasible" : "no feasible point") << ".**";
  if (r.chattering && r.chattering->warning)
    md << " **Warning: the optimum chatters**: its mean TV of u is " << Sig(r.chattering->tv_u_ratio, 3)
       << " times the start's (above optimize.chatter_ratio = " << Sig(r.chattering->limit, 3)
       << "); do not fly these gains without a TV weight or limit.";
  md << "\n\n";
  if (r.global) {
    const auto& g = *r.global;
    md << "**Global phase**: " << g.starts << " local searches (the paper's gains and a scrambled Sobol "
       << "set in the box) reached " << g.distinct_optima << " distinct local optima, J from "
       << Sig(g.J_best_optimum, 4) << " to " << Sig(g.J_worst_optimum, 4) << " (feasible ones); the best was polished.\n\n";
  }
  if (!r.validation) return;
  const auto& v = *r.validation;
  md << "**Held-out check** (" << v.samples << " simulations per gain set on noise seeds the search "
     << "never saw): J " << Sig(v.J_start, 4) << " → " << Sig(v.J_best, 4) << " (training " << Sig(v.train_J_start, 4)
     << " → " << Sig(v.train_J_best, 4) << "); the paired change per run is " << Sig(v.mean_cost_difference, 3)
     << " with 95 % interval [" << Sig(v.ci_low, 3) << ", " << Sig(v.ci_high, 3)
     << "]: " << (v.validated ? "**validated**." : "**not validated**.") << "\n\n";
}

// The optimised cell of a gain: its value, and its flag when at (or near) a bound.
std::string OptimisedCell(const OptimizeResultDoc& r, const std::string& name) {
  const std::string value = Num(r.best_gains.at(name));
  const std::string& flag = r.bounds.at(name).best_flag;
  return flag.empty() ? value : value + " (**" + flag + "**)";
}

// A margin of the table: "n/a" without a linearisation, "unstable", "∞" when unbounded.
std::string MarginCell(const MarginsDoc& m, const std::optional<double>& v) {
  if (!m.linearised) return "n/a";
  if (!m.stable) return "unstable";
  return v ? Sig(*v, 3) : std::string("∞");
}

// The lower gain margin: "none" when the loop has none (stable down to zero gain).
std::string LowerMarginCell(const MarginsDoc& m) {
  if (!m.linearised) return "n/a";
  if (!m.stable) return "unstable";
  return m.lower_gain_margin_db ? Sig(*m.lower_gain_margin_db, 3) : std::string("none");
}

// The stable effectiveness range, "(0.167, ∞)"; "(0, ∞)" for a loop stable down to zero.
std::string EffectivenessCell(const MarginsDoc& m) {
  if (!m.linearised) return "n/a";
  if (!m.stable || !m.effectiveness_lower) return "unstable";
  return "(" + Sig(*m.effectiveness_lower, 3) + ", " +
         (m.effectiveness_upper ? Sig(*m.effectiveness_upper, 3) : std::string("∞")) + ")";
}

// A probability difference in percentage points: "+0.39 points".
std::string Pp(double d) { return (d > 0 ? "+" : "") + Sig(100 * d, 2) + " points"; }

// "loss-of-control change +0.2 points, 95 % upper bound +0.8 (margin 2, detectable 0.5)".
std::string LossBoundText(const PairedComparison& p) {
  return "loss-of-control change " + Pp(p.loss.diff) + ", one-sided 95 % upper bound " + Pp(p.loss.upper) +
         " (margin " + Pp(p.loss.margin) + ", detectable at 80 % power " + Pp(p.loss.detectable) + ")";
}

// The start's and the best gains' stability margins per scenario (result.json: margins).
void MarginsTable(const OptimizeResultDoc& r, std::ostringstream& md) {
  if (r.best_margins.empty()) return;
  std::vector<std::vector<std::string>> rows;
  std::string unlinearised;
  for (size_t s = 0; s < r.best_margins.size() && s < r.start_margins.size(); ++s) {
    const MarginsDoc &a = r.start_margins[s], &b = r.best_margins[s];
    rows.push_back({b.scenario, MarginCell(a, a.gain_margin_db) + " → " + MarginCell(b, b.gain_margin_db),
                    LowerMarginCell(a) + " → " + LowerMarginCell(b), EffectivenessCell(a) + " → " + EffectivenessCell(b),
                    MarginCell(a, a.phase_margin_deg) + " → " + MarginCell(b, b.phase_margin_deg),
                    MarginCell(a, a.delay_margin_s) + " → " + MarginCell(b, b.delay_margin_s),
                    MarginCell(a, a.peak_sensitivity) + " → " + MarginCell(b, b.peak_sensitivity)});
    for (const MarginsDoc* m : {&a, &b})
      if (!m->linearised) unlinearised += " " + b.scenario + ": " + m->reason + ".";
  }
  md << "Stability margins of the loop linearised at each scenario's operating point (the end of its run, as `tra "
        "linearize DIR/best_<scenario>.ini` finds them), start → optimised:\n\n"
     << MarkdownTable({"scenario", "gain margin [dB]", "lower gain margin [dB]", "stable for effectiveness in",
                       "phase margin [deg]", "delay margin [s]", "peak sensitivity Ms"},
                      "lrrrrrr", rows)
     << "\n";
  for (size_t s = 0; s < r.best_margins.size() && s < r.start_margins.size(); ++s)
    if (r.best_margins[s].conditionally_stable && !r.start_margins[s].conditionally_stable)
      md << "**Conditionally stable in " << r.best_margins[s].scenario << "**: the optimised gains are stable only for "
         << "an actuator effectiveness above " << Sig(*r.best_margins[s].effectiveness_lower, 3)
         << " (lower gain margin " << Sig(*r.best_margins[s].lower_gain_margin_db, 3)
         << " dB); the start's are stable down to 0.\n\n";
  if (!unlinearised.empty()) md << "No linearisation:" << unlinearised << "\n\n";
}

std::vector<std::string> ChangeRow(const std::string& name, const MetricChanges& v) {
  return {name, Sig(RadToDeg(v.rmse_rad.start), 4) + " → " + Sig(RadToDeg(v.rmse_rad.best), 4), Pct(v.rmse_rad.change_pct),
          Sig(v.effort.start, 5) + " → " + Sig(v.effort.best, 5), Pct(v.effort.change_pct),
          Sig(v.tv_u.start, 4) + " → " + Sig(v.tv_u.best, 4), Pct(v.tv_u.change_pct)};
}

// The figures of an optimisation folder: its convergence and each scenario's trajectories.
void OptimizedFigures(std::ostringstream& md, const std::string& dir, const OptimizeResultDoc& r) {
  md << "![convergence](" << dir << "/convergence.png)\n\n";
  for (const auto& s : r.scenarios) md << "![" << s.name << "](" << dir << "/trajectories_" << s.name << ".png)\n\n";
}

void OptimizedSection(std::ostringstream& md, const std::string& dir, const OptimizeResultDoc& r, bool figures) {
  md << "### " << Label(r.controller) << " (`" << dir << "/`)\n\n";
  Headline(md, r);
  const auto& obj = r.objective;
  std::string scen;
  for (const auto& s : r.scenarios) {
    std::string seeds;
    for (long k : s.seeds) seeds += (seeds.empty() ? "" : ",") + std::to_string(k);
    scen += (scen.empty() ? "" : "; ") + s.name + " (seeds " + seeds + ", t_end " + Sig(s.t_end, 3) + " s)";
  }
  md << "Scenarios: " << scen << ". Objective: J = " << StatisticText(obj) << " of " << Sig(obj.w_rmse, 3)
     << "·RMSE/RMSE0 + " << Sig(obj.w_effort, 3) << "·E/E0 + " << Sig(obj.w_tv, 3) << "·TV/TV0 (normalised per "
     << obj.normalize << "), so J = " << Sig(r.start_J, 4) << " at the start. Algorithm: " << r.plan.main_algorithm;
  if (!r.plan.polish_algorithm.empty()) md << " then " << r.plan.polish_algorithm;
  md << ", xtol_rel " << Sig(r.plan.xtol_rel, 2) << ", at most " << r.plan.max_evals << " evaluations.\n\n";

  std::vector<std::vector<std::string>> rows;
  for (const auto& name : r.gains) {
    const BoundsDoc& b = r.bounds.at(name);
    rows.push_back({"`" + name + "`", Num(r.start_gains.at(name)), OptimisedCell(r, name),
                    "[" + Sig(b.lower, 3) + ", " + Sig(b.upper, 3) + "] " + b.unit});
  }
  md << MarkdownTable({"gain", "start (paper)", "optimised", "bounds"}, "lrrl", rows) << "\n";
  const std::string at = OnBoundsText(r.best_gains, r.bounds);
  if (!at.empty()) md << "At a bound: " << at << ".\n\n";
  for (const auto& w : r.widened)
    md << "Widened (optimize.widen_bounds, round " << w.round << "): " << w.gain << "'s " << w.side << " bound "
       << Num(w.from) << " → " << Num(w.to) << ".\n\n";

  rows.clear();
  for (const auto& [name, v] : r.improvement) rows.push_back(ChangeRow(name, v));
  rows.push_back(ChangeRow("**mean over the set**", r.set_improvement));
  md << MarkdownTable({"scenario (mean over seeds)", "RMSE [deg]", "change", "effort [rad²/s³]", "change",
                       "TV of u [rad/s²]", "change"},
                      "lrrrrrr", rows)
     << "\n";
  MarginsTable(r, md);
  for (const auto& s : r.stages)
    md << s.phase << " " << s.algorithm << ": " << s.result << " after " << s.evaluations << " evaluations in "
       << Sig(s.wall_time_s, 3) << " s. ";
  md << "In all " << r.evaluations << " evaluations (" << r.simulations << " simulations, " << r.failed_evaluations
     << " with a failed simulation) in " << Sig(r.wall_time_s, 3) << " s on " << r.threads
     << " threads: " << Sig(r.evaluations_per_second, 3) << " evaluations/s, " << Sig(r.simulations_per_second, 3)
     << " simulations/s.";
  if (r.converged && *r.converged)
    md << " Converged: no stage ran out of budget with the best J still falling by more than "
       << General(100 * kStillFallingThreshold, 3) << " % over its last max(50, 10 %) evaluations.";
  else if (r.converged)
    md << " **Warning: " << r.convergence << "**: these gains are not yet an optimum.";
  md << "\n\n";
  if (figures) OptimizedFigures(md, dir, r);
}

// What the claim section compares: the two fronts, the paper's gains on
// them, their least-RMSE points.
struct Claim {
  Claim(const FrontDoc& pid_front, const FrontDoc& smc_front)
      : pid(pid_front),
        smc(smc_front),
        rp(pid.start_rmse_deg),
        ra(smc.start_rmse_deg),
        ep(pid.start_effort),
        ea(smc.start_effort),
        tp(pid.start_tv_u),
        ta(smc.start_tv_u),
        lp(LeastRmsePoint(pid)),
        la(LeastRmsePoint(smc)) {}

  const FrontDoc& pid;  // the PID's front
  const FrontDoc& smc;  // the AISMC's front
  double rp, ra;        // RMSE [deg] of the paper's gains, PID and AISMC
  double ep, ea;        // their effort
  double tp, ta;        // their total variation of u
  const FrontPointDoc* lp;  // the PID's least-RMSE point, or null
  const FrontPointDoc* la;  // the AISMC's
};

void PaperGainsBullet(const Claim& c, std::ostringstream& md) {
  md << "The paper compares the controllers with its own gains (Table I) and finds the AISMC's RMSE lower. Over "
        "the front's scenario set ("
     << Join(c.pid.scenarios, " + ") << ", " << c.pid.seeds << " noise seed(s) each, means over all runs):\n\n";
  md << "- **The paper's gains.** AISMC: RMSE " << Sig(c.ra, 4) << " deg at effort " << Sig(c.ea, 5) << " (TV of u "
     << Sig(c.ta, 4) << "); PID: RMSE " << Sig(c.rp, 4) << " deg at effort " << Sig(c.ep, 5) << " (TV " << Sig(c.tp, 4)
     << "). The AISMC's RMSE is " << Sig(100 * (1 - c.ra / c.rp), 3) << " % lower "
     << (c.ea <= c.ep ? "and it uses " + Sig(100 * (1 - c.ea / c.ep), 3) + " % less effort"
                      : "but it uses " + Sig(100 * (c.ea / c.ep - 1), 3) + " % more effort")
     << ", with " << Sig(c.ta / c.tp, 3) << " times the PID's total variation of u (chattering).\n";
}

// The least RMSE each front reaches, and the least effort within 1 % of the better one.
void LeastRmseBullets(const Claim& c, std::ostringstream& md) {
  if (!c.lp || !c.la) return;
  const double rmse_pid = c.lp->rmse_deg, rmse_smc = c.la->rmse_deg;
  md << "- **Tuned, the least RMSE each reaches** within the bounds: PID " << Sig(rmse_pid, 4) << " deg at effort "
     << Sig(c.lp->effort, 5) << ", AISMC " << Sig(rmse_smc, 4) << " deg at effort " << Sig(c.la->effort, 5) << ": "
     << Sig(100 * (1 - rmse_pid / c.rp), 3) << " % below the paper's PID and " << Sig(100 * (1 - rmse_smc / c.ra), 3)
     << " % below the paper's AISMC; the two differ by " << Sig(100 * std::fabs(rmse_pid / rmse_smc - 1), 2) << " %.\n";
  const double target = 1.01 * std::min(rmse_pid, rmse_smc);
  const double cp = CheapestWithin(c.pid, target), ca = CheapestWithin(c.smc, target);
  md << "- **Within 1 % of that best RMSE** (" << Sig(target, 4) << " deg): the PID needs effort "
     << (std::isfinite(cp) ? Sig(cp, 5) : std::string("beyond its front")) << ", the AISMC "
     << (std::isfinite(ca) ? Sig(ca, 5) : std::string("beyond its front")) << " (points of the sweep).\n";
}

// The bullet of the comparison at equal effort, as DecideClaim found it.
void EqualEffortBullet(const ClaimDecision& d, std::ostringstream& md) {
  const FrontComparison& q = d.q;
  if (d.shape == FrontShape::kAismcAhead || d.shape == FrontShape::kPidAhead) {
    const bool smc = d.shape == FrontShape::kAismcAhead;
    md << "the " << (smc ? "AISMC" : "PID") << " tracks better at every effort: its RMSE is " << Sig(d.lead_lo, 2)
       << " to " << Sig(d.lead_hi, 2) << " % below the " << (smc ? "PID" : "AISMC") << "'s.\n";
    return;
  }
  md << "the fronts cross: the AISMC's RMSE is up to " << Sig(q.smc_adv(), 2) << " % lower (at effort "
     << Sig(q.e_smc_best, 5) << "), the PID's up to " << Sig(q.pid_adv(), 2) << " % lower (at effort "
     << Sig(q.e_pid_best, 5) << "); they are within 1 % of each other at " << q.close << " of the " << q.n
     << " efforts compared.\n";
}

// The tuned fronts' RMSE at the efforts of the paper's gains.
void AtPaperEfforts(const Claim& c, std::ostringstream& md) {
  for (const auto& [who, e] : {std::pair<std::string, double>{"AISMC", c.ea}, {"PID", c.ep}}) {
    auto at = [e = e](const FrontDoc& front, const FrontPointDoc* best) {
      const double r = FrontRmseAt(front, e);
      if (std::isfinite(r)) return Sig(r, 4) + " deg";
      if (best && e > best->effort)
        return Sig(best->rmse_deg, 4) + " deg (its front ends at " + Sig(best->effort, 5) +
               ": more effort does not lower its RMSE)";
      return std::string("below its front");
    };
    md << "- At the effort of the paper's " << who << " (" << Sig(e, 5) << "): tuned PID " << at(c.pid, c.lp)
       << ", tuned AISMC " << at(c.smc, c.la) << "; the paper's " << who << ": " << Sig(who == "PID" ? c.rp : c.ra, 4)
       << " deg.\n";
  }
}

// The comparison at equal effort.
void EqualEffortBullets(const ParetoDoc& pareto, const ClaimDecision& d, const Claim& c, std::ostringstream& md) {
  if (d.shape == FrontShape::kNoOverlap) {
    md << "- **At equal effort:** the fronts do not overlap in effort, so no comparison at exactly equal effort "
          "exists within the bounds; see the figure.\n";
    return;
  }
  md << "- **At equal effort**, over the range both fronts cover (" << Sig(pareto.equal.front().cost, 5) << " to "
     << Sig(pareto.equal.back().cost, 5) << "; table below), ";
  EqualEffortBullet(d, md);
  AtPaperEfforts(c, md);
}

// What the tuning makes of the AISMC's law, at its least-RMSE gains.
void TuningRemark(const Claim& c, std::ostringstream& md) {
  if (!c.la) return;
  const auto& g = c.la->gains;
  std::string remark;
  if (g.count("Gamma") && g.at("Gamma") >= 1)
    remark += "its boundary layer Gamma = " + Num(g.at("Gamma")) +
              " rad/s is wide, so sat(s/Gamma) stays in its linear part most of the time and the law is close to "
              "a linear one, u = (-k2 e - k1 e' - (C/Gamma) s + phi_d'')/l";
  if (g.count("gamma") && g.at("gamma") < 1e-3)
    remark += std::string(remark.empty() ? "its" : "; its") + " adaptation gain gamma = " + Num(g.at("gamma")) +
              " switches the disturbance estimate off";
  if (!remark.empty())
    md << "- **What the tuning makes of the AISMC** (its least-RMSE gains): " << remark
       << ". The sliding-mode features the paper credits are not what makes it track well here.\n";
}

void BindingBounds(const Claim& c, std::ostringstream& md) {
  std::string b;
  if (c.lp) {
    const std::string x = OnBoundsText(c.lp->gains, c.pid.bounds);
    if (!x.empty()) b += "PID: " + x;
  }
  if (c.la) {
    const std::string x = OnBoundsText(c.la->gains, c.smc.bounds);
    if (!x.empty()) b += std::string(b.empty() ? "" : "; ") + "AISMC: " + x;
  }
  if (!b.empty())
    md << "- **Bounds that bind** at the least-RMSE gains (" << b
       << "): wider bounds might lower those RMSEs a little further; the default bounds and why: `tra optimize "
          "--help` and src/optimize/gains.cpp.\n";
}

void ChatteringBullet(const Claim& c, std::ostringstream& md) {
  const double tv_pid = c.lp ? c.lp->tv_u : std::nan(""), tv_smc = c.la ? c.la->tv_u : std::nan("");
  const bool both = tv_pid > c.tp && tv_smc > c.ta;
  md << (both ? "- **Chattering is the price of either optimum**: the least-RMSE gains raise"
              : "- **Chattering at the least-RMSE gains**: they change")
     << " the total variation of u (sensor noise passed to the actuator) from " << Sig(c.tp, 3) << " to "
     << (c.lp ? Sig(c.lp->tv_u, 3) : std::string("?")) << " for the PID and from " << Sig(c.ta, 3) << " to "
     << (c.la ? Sig(c.la->tv_u, 3) : std::string("?"))
     << " for the AISMC; the fronts weigh RMSE only (the optimised gains below also weigh TV(u): optimize.w_tv).\n";
  md << "\n";
}

// The verdict of DecideClaim in words, and what it says of the paper's comparison.
std::pair<std::string, std::string> VerdictText(const ClaimDecision& d) {
  const FrontComparison& q = d.q;
  std::string tail = "that advantage belongs to the two gain sets compared, not to the control laws";
  const std::string range = Sig(d.lead_lo, 2) + " to " + Sig(d.lead_hi, 2);
  const std::string near = "at " + std::to_string(q.close) + " of the " + std::to_string(q.n) +
                           " efforts compared the two are within 1 % of each other";
  const bool ahead = d.shape == FrontShape::kAismcAhead || d.shape == FrontShape::kPidAhead;
  const std::string leader = d.shape == FrontShape::kAismcAhead ? "AISMC" : "PID";
  const std::string other = d.shape == FrontShape::kAismcAhead ? "PID" : "AISMC";
  switch (d.verdict) {
    case ClaimVerdict::kNone: return {"", tail};
    case ClaimVerdict::kYes:
      return {"**Yes**: tuned on the same runs, the AISMC tracks better than the PID at equal effort, by " + range +
                  " % of the PID's RMSE",
              "tuned, the AISMC keeps an advantage of " + range + " % at equal effort"};
    case ClaimVerdict::kNo:
      if (ahead)
        return {"**No**: tuned on the same runs, the PID tracks at least as well as the AISMC at equal effort "
                "(its RMSE is " + range + " % lower)",
                tail};
      return {"**No**: tuned on the same runs, the AISMC is never more than " + Sig(q.smc_adv(), 2) +
                  " % better than the PID at equal effort, while the PID is up to " + Sig(q.pid_adv(), 2) +
                  " % better (at effort " + Sig(q.e_pid_best, 5) + "); " + near,
              tail};
    case ClaimVerdict::kNotMaterial:
      if (ahead)
        return {"**Not in any way that matters**: tuned on the same runs, the two controllers track equally well at "
                "equal effort; the " + leader + " is ahead at every effort compared, but by " + range + " % of the " +
                    other + "'s RMSE, below the " + Sig(kMaterialPct, 2) +
                    " % this report requires of an advantage: the points are local optima of the sweep, and the "
                    "noise seeds move each of them (the per-seed ranges below)",
                tail};
      return {"**Not in any way that matters**: tuned on the same runs, the two controllers track equally well "
              "at equal effort, within " + Sig(std::max(q.smc_adv(), q.pid_adv()), 2) +
                  " % of each other's RMSE (the AISMC slightly ahead at some efforts, the PID at others)",
              tail};
    case ClaimVerdict::kMostlyYes:
      return {"**Mostly yes**: tuned on the same runs, the AISMC is up to " + Sig(q.smc_adv(), 2) +
                  " % better than the PID at equal effort (at effort " + Sig(q.e_smc_best, 5) +
                  "), the PID never more than " + Sig(q.pid_adv(), 2) + " % better; " + near,
              "tuned, the AISMC keeps part of it at some efforts"};
    case ClaimVerdict::kDepends:
      return {"**It depends on the effort**: the AISMC is up to " + Sig(q.smc_adv(), 2) +
                  " % better at some efforts and the PID up to " + Sig(q.pid_adv(), 2) + " % better at others; " + near,
              "tuned, which controller is ahead depends on the effort"};
  }
  return {"", tail};
}

void Answer(const Claim& c, const ClaimDecision& d, std::ostringstream& md) {
  const auto [verdict, tail] = VerdictText(d);
  if (verdict.empty()) return;
  // The paper's Table I ("degrees", which look like radians): case 1 and case 2, PID then AISMC.
  const double t1 = 100 * (1 - 0.0230 / 0.0332), t2 = 100 * (1 - 0.0048 / 0.0207);
  md << "**Answer.** " << verdict << ". The paper's Table I shows the AISMC's RMSE " << Sig(t1, 2)
     << " % (case 1) and " << Sig(t2, 2) << " % (case 2) below the PID's, and with the paper's gains we find "
     << Sig(100 * (1 - c.ra / c.rp), 2) << " % over this set; " << tail << ".";
  md << " (Fronts of a derivative-free local search within the default bounds; see \"Reading the numbers\".)\n\n";
}

// The answer first: at equal effort, which controller tracks better?
void ClaimSection(const ParetoDoc& pareto, std::ostringstream& md) {
  md << "## The paper's claim: at equal effort, which controller tracks better?\n\n";
  const FrontDoc* pid = pareto.Front("pid");
  const FrontDoc* smc = pareto.Front("aismc");
  if (!pid || !smc) return;
  const Claim c(*pid, *smc);
  const ClaimDecision d = DecideClaim(pareto.equal);
  PaperGainsBullet(c, md);
  LeastRmseBullets(c, md);
  EqualEffortBullets(pareto, d, c, md);
  TuningRemark(c, md);
  BindingBounds(c, md);
  ChatteringBullet(c, md);
  Answer(c, d, md);
}

// The performance target of the optimisation: 4 AISMC gains, case 1 + case 2,
// 4 seeds, LN_BOBYQA to xtol_rel 1e-4, in under 60 s; a paragraph if `r` is that run.
void PerformanceTarget(const OptimizeResultDoc& r, std::ostringstream& md) {
  const bool target = r.controller == "aismc" && r.gains.size() == 4 && r.scenarios.size() == 2 &&
                      r.objective.samples == 8 && r.plan.main_algorithm == "LN_BOBYQA" && r.plan.xtol_rel == 1e-4;
  if (!target) return;
  const double t = r.wall_time_s;
  md << "**Performance target** (4 AISMC gains, case 1 + case 2, 4 seeds, LN_BOBYQA to xtol_rel 1e-4, under 60 s "
        "on the 2-core machine): this run took "
     << Sig(t, 3) << " s on " << r.threads << " threads, " << (t < 60 ? "within the target." : "**over the target**.")
     << " One evaluation is " << r.objective.samples << " simulations of 10 s at 1 kHz; "
     << Sig(r.simulations_per_second, 3) << " simulations/s.\n\n";
}

// A robust design's set-up and its wall time against the 5-minute target.
void RobustDesign(const OptimizeResultDoc& r, std::ostringstream& md) {
  if (!r.uncertain) return;
  const auto& u = *r.uncertain;
  std::string method = "adams";  // result.json of a version that did not record it: CVODE was the default
  if (!r.scenarios.empty() && !r.scenarios[0].method.empty()) method = r.scenarios[0].method;
  if (r.crosscheck)
    method += std::string(" (checked against CVODE Adams on ") + std::to_string(r.crosscheck->samples) +
              " samples: RMSE within " + Significant(r.crosscheck->rmse_rad, 2) + " rad, " +
              (r.crosscheck->passed ? "passed" : "**FAILED**") + ")";
  const double t = r.wall_time_s + r.validation_wall_time_s;
  md << "**Robust design**: every evaluation simulates the gains on the same " << u.samples_per_scenario << " "
     << u.sampling << " samples of the uncertain inputs of `" << u.file << "` (" << Join(u.inputs) << ") x "
     << r.scenarios.size() << " scenarios x " << u.seeds_per_sample << " noise seed(s) = " << r.objective.samples
     << " simulations (common random numbers), sim.method = " << method
     << ". The whole run (global phase, polish, held-out check) took " << Sig(t, 3) << " s on " << r.threads
     << " threads, " << (t < 300 ? "under" : "**over**") << " the 5-minute target.\n\n";
}

// A signed relative change: "+1.2 %", "-29 %", "below 0.01 %".
std::string SignedPct(double pct) {
  if (std::fabs(pct) < 0.01) return "within 0.01 %";
  return (pct >= 0 ? "+" : "") + Sig(pct, 2) + " %";
}

// "**At twice the budget** (`pid_double/`, ...): J ... : holds" for a design searched again with twice its
// evaluations, or empty.
std::string BudgetText(const OptimizeResultDoc& r, const std::vector<std::pair<std::string, OptimizeResultDoc>>& optimized) {
  const auto c = BudgetCheckOf(r, optimized);
  if (!c) return {};
  const OptimizeResultDoc& d = *c->doubled;
  std::ostringstream md;
  md << "**At twice the budget** (`" << c->dir << "/`: at most " << d.plan.max_evals << " evaluations per local search"
     << (d.plan.polish_max_evals ? " and " + std::to_string(d.plan.polish_max_evals) + " in the polish" : "") << ", "
     << d.evaluations << " in all against " << r.evaluations << "): J " << Sig(r.best_J, 5) << " → " << Sig(d.best_J, 5)
     << " (" << SignedPct(c->change_pct) << "); the gain that moves most is `" << c->gain << "`, "
     << Num(r.best_gains.at(c->gain)) << " → " << Num(d.best_gains.at(c->gain)) << " (" << SignedPct(c->gain_change_pct)
     << "): ";
  if (c->holds)
    md << "**holds** (J within " << General(kBudgetTolerancePct, 3) << " %)"
       << (std::fabs(c->gain_change_pct) > 10 ? "; J is flat along `" + c->gain + "`, which it does not pin down" : "");
  else
    md << "**moves**: J changes by more than " << General(kBudgetTolerancePct, 3)
       << " % with twice the evaluations, so these gains are limited by the budget, not an optimum";
  md << (d.converged && !*d.converged ? "; the doubled search did not converge" : "") << ".";
  return md.str();
}

void OptimisedGains(const ReadmeInputs& in, std::ostringstream& md) {
  if (in.optimized.empty()) return;
  md << "## Optimised gains for the default scenario set\n\n";
  md << "Each controller tuned by `tra optimize` from the paper's gains (the command and every setting are in "
        "the folder's `optimize.ini` and `result.json`; `best.ini` is a study file for `tra simulate`, and "
        "`tra optimize DIR/optimize.ini --evaluate DIR/best.ini` prints the same J bit for bit).\n\n";
  for (const auto& [dir, r] : in.optimized) {
    if (IsDoubledBudget(r, in.optimized)) continue;  // shown in the line of the design it checks
    OptimizedSection(md, dir, r, in.figures);
    const std::string budget = BudgetText(r, in.optimized);
    if (!budget.empty()) md << budget << "\n\n";
    RobustDesign(r, md);
    PerformanceTarget(r, md);
  }
}

// One front's table: the paper's gains, then every point of the sweep.
void FrontTable(const FrontDoc& f, long answered, std::ostringstream& md, bool tv) {
  md << "### " << Label(f.controller) << " (" << f.evaluations << " evaluations, " << Sig(f.wall_time_s, 3) << " s on "
     << f.threads << " threads" << ResumedNote(answered) << ")\n\n";
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"paper", "—", Sig(f.start_rmse_deg, 4), "", Sig(f.start_effort, 6), Sig(f.start_tv_u, 4),
                  GainsText(f.start_gains), ""});
  for (const auto& pt : f.points) {
    std::string status = !pt.feasible  ? "infeasible"
                         : !pt.dominated ? ""
                         : pt.dominated_by >= 0 ? "dominated by point " + std::to_string(pt.dominated_by)
                                                : "dominated";
    if (!pt.converged) status += (status.empty() ? "" : "; ") + std::string("**not converged**: ") + pt.convergence;
    const std::string range =
        std::isfinite(pt.seed_lo_deg) ? Sig(pt.seed_lo_deg, 4) + " – " + Sig(pt.seed_hi_deg, 4) : std::string("—");
    rows.push_back({std::to_string(pt.point) + " " + pt.kind, pt.kind == "epsilon" ? Sig(pt.epsilon, 6) : std::string("—"),
                    Sig(pt.rmse_deg, 4), range, Sig(pt.effort, 6), Sig(pt.tv_u, 4), GainsText(pt.gains), status});
  }
  md << MarkdownTable({"point", tv ? "TV(u) limit" : "effort limit", "RMSE [deg]", "per-seed RMSE range", "effort",
                       "TV of u", "gains", ""},
                      "lrrrrrll", rows)
     << "\n";
}

void FrontSection(const ReadmeInputs& in, std::ostringstream& md) {
  const ParetoDoc& p = in.pareto;
  const bool tv = p.tv();
  md << (tv ? "## The RMSE–TV(u) front\n\n" : "## The RMSE–effort front\n\n");
  if (tv)
    md << "The horizontal axis is the mean total variation of u over the set: the sensor noise the loop passes to "
          "the actuator (chattering), which is what binds a tuned design (along the RMSE-effort fronts of "
          "reports/optimisation the effort moves by some per cent while TV(u) moves by a factor of several). Read a "
          "point as: the least RMSE these gains can reach with at most this much TV(u). The least-TV end minimises "
          "TV(u) alone and gives up tracking; no point of the sweep lies between it and the last constrained point, "
          "so at the low end of TV(u) the lines and the table below interpolate across that gap and are no "
          "estimate there.\n\n";
  md << "Method: " << p.method << "; "
     << (p.points_note.empty() ? std::to_string(p.points_per_controller) + " points per controller, both ends included"
                               : p.points_note)
     << ".";
  if (!p.fronts.empty()) {
    const auto& f0 = p.fronts[0];
    md << " Scenario set: " << Join(f0.scenarios, ", ") << " × " << f0.seeds
       << " seed(s) per scenario. Constrained points: " << f0.algorithm
       << "; the minimum-RMSE end: " << f0.unconstrained_algorithm << ".";
  }
  md << "\n\n";
  if (in.figures) md << (tv ? "![RMSE against TV(u)](pareto.png)\n\n" : "![RMSE against effort](pareto.png)\n\n");
  for (size_t k = 0; k < p.fronts.size(); ++k)
    FrontTable(p.fronts[k], k < in.answered.size() ? in.answered[k] : 0, md, tv);
  if (!p.equal.empty() && p.Front("pid") && p.Front("aismc")) {
    md << (tv ? "### At equal TV(u) (linear interpolation along each front)\n\n"
              : "### At equal effort (linear interpolation along each front)\n\n");
    std::vector<std::vector<std::string>> rows;
    for (const auto& row : p.equal)
      rows.push_back({Sig(row.cost, 6), Sig(row.pid_rmse_deg, 4), Sig(row.aismc_rmse_deg, 4),
                      Sig(row.pid_rmse_deg / row.aismc_rmse_deg, 4)});
    md << MarkdownTable({tv ? "mean TV(u) [rad/s²]" : "mean effort [rad²/s³]", "PID RMSE [deg]", "AISMC RMSE [deg]",
                         "PID / AISMC"},
                        "rrrr", rows)
       << "\n";
  }
}

void ReadingTheNumbers(const ParetoDoc& pareto, std::ostringstream& md) {
  md << "## Reading the numbers\n\n"
        "- RMSE is of the true angle (docs/model.md section 6), in degrees here; effort is ∫u² dt of the applied command. "
        "Both are means over the scenario set; J's normalisers are the paper gains' values.\n"
        "- Every candidate is simulated with the same noise seeds (common random numbers), so the fronts and the "
        "optimised gains are deterministic; they are local optima of the sweep's algorithm within the default bounds "
        "(`tra optimize --help` lists them), not proven global ones.\n"
        "- The fronts' points are evaluated on the sweep's own noise seeds only; they are not re-evaluated on "
        "held-out seeds here (`tra optimize --evaluate` does that for any gains).\n"
        "- NLopt's result codes: BOBYQA ends with SUCCESS when its trust-region radius has shrunk to xtol_rel times "
        "its initial radius (NLopt sets rhoend = xtol_rel · rhobeg, in variables scaled by the initial steps); "
        "MAXEVAL_REACHED means the point's budget ran out first (the best point so far is kept).\n"
        "- A point marked infeasible did not meet its limit (of effort, or of TV(u)) within pareto.max_evals evaluations (COBYLA "
        "from the previous point); it is left out of the front, which is interpolated across it.\n"
        "- The least-RMSE optimum is not unique: gains with very different effort and chattering reach nearly the same "
        "RMSE (the global phases above list how many distinct local optima their starts reached), which is why the "
        "front, not a single optimum, answers the question.\n"
        "";
  const long seeds = pareto.fronts.empty() ? 1 : pareto.fronts[0].seeds;
  if (seeds <= 1)
    md << "- The fronts use one noise seed per scenario; a difference between them of a few per cent or less is "
          "within what other seeds could change (compare training and held-out J above) and is not a finding.\n";
  else
    md << "- The fronts use " << seeds << " noise seeds per scenario; each point is the mean over them, and the error "
          "bars (the table's per-seed range) show what the seeds alone move: up to "
       << Sig(100 * LargestSeedSpread(pareto), 2)
       << " % of a point's RMSE. A difference between the fronts smaller than that is not a finding.\n";
}

// "1 run loses control", "3 runs lose control".
std::string Runs(long n) { return std::to_string(n) + (n == 1 ? " run loses control" : " runs lose control"); }

std::string PairedText(const PairedComparison& p) {
  return std::string(p.mean_diff >= 0 ? "+" : "") + Sig(p.mean_diff, 3) + " deg [" + Sig(p.lo, 3) + ", " +
         Sig(p.hi, 3) + "]";
}

// "1024 runs (512 samples x 2 cases)" or "512 runs".
std::string RunsOf(const HeldOutSet& set) {
  const long n = set.runs_per_case * static_cast<long>(set.cases.size());
  return std::to_string(n) + " runs" +
         (set.cases.size() > 1 ? " (" + std::to_string(set.runs_per_case) + " samples x " +
                                     std::to_string(set.cases.size()) + " cases)"
                               : std::string());
}

// The figures of `row` against `base` on one held-out set, run by run.
std::string Evidence(const GainSetRow& row, const GainSetRow& base, const PairedComparison& p) {
  std::ostringstream md;
  md << "RMSE " << PairedText(p) << " (lower in " << p.better << " runs, higher in " << p.worse
     << "); loss of control " << Sig(100 * row.m.fail_probability, 3) << " % against "
     << Sig(100 * base.m.fail_probability, 3) << " % (" << Runs(p.fail_only_set) << " with these gains only, "
     << p.fail_only_base << " with the " << base.set << " only; " << LossBoundText(p) << "); mean TV(u) "
     << Sig(row.m.tv_mean, 4) << ", " << Sig(row.m.tv_mean / base.m.tv_mean, 3) << " x the " << base.set << "'";
  return md.str();
}

std::string WhyText(GainPick::Why why, const GainSetRow& row, const GainSetRow& base, const PairedComparison& p) {
  switch (why) {
    case GainPick::Why::kRmse: return "its RMSE change " + PairedText(p) + " does not exclude zero";
    case GainPick::Why::kLossOfControl:
      return "it loses control in " + std::to_string(p.fail_only_set) + " runs the " + base.set + " hold, they in " +
             std::to_string(p.fail_only_base) + " it holds, and " + LossBoundText(p) + ": not shown to be at most " +
             Sig(100 * p.loss.margin, 2) + " points worse";
    case GainPick::Why::kChatter:
      return "its mean TV(u) is " + Sig(row.m.tv_mean / base.m.tv_mean, 3) + " x the " + base.set + "' (chattering)";
  }
  return {};
}

// The decision of PickGainSet for one controller, in words: picked on the selection set, its improvement
// stated on the confirmation set when there is one.
void PickBullet(const GainPick& pick, const HeldOutSet* confirmation,
                const std::vector<std::pair<std::string, OptimizeResultDoc>>& optimized, std::ostringstream& md) {
  const std::string label = Label(pick.controller);
  if (!pick.taken) return;
  // A set taken whose loop is conditionally stable where the start's is not: said where it is recommended.
  const OptimizeResultDoc* result = ResultOfGainSet(*pick.taken, optimized);
  const std::string warning = result ? ConditionalStabilityWarning(*result) : std::string();
  if (!warning.empty()) md << "- **" << label << ", " << pick.taken->set << ": " << warning << "** (margins below).\n";
  const auto budget = result ? BudgetCheckOf(*result, optimized) : std::nullopt;
  if (!pick.baseline) {
    md << "- **" << label << ": take the " << pick.taken->set << "**: the least loss of control, "
       << Sig(100 * pick.taken->m.fail_probability, 3) << " %, and median RMSE " << Sig(pick.taken->m.rmse_p50, 4)
       << " deg.\n";
    return;
  }
  const GainSetRow& base = *pick.baseline;
  md << "- **" << label << ": take the " << pick.taken->set << "**";
  if (pick.paired && confirmation) {
    const ConfirmedPick c = ConfirmPick(pick, confirmation->rows, confirmation->paired);
    if (c.row && c.baseline && c.paired) {
      md << " (picked on the selection set); on the confirmation set, against the " << base.set << " run by run on "
         << RunsOf(*confirmation) << ", " << Evidence(*c.row, *c.baseline, *c.paired) << ": "
         << (c.fails ? "**not confirmed**: " + WhyText(*c.fails, *c.row, *c.baseline, *c.paired)
                     : std::string("**confirmed**: the rule holds there too"))
         << ".";
    } else {
      md << " (picked on the selection set); the confirmation set has no runs of it.";
    }
  } else if (pick.paired) {
    md << ": against the " << base.set << ", run by run on the " << pick.paired->pairs << " held-out runs, "
       << Evidence(*pick.taken, base, *pick.paired)
       << ". These runs also picked the gains (no confirmation set), so the improvement is optimistic.";
  } else {
    md << ": no other gain set improves on them with an interval that excludes zero.";
  }
  if (budget)
    md << " Searched again with twice the evaluations (`" << budget->dir << "/`), their J moves "
       << SignedPct(budget->change_pct) << " and `" << budget->gain << "` " << SignedPct(budget->gain_change_pct) << ": "
       << (budget->holds ? "the design holds at twice its budget."
                         : "**the design moves at twice its budget**: the gains taken are the budget's, not an optimum's.");
  if (!pick.refused.empty()) {
    md << " Not taken" << (confirmation ? " (on the selection set)" : "") << ": ";
    for (size_t i = 0; i < pick.refused.size(); ++i) {
      const GainPick::Refusal& r = pick.refused[i];
      md << (i ? "; " : "") << "the " << r.row->set << ": " << WhyText(r.why, *r.row, base, *r.paired);
    }
    md << ".";
  }
  md << "\n";
}

void Recommendation(const ReadmeInputs& in, std::ostringstream& md) {
  const HeldOutSet& selection = *in.selection;
  const HeldOutSet* confirmation = in.confirmation ? &*in.confirmation : nullptr;
  const HeldOutComparison* paired = selection.paired.baseline.empty() ? nullptr : &selection.paired;
  for (const std::string controller : {"pid", "aismc"})
    PickBullet(PickGainSet(controller, selection.rows, paired), confirmation, in.optimized, md);
  if (paired)
    md << "\nThe rule: a gain set replaces the " << paired->baseline_title << " only when, run by run on the "
       << (confirmation ? "selection set" : "held-out runs")
       << ", its RMSE change has a 95 % interval below zero, its loss-of-control probability is shown to be at most "
       << Sig(100 * kLossMargin, 2) << " percentage points above theirs (the one-sided 95 % upper bound of the "
          "paired difference, from the runs that fail under one set only, below that margin) and its mean TV(u) is at most twice theirs "
          "(gains that chatter wear the actuator and pass the sensor noise to it); among those, the least median "
          "RMSE."
       << (confirmation ? " The pick is confirmed when the same rule holds on the confirmation set, whose samples "
                          "and noise played no part in the pick."
                        : "")
       << "\n\n";
  else
    md << "\nThe rule: the least loss-of-control probability, then the least median RMSE.\n\n";
}

// One held-out set: what it is, its table pooled over the cases, its folders and the paired comparison.
void HeldOutSetSection(const HeldOutSet& set, const std::string& heading, std::ostringstream& md) {
  md << "### " << heading << " (mc.seed " << set.seed << ", " << RunsOf(set) << " per gain set)\n\n";
  std::vector<std::vector<std::string>> table;
  for (const auto& r : set.rows)
    table.push_back({r.set, Label(r.controller), Sig(r.m.rmse_mean, 4), Sig(r.m.rmse_p50, 4), Sig(r.m.rmse_p95, 4),
                     Sig(100 * r.m.fail_probability, 3) + " % [" + Sig(100 * r.m.fail_lo, 3) + ", " +
                         Sig(100 * r.m.fail_hi, 3) + "]",
                     Sig(r.m.tv_mean, 4), Sig(r.m.effort_mean, 5)});
  md << MarkdownTable({"gain set", "controller", "RMSE mean [deg]", "RMSE median", "RMSE p95", "loss of control",
                       "TV(u) mean [rad/s²]", "effort mean [rad²/s³]"},
                      "llrrrrrr", table)
     << "\n";
  for (const auto& title : set.titles) {
    md << "- " << title << ":";
    for (const auto& f : set.folders)
      if (f.summary.title == title) md << " `" << f.dir << "/` (" << f.summary.case_label << ")";
    md << "\n";
  }
  md << "\n";
  const HeldOutComparison& paired = set.paired;
  if (paired.sets.empty()) return;
  const bool per_case = set.cases.size() > 1;
  md << "Run by run against the " << paired.baseline_title
     << ": run i of a case is the same plant and noise under every gain set, so the difference d = RMSE(set) - RMSE("
     << paired.baseline_title << ") cancels the spread between samples that dominates the means above. Mean of d "
     << (per_case ? "over the runs of every case both completed (the bootstrap resamples a sample with all its cases)"
                  : "over the runs both completed")
     << " with its 95 % bootstrap interval; loss of control by the runs that fail under one set only: the "
        "difference p(set) - p(baseline) with the upper end of its one-sided 95 % interval (Agresti-Min adjusted "
        "Wald for matched pairs), non-inferior when below the margin of "
     << Sig(100 * kLossMargin, 2) << " points, and beside it the smallest difference these runs could detect at "
        "80 % power (in pareto.json, `"
     << (set.option == "--confirm" ? "confirmation_paired" : "heldout_paired") << "`).\n\n";
  std::vector<std::vector<std::string>> ptable;
  for (const auto& s : paired.sets)
    for (const std::string controller : {"pid", "aismc"}) {
      const auto it = s.controllers.find(controller);
      if (it == s.controllers.end()) continue;
      const PairedComparison& p = it->second;
      std::vector<std::string> row = {s.title, Label(controller), std::to_string(p.pairs),
                                      PairedText(p) + (p.rmse_improved() ? " **lower**" : "")};
      if (per_case) {
        std::string cases;
        for (size_t c = 0; c < s.cases.size(); ++c) {
          const auto one = s.cases[c].find(controller);
          if (one != s.cases[c].end()) cases += (cases.empty() ? "" : "; ") + PairedText(one->second);
        }
        row.push_back(cases);
      }
      row.insert(row.end(), {std::to_string(p.better) + " / " + std::to_string(p.worse),
                             std::to_string(p.fail_only_set) + " / " + std::to_string(p.fail_only_base),
                             Pp(p.loss.diff) + " (≤ " + Pp(p.loss.upper) + ")" +
                                 (p.loss.non_inferior ? "" : " **not shown ≤ " + Pp(p.loss.margin) + "**"),
                             Pp(p.loss.detectable)});
      ptable.push_back(row);
    }
  std::vector<std::string> header = {"gain set", "controller", "pairs", "RMSE change d [95 % CI]"};
  if (per_case) header.push_back("d per case: " + Join(set.cases, "; "));
  header.insert(header.end(), {"runs lower / higher", "lose control with this set only / baseline only",
                               "loss-of-control change (95 % upper bound)", "detectable at 80 % power"});
  md << MarkdownTable(header, per_case ? "llrrrrrrr" : "llrrrrrr", ptable) << "\n";
}

void HeldOutSection(const ReadmeInputs& in, std::ostringstream& md) {
  if (!in.selection) return;
  const HeldOutSet& selection = *in.selection;
  const HeldOutSummaryDoc& first = selection.folders.front().summary;
  const HeldOutSet* confirmation = in.confirmation ? &*in.confirmation : nullptr;
  md << "## Which gains to take: " << (confirmation ? "picked on one held-out set, confirmed on another\n\n"
                                                     : "every gain set on one held-out Monte Carlo set\n\n");
  md << "Each gain set simulated by `tra montecarlo` on samples of the uncertainty set of `" << first.study_file
     << "` (" << first.sampling << " sampling) in " << selection.cases.size()
     << (selection.cases.size() == 1 ? " case (" : " cases (") << Join(selection.cases, "; ") << "): ";
  if (confirmation)
    md << "the **selection set** (mc.seed " << selection.seed << ", " << RunsOf(selection)
       << ") picks the gains, the **confirmation set** (mc.seed " << confirmation->seed << ", " << RunsOf(*confirmation)
       << ": other samples and noise) states their improvement";
  else
    md << "one held-out set (mc.seed " << selection.seed << ", " << RunsOf(selection)
       << ") both picks the gains and states their improvement";
  md << "; no optimisation saw these samples or their noise. Loss of control: "
     << (first.loss_rule.empty() ? "a run that fails mc.fail_if = `" + Join(first.fail_if) + "` or does not complete"
                                 : "a run that " + first.loss_rule + " (docs/model.md section 11)")
     << "; its probability with the Wilson 95 % interval; the figures below are pooled over the cases.\n\n";
  Recommendation(in, md);
  HeldOutSetSection(selection, confirmation ? "The selection set" : "The held-out set", md);
  if (confirmation) HeldOutSetSection(*confirmation, "The confirmation set", md);
}

}  // namespace

std::string OptimisationReadme(const ReadmeInputs& in) {
  std::ostringstream md;
  const bool tv = in.pareto.tv();
  md << (tv ? "# The RMSE–TV(u) trade-off: tracking against chattering\n\n"
            : "# Gain optimisation and the RMSE–effort trade-off\n\n");
  md << "_Generated by `" << in.command << "`";
  if (!in.regenerate.empty()) md << "; regenerate everything here with `" << in.regenerate << "` from the repository root";
  md << ". Every number below is in the JSON and CSV files beside this page. Do not edit by hand._\n\n";
  HeldOutSection(in, md);
  if (!tv) ClaimSection(in.pareto, md);  // the paper's claim is at equal effort
  OptimisedGains(in, md);
  FrontSection(in, md);
  ReadingTheNumbers(in.pareto, md);
  return md.str();
}

}  // namespace tra::optimize
