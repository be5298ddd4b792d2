#include "optimize/readme.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/format.hpp"
#include "base/text.hpp"

using nlohmann::json;

namespace tra::optimize {
namespace {

double D(const json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }

// Four significant digits, in exponent form for magnitudes below 1e-3 (where
// fixed notation would need many zeros): a notation of this report's own.
std::string Num(double v) { return v != 0 && std::fabs(v) < 1e-3 ? General(v, 3, "n/a") : Sig(v, 4); }

std::string Label(const std::string& controller) { return controller == "pid" ? "PID" : "AISMC"; }

// A change in percent with its sign and unit; "n/a" (without the unit) when it is not finite.
std::string Pct(double change) {
  if (!std::isfinite(change)) return "n/a";
  return (change > 0 ? "+" : "") + Fixed(change, 1) + " %";
}

std::string GainsText(const json& gains) {
  std::string out;
  for (auto it = gains.begin(); it != gains.end(); ++it)
    out += (out.empty() ? "" : ", ") + it.key() + " = " + Num(D(it.value()));
  return out;
}

// "kP at its upper bound 2000, ..." for the gains of `gains` within 1e-6 of a bound in `bounds`; empty if none.
std::string AtBounds(const json& gains, const json& bounds) {
  std::string out;
  for (auto it = gains.begin(); it != gains.end(); ++it) {
    if (!bounds.contains(it.key())) continue;
    const double v = D(it.value()), lo = D(bounds[it.key()]["lower"]), hi = D(bounds[it.key()]["upper"]);
    const double tol = 1e-6 * std::max(1.0, hi - lo);
    const char* which = std::fabs(v - hi) <= tol ? "upper" : std::fabs(v - lo) <= tol ? "lower" : nullptr;
    if (which) out += (out.empty() ? "" : ", ") + it.key() + " at its " + which + " bound " + Num(D(bounds[it.key()][which]));
  }
  return out;
}

const json* FindFront(const json& pareto, const std::string& controller) {
  for (const auto& f : pareto["fronts"])
    if (f["controller"] == controller) return &f;
  return nullptr;
}

// The front's RMSE [deg] at effort e, by linear interpolation over the
// feasible non-dominated points; NaN outside their range.
double FrontRmseAt(const json& front, double e) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& p : front["points"])
    if (p["feasible"].get<bool>() && !p["dominated"].get<bool>()) pts.emplace_back(D(p["effort"]), D(p["rmse_deg"]));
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

// The names of the scenarios, joined by `separator`.
std::string ScenarioNames(const json& scenarios, const char* separator) {
  std::string out;
  for (const auto& s : scenarios) out += (out.empty() ? "" : separator) + s["name"].get<std::string>();
  return out;
}

std::string StatisticText(const json& obj) {
  const std::string s = obj["statistic"];
  if (s == "mean") return "the mean over scenarios × seeds";
  if (s == "worst") return "the worst over scenarios × seeds";
  return "mean + " + Sig(D(obj["std_k"]), 3) + "·std over scenarios × seeds";
}

// The headline of an optimisation: J's change, and beside it whether the optimum chatters.
void Headline(std::ostringstream& md, const json& r) {
  const double J0 = D(r["start"]["J"]), J1 = D(r["best"]["J"]);
  md << "**J " << Sig(J0, 4) << " → " << Sig(J1, 5) << " (" << Pct(100 * (J1 - J0) / J0) << "), "
     << (r["best"]["feasible"].get<bool>() ? "feasible" : "no feasible point") << ".**";
  if (r.contains("chattering") && r["chattering"]["warning"].get<bool>())
    md << " **Warning: the optimum chatters**: its mean TV of u is " << Sig(D(r["chattering"]["tv_u_ratio"]), 3)
       << " times the start's (above optimize.chatter_ratio = " << Sig(D(r["chattering"]["limit"]), 3)
       << "); do not fly these gains without a TV weight or limit.";
  md << "\n\n";
  if (r.contains("global") && !r["global"].is_null()) {
    const json& g = r["global"];
    md << "**Global phase**: " << g["starts"].get<long>() << " local searches (the paper's gains and a scrambled Sobol "
       << "set in the box) reached " << g["distinct_optima"].get<long>() << " distinct local optima, J from "
       << Sig(D(g["J_best_optimum"]), 4) << " to " << Sig(D(g["J_worst_optimum"]), 4)
       << " (feasible ones); the best was polished.\n\n";
  }
  if (!r.contains("validation") || r["validation"].is_null()) return;
  const json& v = r["validation"];
  md << "**Held-out check** (" << v["samples"].get<long>() << " simulations per gain set on noise seeds the search "
     << "never saw): J " << Sig(D(v["J_start"]), 4) << " → " << Sig(D(v["J_best"]), 4) << " (training "
     << Sig(D(v["train_J_start"]), 4) << " → " << Sig(D(v["train_J_best"]), 4) << "); the paired change per run is "
     << Sig(D(v["mean_cost_difference"]), 3) << " with 95 % interval [" << Sig(D(v["ci95"][0]), 3) << ", "
     << Sig(D(v["ci95"][1]), 3) << "]: "
     << (v["validated"].get<bool>() ? "**validated**." : "**not validated**.") << "\n\n";
}

// The optimised cell of a gain: its value, and its flag when at (or near) a bound.
std::string OptimisedCell(const json& r, const std::string& name) {
  const std::string value = Num(D(r["best"]["gains"][name]));
  const json& b = r["bounds"][name];
  if (!b.contains("best_flag") || b["best_flag"].get<std::string>().empty()) return value;
  return value + " (**" + b["best_flag"].get<std::string>() + "**)";
}

// The start's and the best gains' stability margins per scenario (result.json: margins).
void MarginsTable(const json& r, std::ostringstream& md) {
  if (!r.contains("margins") || !r["margins"].is_object()) return;
  auto cell = [](const json& m, const char* key, int digits) -> std::string {
    if (!m["linearised"].get<bool>()) return "n/a";
    if (!m["stable"].get<bool>()) return "unstable";
    return m[key].is_null() ? std::string("∞") : Sig(D(m[key]), digits);
  };
  std::vector<std::vector<std::string>> rows;
  std::string unlinearised;
  const json& start = r["margins"]["start"];
  const json& best = r["margins"]["best"];
  for (size_t s = 0; s < best.size() && s < start.size(); ++s) {
    rows.push_back({best[s]["scenario"].get<std::string>(),
                    cell(start[s], "gain_margin_db", 3) + " → " + cell(best[s], "gain_margin_db", 3),
                    cell(start[s], "phase_margin_deg", 3) + " → " + cell(best[s], "phase_margin_deg", 3),
                    cell(start[s], "delay_margin_s", 3) + " → " + cell(best[s], "delay_margin_s", 3),
                    cell(start[s], "peak_sensitivity", 3) + " → " + cell(best[s], "peak_sensitivity", 3)});
    for (const json* m : {&start[s], &best[s]})
      if (!(*m)["linearised"].get<bool>())
        unlinearised += " " + best[s]["scenario"].get<std::string>() + ": " + (*m)["reason"].get<std::string>() + ".";
  }
  md << "Stability margins of the loop linearised at each scenario's operating point (the end of its run, as `tra "
        "linearize DIR/best_<scenario>.ini` finds them), start → optimised:\n\n"
     << MarkdownTable({"scenario", "gain margin [dB]", "phase margin [deg]", "delay margin [s]", "peak sensitivity Ms"},
                      "lrrrr", rows)
     << "\n";
  if (!unlinearised.empty()) md << "No linearisation:" << unlinearised << "\n\n";
}

void OptimizedSection(std::ostringstream& md, const std::string& dir, const json& r, bool figures) {
  const std::string c = r["controller"];
  md << "### " << Label(c) << " (`" << dir << "/`)\n\n";
  Headline(md, r);
  const auto& obj = r["objective"];
  std::string scen;
  for (const auto& s : r["scenarios"]) {
    std::string seeds;
    for (const auto& k : s["seeds"]) seeds += (seeds.empty() ? "" : ",") + std::to_string(k.get<long>());
    scen += (scen.empty() ? "" : "; ") + s["name"].get<std::string>() + " (seeds " + seeds + ", t_end " +
            Sig(D(s["t_end"]), 3) + " s)";
  }
  md << "Scenarios: " << scen << ". Objective: J = " << StatisticText(obj) << " of " << Sig(D(obj["w_rmse"]), 3)
     << "·RMSE/RMSE0 + " << Sig(D(obj["w_effort"]), 3) << "·E/E0 + " << Sig(D(obj["w_tv"]), 3)
     << "·TV/TV0 (normalised per " << obj["normalize"].get<std::string>() << "), so J = "
     << Sig(D(r["start"]["J"]), 4) << " at the start. Algorithm: " << r["plan"]["main"]["algorithm"].get<std::string>();
  if (!r["plan"]["polish"].is_null()) md << " then " << r["plan"]["polish"]["algorithm"].get<std::string>();
  md << ", xtol_rel " << Sig(D(r["plan"]["main"]["xtol_rel"]), 2) << ", at most "
     << r["plan"]["main"]["max_evals"].get<long>() << " evaluations.\n\n";

  std::vector<std::vector<std::string>> rows;
  const auto& start = r["start"]["gains"];
  const auto& best = r["best"]["gains"];
  for (const auto& g : r["gains"]) {
    const std::string name = g;
    rows.push_back({"`" + name + "`", Num(D(start[name])), OptimisedCell(r, name),
                    "[" + Sig(D(r["bounds"][name]["lower"]), 3) + ", " + Sig(D(r["bounds"][name]["upper"]), 3) + "] " +
                        r["bounds"][name]["unit"].get<std::string>()});
  }
  md << MarkdownTable({"gain", "start (paper)", "optimised", "bounds"}, "lrrl", rows) << "\n";
  const std::string at = AtBounds(best, r["bounds"]);
  if (!at.empty()) md << "At a bound: " << at << ".\n\n";
  if (r.contains("widened_bounds"))
    for (const auto& w : r["widened_bounds"])
      md << "Widened (optimize.widen_bounds, round " << w["round"].get<long>() << "): " << w["gain"].get<std::string>()
         << "'s " << w["side"].get<std::string>() << " bound " << Num(D(w["from"])) << " → " << Num(D(w["to"])) << ".\n\n";

  rows.clear();
  for (auto it = r["improvement"].begin(); it != r["improvement"].end(); ++it) {
    const auto& v = it.value();
    const double r0 = D(v["rmse_rad"]["start"]) * 180 / 3.14159265358979323846;
    const double r1 = D(v["rmse_rad"]["best"]) * 180 / 3.14159265358979323846;
    rows.push_back({it.key() == "set" ? "**mean over the set**" : it.key(), Sig(r0, 4) + " → " + Sig(r1, 4),
                    Pct(D(v["rmse_rad"]["change_pct"])),
                    Sig(D(v["effort"]["start"]), 5) + " → " + Sig(D(v["effort"]["best"]), 5),
                    Pct(D(v["effort"]["change_pct"])),
                    Sig(D(v["tv_u"]["start"]), 4) + " → " + Sig(D(v["tv_u"]["best"]), 4), Pct(D(v["tv_u"]["change_pct"]))});
  }
  md << MarkdownTable({"scenario (mean over seeds)", "RMSE [deg]", "change", "effort [rad²/s³]", "change",
                       "TV of u [rad/s²]", "change"},
                      "lrrrrrr", rows)
     << "\n";
  MarginsTable(r, md);
  for (const auto& s : r["stages"])
    md << s["phase"].get<std::string>() << " " << s["algorithm"].get<std::string>() << ": "
       << s["result"].get<std::string>() << " after " << s["evaluations"].get<long>() << " evaluations in "
       << Sig(D(s["wall_time_s"]), 3) << " s. ";
  md << "In all " << r["evaluations"].get<long>() << " evaluations (" << r["simulations"].get<long>()
     << " simulations, " << r["failed_evaluations"].get<long>() << " with a failed simulation) in "
     << Sig(D(r["wall_time_s"]), 3) << " s on " << r["threads"].get<int>() << " threads: "
     << Sig(D(r["evaluations_per_second"]), 3) << " evaluations/s, " << Sig(D(r["simulations_per_second"]), 3)
     << " simulations/s.\n\n";
  if (figures) {
    md << "![convergence](" << dir << "/convergence.png)\n\n";
    for (size_t s = 0; s < r["scenarios"].size(); ++s) {
      const std::string name = r["scenarios"][s]["name"];
      md << "![" << name << "](" << dir << "/trajectories_" << name << ".png)\n\n";
    }
  }
}

// The least-RMSE feasible non-dominated point of a front, or null.
const json* LeastRmsePoint(const json& front) {
  const json* best = nullptr;
  for (const auto& pt : front["points"])
    if (pt["feasible"].get<bool>() && !pt["dominated"].get<bool>() &&
        (!best || D(pt["rmse_deg"]) < D((*best)["rmse_deg"])))
      best = &pt;
  return best;
}

// The least effort of a feasible point of the front with RMSE <= target [deg], or HUGE_VAL.
double CheapestWithin(const json& front, double target) {
  double e = HUGE_VAL;
  for (const auto& pt : front["points"])
    if (pt["feasible"].get<bool>() && D(pt["rmse_deg"]) <= target) e = std::min(e, D(pt["effort"]));
  return e;
}

// What the claim section compares: the two fronts, the paper's gains on
// them, their least-RMSE points, and the answer as the text builds it.
struct Claim {
  Claim(const json& pareto_json, const json& pid_front, const json& smc_front)
      : pareto(pareto_json), pid(pid_front), smc(smc_front) {
    const auto& ps = pid["start"];
    const auto& as = smc["start"];
    rp = D(ps["rmse_deg"]);
    ra = D(as["rmse_deg"]);
    ep = D(ps["effort"]);
    ea = D(as["effort"]);
    tp = D(ps["tv_u"]);
    ta = D(as["tv_u"]);
    lp = LeastRmsePoint(pid);
    la = LeastRmsePoint(smc);
  }

  const json& pareto;
  const json& pid;  // the PID's front
  const json& smc;  // the AISMC's front
  double rp, ra;    // RMSE [deg] of the paper's gains, PID and AISMC
  double ep, ea;    // their effort
  double tp, ta;    // their total variation of u
  const json* lp;   // the PID's least-RMSE point, or null
  const json* la;   // the AISMC's
  std::string verdict;
  std::string tail = "that advantage belongs to the two gain sets compared, not to the control laws";
};

void PaperGainsBullet(const Claim& c, std::ostringstream& md) {
  md << "The paper compares the controllers with its own gains (Table I) and finds the AISMC's RMSE lower. Over "
        "the front's scenario set ("
     << ScenarioNames(c.pid["scenarios"], " + ") << ", " << c.pid["seeds"].get<long>() << " noise seed(s) each, means over all runs):\n\n";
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
  const double rmse_pid = D((*c.lp)["rmse_deg"]), rmse_smc = D((*c.la)["rmse_deg"]);
  md << "- **Tuned, the least RMSE each reaches** within the bounds: PID " << Sig(rmse_pid, 4) << " deg at effort "
     << Sig(D((*c.lp)["effort"]), 5) << ", AISMC " << Sig(rmse_smc, 4) << " deg at effort "
     << Sig(D((*c.la)["effort"]), 5) << ": " << Sig(100 * (1 - rmse_pid / c.rp), 3) << " % below the paper's PID and "
     << Sig(100 * (1 - rmse_smc / c.ra), 3) << " % below the paper's AISMC; the two differ by "
     << Sig(100 * std::fabs(rmse_pid / rmse_smc - 1), 2) << " %.\n";
  const double target = 1.01 * std::min(rmse_pid, rmse_smc);
  const double cp = CheapestWithin(c.pid, target), ca = CheapestWithin(c.smc, target);
  md << "- **Within 1 % of that best RMSE** (" << Sig(target, 4) << " deg): the PID needs effort "
     << (std::isfinite(cp) ? Sig(cp, 5) : std::string("beyond its front")) << ", the AISMC "
     << (std::isfinite(ca) ? Sig(ca, 5) : std::string("beyond its front")) << " (points of the sweep).\n";
}

// The ratio PID RMSE / AISMC RMSE over the efforts both fronts cover.
struct EqualEffort {
  double lo = HUGE_VAL, hi = -HUGE_VAL;   // least and largest ratio
  double e_pid_best = 0, e_smc_best = 0;  // the efforts where they occur
  int pid_better = 0, smc_better = 0;     // efforts where the ratio is < 1, > 1
  int close = 0;                          // efforts where it is within 1 % of 1
  int n = 0;                              // efforts compared
  double smc_adv() const { return 100 * (1 - 1 / hi); }  // % of the PID's RMSE
  double pid_adv() const { return 100 * (1 - lo); }      // % of the AISMC's RMSE
};

EqualEffort CompareAtEqualEffort(const json& cmp) {
  EqualEffort q;
  for (const auto& row : cmp) {
    const double r = D(row["pid_rmse_deg"]) / D(row["aismc_rmse_deg"]);
    if (r < q.lo) {
      q.lo = r;
      q.e_pid_best = D(row["effort"]);
    }
    if (r > q.hi) {
      q.hi = r;
      q.e_smc_best = D(row["effort"]);
    }
    q.pid_better += r < 1;
    q.smc_better += r > 1;
    q.close += std::fabs(r - 1) < 0.01;
    ++q.n;
  }
  return q;
}

// An advantage at equal effort smaller than this share of the other's RMSE
// [%] is not called one in the verdict: the fronts' points are local optima
// of the sweep (a change in the last digits of the simulation can send a
// local search to another one), the noise seeds move each point too, and no
// engineer would choose a control law for a few per cent of RMSE.
constexpr double kMaterialPct = 5;

// The fronts cross: the text, and the verdict by how far each is ahead.
void CrossingFronts(const EqualEffort& q, Claim& c, std::ostringstream& md) {
  const double smc_adv = q.smc_adv(), pid_adv = q.pid_adv();
  md << "the fronts cross: the AISMC's RMSE is up to " << Sig(smc_adv, 2) << " % lower (at effort "
     << Sig(q.e_smc_best, 5) << "), the PID's up to " << Sig(pid_adv, 2) << " % lower (at effort "
     << Sig(q.e_pid_best, 5) << "); they are within 1 % of each other at " << q.close << " of the " << q.n
     << " efforts compared.\n";
  const std::string near = "at " + std::to_string(q.close) + " of the " + std::to_string(q.n) +
                           " efforts compared the two are within 1 % of each other";
  if (std::max(smc_adv, pid_adv) < kMaterialPct) {
    c.verdict = "**Not in any way that matters**: tuned on the same runs, the two controllers track equally well "
                "at equal effort, within " + Sig(std::max(smc_adv, pid_adv), 2) +
                " % of each other's RMSE (the AISMC slightly ahead at some efforts, the PID at others)";
  } else if (pid_adv >= kMaterialPct && smc_adv < kMaterialPct) {
    c.verdict = "**No**: tuned on the same runs, the AISMC is never more than " + Sig(smc_adv, 2) +
                " % better than the PID at equal effort, while the PID is up to " + Sig(pid_adv, 2) +
                " % better (at effort " + Sig(q.e_pid_best, 5) + "); " + near;
  } else if (smc_adv >= kMaterialPct && pid_adv < kMaterialPct) {
    c.verdict = "**Mostly yes**: tuned on the same runs, the AISMC is up to " + Sig(smc_adv, 2) +
                " % better than the PID at equal effort (at effort " + Sig(q.e_smc_best, 5) +
                "), the PID never more than " + Sig(pid_adv, 2) + " % better; " + near;
    c.tail = "tuned, the AISMC keeps part of it at some efforts";
  } else {
    c.verdict = "**It depends on the effort**: the AISMC is up to " + Sig(smc_adv, 2) +
                " % better at some efforts and the PID up to " + Sig(pid_adv, 2) + " % better at others; " + near;
    c.tail = "tuned, which controller is ahead depends on the effort";
  }
}

// The tuned fronts' RMSE at the efforts of the paper's gains.
void AtPaperEfforts(const Claim& c, std::ostringstream& md) {
  for (const auto& [who, e] : {std::pair<std::string, double>{"AISMC", c.ea}, {"PID", c.ep}}) {
    auto at = [e = e](const json& front, const json* best) {
      const double r = FrontRmseAt(front, e);
      if (std::isfinite(r)) return Sig(r, 4) + " deg";
      if (best && e > D((*best)["effort"]))
        return Sig(D((*best)["rmse_deg"]), 4) + " deg (its front ends at " + Sig(D((*best)["effort"]), 5) +
               ": more effort does not lower its RMSE)";
      return std::string("below its front");
    };
    md << "- At the effort of the paper's " << who << " (" << Sig(e, 5) << "): tuned PID " << at(c.pid, c.lp)
       << ", tuned AISMC " << at(c.smc, c.la) << "; the paper's " << who << ": " << Sig(who == "PID" ? c.rp : c.ra, 4)
       << " deg.\n";
  }
}

// One front ahead at every effort compared, by `range` % (at most `adv` %)
// of the other's RMSE: the end of the bullet and, when that is less than
// kMaterialPct, the verdict. Returns whether the advantage is one.
bool OneFrontAhead(const std::string& leader, const std::string& other, const std::string& range, double adv, Claim& c,
                   std::ostringstream& md) {
  md << "the " << leader << " tracks better at every effort: its RMSE is " << range << " % below the " << other
     << "'s.\n";
  if (adv >= kMaterialPct) return true;
  c.verdict = "**Not in any way that matters**: tuned on the same runs, the two controllers track equally well at "
              "equal effort; the " + leader + " is ahead at every effort compared, but by " + range + " % of the " +
              other + "'s RMSE, below the " + Sig(kMaterialPct, 2) +
              " % this report requires of an advantage: the points are local optima of the sweep, and the noise "
              "seeds move each of them (the per-seed ranges below)";
  return false;
}

// The comparison at equal effort; sets the verdict (and its tail) unless the fronts do not overlap.
void EqualEffortBullets(Claim& c, std::ostringstream& md) {
  const auto& cmp = c.pareto["equal_effort"];
  if (cmp.empty()) {
    md << "- **At equal effort:** the fronts do not overlap in effort, so no comparison at exactly equal effort "
          "exists within the bounds; see the figure.\n";
    return;
  }
  const EqualEffort q = CompareAtEqualEffort(cmp);
  const double e0 = D(cmp.front()["effort"]), e1 = D(cmp.back()["effort"]);
  md << "- **At equal effort**, over the range both fronts cover (" << Sig(e0, 5) << " to " << Sig(e1, 5)
     << "; table below), ";
  if (q.smc_better == q.n) {
    const std::string range = Sig(100 * (1 - 1 / q.lo), 2) + " to " + Sig(q.smc_adv(), 2);
    if (OneFrontAhead("AISMC", "PID", range, q.smc_adv(), c, md)) {
      c.verdict = "**Yes**: tuned on the same runs, the AISMC tracks better than the PID at equal effort, by " +
                  range + " % of the PID's RMSE";
      c.tail = "tuned, the AISMC keeps an advantage of " + range + " % at equal effort";
    }
  } else if (q.pid_better == q.n) {
    const std::string range = Sig(100 * (1 - q.hi), 2) + " to " + Sig(q.pid_adv(), 2);
    if (OneFrontAhead("PID", "AISMC", range, q.pid_adv(), c, md)) {
      c.verdict = "**No**: tuned on the same runs, the PID tracks at least as well as the AISMC at equal effort "
                  "(its RMSE is " + range + " % lower)";
    }
  } else {
    CrossingFronts(q, c, md);
  }
  AtPaperEfforts(c, md);
}

// What the tuning makes of the AISMC's law, at its least-RMSE gains.
void TuningRemark(const Claim& c, std::ostringstream& md) {
  if (!c.la) return;
  const auto& g = (*c.la)["gains"];
  std::string remark;
  if (g.contains("Gamma") && D(g["Gamma"]) >= 1)
    remark += "its boundary layer Gamma = " + Num(D(g["Gamma"])) +
              " rad/s is wide, so sat(s/Gamma) stays in its linear part most of the time and the law is close to "
              "a linear one, u = (-k2 e - k1 e' - (C/Gamma) s + phi_d'')/l";
  if (g.contains("gamma") && D(g["gamma"]) < 1e-3)
    remark += std::string(remark.empty() ? "its" : "; its") + " adaptation gain gamma = " + Num(D(g["gamma"])) +
              " switches the disturbance estimate off";
  if (!remark.empty())
    md << "- **What the tuning makes of the AISMC** (its least-RMSE gains): " << remark
       << ". The sliding-mode features the paper credits are not what makes it track well here.\n";
}

void BindingBounds(const Claim& c, std::ostringstream& md) {
  std::string b;
  if (c.lp) {
    const std::string x = AtBounds((*c.lp)["gains"], c.pid["bounds"]);
    if (!x.empty()) b += "PID: " + x;
  }
  if (c.la) {
    const std::string x = AtBounds((*c.la)["gains"], c.smc["bounds"]);
    if (!x.empty()) b += std::string(b.empty() ? "" : "; ") + "AISMC: " + x;
  }
  if (!b.empty())
    md << "- **Bounds that bind** at the least-RMSE gains (" << b
       << "): wider bounds might lower those RMSEs a little further; the default bounds and why: `tra optimize "
          "--help` and src/optimize/gains.cpp.\n";
}

void ChatteringBullet(const Claim& c, std::ostringstream& md) {
  const double tv_pid = c.lp ? D((*c.lp)["tv_u"]) : std::nan(""), tv_smc = c.la ? D((*c.la)["tv_u"]) : std::nan("");
  const bool both = tv_pid > c.tp && tv_smc > c.ta;
  md << (both ? "- **Chattering is the price of either optimum**: the least-RMSE gains raise"
              : "- **Chattering at the least-RMSE gains**: they change")
     << " the total variation of u (sensor noise passed to the actuator) from "
     << Sig(c.tp, 3) << " to " << (c.lp ? Sig(D((*c.lp)["tv_u"]), 3) : std::string("?")) << " for the PID and from "
     << Sig(c.ta, 3) << " to " << (c.la ? Sig(D((*c.la)["tv_u"]), 3) : std::string("?"))
     << " for the AISMC; the fronts weigh RMSE only (the optimised gains below also weigh TV(u): optimize.w_tv).\n";
  md << "\n";
}

void Answer(const Claim& c, std::ostringstream& md) {
  if (c.verdict.empty()) return;
  // The paper's Table I ("degrees", which look like radians): case 1 and case 2, PID then AISMC.
  const double t1 = 100 * (1 - 0.0230 / 0.0332), t2 = 100 * (1 - 0.0048 / 0.0207);
  md << "**Answer.** " << c.verdict << ". The paper's Table I shows the AISMC's RMSE " << Sig(t1, 2)
     << " % (case 1) and " << Sig(t2, 2) << " % (case 2) below the PID's, and with the paper's gains we find "
     << Sig(100 * (1 - c.ra / c.rp), 2) << " % over this set; " << c.tail << ".";
  md << " (Fronts of a derivative-free local search within the default bounds; see \"Reading the numbers\".)\n\n";
}

// The answer first: at equal effort, which controller tracks better?
void ClaimSection(const json& pareto, std::ostringstream& md) {
  md << "## The paper's claim: at equal effort, which controller tracks better?\n\n";
  const json* pid = FindFront(pareto, "pid");
  const json* smc = FindFront(pareto, "aismc");
  if (!pid || !smc) return;
  Claim c(pareto, *pid, *smc);
  PaperGainsBullet(c, md);
  LeastRmseBullets(c, md);
  EqualEffortBullets(c, md);
  TuningRemark(c, md);
  BindingBounds(c, md);
  ChatteringBullet(c, md);
  Answer(c, md);
}

// The performance target of the optimisation: 4 AISMC gains, case 1 + case 2,
// 4 seeds, LN_BOBYQA to xtol_rel 1e-4, in under 60 s; a paragraph if `r` is that run.
void PerformanceTarget(const json& r, std::ostringstream& md) {
  const bool target = r["controller"] == "aismc" && r["gains"].size() == 4 && r["scenarios"].size() == 2 &&
                      r["objective"]["samples"].get<long>() == 8 && r["plan"]["main"]["algorithm"] == "LN_BOBYQA" &&
                      D(r["plan"]["main"]["xtol_rel"]) == 1e-4;
  if (!target) return;
  const double t = D(r["wall_time_s"]);
  md << "**Performance target** (4 AISMC gains, case 1 + case 2, 4 seeds, LN_BOBYQA to xtol_rel 1e-4, under 60 s "
        "on the 2-core machine): this run took "
     << Sig(t, 3) << " s on " << r["threads"].get<int>() << " threads, "
     << (t < 60 ? "within the target." : "**over the target**.") << " One evaluation is "
     << r["objective"]["samples"].get<long>() << " simulations of 10 s at 1 kHz; "
     << Sig(D(r["simulations_per_second"]), 3) << " simulations/s.\n\n";
}

// A robust design's set-up and its wall time against the 5-minute target.
void RobustDesign(const json& r, std::ostringstream& md) {
  if (!r.contains("uncertain") || r["uncertain"].is_null()) return;
  const json& u = r["uncertain"];
  std::string method = "adams";  // result.json of a version that did not record it: CVODE was the default
  if (!r["scenarios"].empty() && r["scenarios"][0].contains("method"))
    method = r["scenarios"][0]["method"].get<std::string>();
  if (r.contains("crosscheck") && r["crosscheck"].is_object())
    method += std::string(" (checked against CVODE Adams on ") + std::to_string(r["crosscheck"]["samples"].size()) +
              " samples: RMSE within " + Significant(D(r["crosscheck"]["max_metric_difference"]["rmse_rad"]), 2) + " rad, " +
              (r["crosscheck"]["passed"].get<bool>() ? "passed" : "**FAILED**") + ")";
  std::string inputs;
  for (const auto& in : u["inputs"]) inputs += (inputs.empty() ? "" : ", ") + in["option"].get<std::string>();
  const double t = D(r["wall_time_s"]) + (r.contains("validation_wall_time_s") ? D(r["validation_wall_time_s"]) : 0.0);
  md << "**Robust design**: every evaluation simulates the gains on the same " << u["samples_per_scenario"].get<long>()
     << " " << u["sampling"].get<std::string>() << " samples of the uncertain inputs of `" << u["file"].get<std::string>()
     << "` (" << inputs << ") x " << r["scenarios"].size() << " scenarios x " << u["seeds_per_sample"].get<long>()
     << " noise seed(s) = " << r["objective"]["samples"].get<long>() << " simulations (common random numbers), sim.method = "
     << method << ". The whole run (global phase, polish, held-out check) took " << Sig(t, 3) << " s on "
     << r["threads"].get<int>() << " threads, " << (t < 300 ? "under" : "**over**") << " the 5-minute target.\n\n";
}

void OptimisedGains(const ReadmeInputs& in, std::ostringstream& md) {
  if (in.optimized.empty()) return;
  md << "## Optimised gains for the default scenario set\n\n";
  md << "Each controller tuned by `tra optimize` from the paper's gains (the command and every setting are in "
        "the folder's `optimize.ini` and `result.json`; `best.ini` is a study file for `tra simulate`, and "
        "`tra optimize DIR/optimize.ini --evaluate DIR/best.ini` prints the same J bit for bit).\n\n";
  for (const auto& [dir, r] : in.optimized) {
    OptimizedSection(md, dir, r, in.figures);
    RobustDesign(r, md);
    PerformanceTarget(r, md);
  }
}

// One front's table: the paper's gains, then every point of the sweep.
void FrontTable(const json& f, std::ostringstream& md, bool tv) {
  md << "### " << Label(f["controller"].get<std::string>()) << " (" << f["evaluations"].get<long>() << " evaluations, "
     << Sig(D(f["wall_time_s"]), 3) << " s on " << f["threads"].get<int>() << " threads)\n\n";
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"paper", "—", Sig(D(f["start"]["rmse_deg"]), 4), Sig(D(f["start"]["effort"]), 6),
                  Sig(D(f["start"]["tv_u"]), 4), GainsText(f["start"]["gains"]), ""});
  for (const auto& pt : f["points"]) {
    std::string status = pt["feasible"].get<bool>() ? (pt["dominated"].get<bool>() ? "dominated" : "") : "infeasible";
    std::string range = "—";
    if (pt.contains("rmse_deg_seed_range") && pt["rmse_deg_seed_range"][0].is_number())
      range = Sig(D(pt["rmse_deg_seed_range"][0]), 4) + " – " + Sig(D(pt["rmse_deg_seed_range"][1]), 4);
    rows.push_back({std::to_string(pt["point"].get<long>()) + " " + pt["kind"].get<std::string>(),
                    pt["kind"] == "epsilon" ? Sig(D(pt["epsilon"]), 6) : std::string("—"), Sig(D(pt["rmse_deg"]), 4),
                    range, Sig(D(pt["effort"]), 6), Sig(D(pt["tv_u"]), 4), GainsText(pt["gains"]), status});
  }
  rows.front().insert(rows.front().begin() + 3, "");
  md << MarkdownTable({"point", tv ? "TV(u) limit" : "effort limit", "RMSE [deg]", "per-seed RMSE range",
                       "effort", "TV of u", "gains", ""},
                      "lrrrrrll", rows)
     << "\n";
}

// pareto.trade of a pareto.json ("effort" for one written before the option).
bool TradesTv(const json& pareto) { return pareto.is_object() && pareto.value("trade", std::string("effort")) == "tv_u"; }

void FrontSection(const ReadmeInputs& in, std::ostringstream& md) {
  const json& p = in.pareto;
  const bool tv = TradesTv(p);
  md << (tv ? "## The RMSE–TV(u) front\n\n" : "## The RMSE–effort front\n\n");
  if (tv)
    md << "The horizontal axis is the mean total variation of u over the set: the sensor noise the loop passes to "
          "the actuator (chattering), which is what binds a tuned design (along the RMSE-effort fronts of "
          "reports/optimisation the effort moves by some per cent while TV(u) moves by a factor of several). Read a "
          "point as: the least RMSE these gains can reach with at most this much TV(u). The least-TV end minimises "
          "TV(u) alone and gives up tracking; no point of the sweep lies between it and the last constrained point, "
          "so at the low end of TV(u) the lines and the table below interpolate across that gap and are no "
          "estimate there.\n\n";
  md << "Method: " << p["method"].get<std::string>() << "; " << p["points_per_controller"].get<long>()
     << " points per controller, both ends included.";
  if (!p["fronts"].empty()) {
    const auto& f0 = p["fronts"][0];
    md << " Scenario set: " << ScenarioNames(f0["scenarios"], ", ") << " × " << f0["seeds"].get<long>() << " seed(s) per scenario. Constrained points: "
       << f0["algorithm"].get<std::string>() << "; the minimum-RMSE end: " << f0["unconstrained_algorithm"].get<std::string>()
       << ".";
  }
  md << "\n\n";
  if (in.figures) md << (tv ? "![RMSE against TV(u)](pareto.png)\n\n" : "![RMSE against effort](pareto.png)\n\n");
  for (const auto& f : p["fronts"]) FrontTable(f, md, tv);
  const char* key = tv ? "equal_tv_u" : "equal_effort";
  const char* axis = tv ? "tv_u" : "effort";
  if (p.contains(key) && !p[key].empty() && FindFront(p, "pid") && FindFront(p, "aismc")) {
    md << (tv ? "### At equal TV(u) (linear interpolation along each front)\n\n"
              : "### At equal effort (linear interpolation along each front)\n\n");
    std::vector<std::vector<std::string>> rows;
    for (const auto& row : p[key]) {
      const double a = D(row["pid_rmse_deg"]), b = D(row["aismc_rmse_deg"]);
      rows.push_back({Sig(D(row[axis]), 6), Sig(a, 4), Sig(b, 4), Sig(a / b, 4)});
    }
    md << MarkdownTable({tv ? "mean TV(u) [rad/s²]" : "mean effort [rad²/s³]", "PID RMSE [deg]", "AISMC RMSE [deg]",
                         "PID / AISMC"},
                        "rrrr", rows)
       << "\n";
  }
}

// The largest spread over the seeds of a front point, relative to its RMSE.
double LargestSeedSpread(const json& pareto) {
  double worst = 0;
  for (const auto& f : pareto["fronts"])
    for (const auto& pt : f["points"])
      if (pt.contains("rmse_deg_seed_range") && pt["rmse_deg_seed_range"][0].is_number() && D(pt["rmse_deg"]) > 0)
        worst = std::max(worst, (D(pt["rmse_deg_seed_range"][1]) - D(pt["rmse_deg_seed_range"][0])) / D(pt["rmse_deg"]));
  return worst;
}

void ReadingTheNumbers(const json& pareto, std::ostringstream& md) {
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
  const long seeds = pareto["fronts"].empty() ? 1 : pareto["fronts"][0].value("seeds", 1L);
  if (seeds <= 1)
    md << "- The fronts use one noise seed per scenario; a difference between them of a few per cent or less is "
          "within what other seeds could change (compare training and held-out J above) and is not a finding.\n";
  else
    md << "- The fronts use " << seeds << " noise seeds per scenario; each point is the mean over them, and the error "
          "bars (the table's per-seed range) show what the seeds alone move: up to "
       << Sig(100 * LargestSeedSpread(pareto), 2)
       << " % of a point's RMSE. A difference between the fronts smaller than that is not a finding.\n";
}

// One gain set's row for one controller of a held-out Monte Carlo summary.
struct HeldOutRow {
  std::string set, controller;
  double rmse_mean, rmse_p50, rmse_p95, fail, fail_lo, fail_hi, tv, effort;
};

std::vector<HeldOutRow> HeldOutRows(const ReadmeInputs& in) {
  std::vector<HeldOutRow> rows;
  for (const auto& [dir, s] : in.heldout)
    for (auto it = s["controllers"].begin(); it != s["controllers"].end(); ++it) {
      const json& c = it.value();
      const json& m = c["metrics"];
      rows.push_back({s["title"].get<std::string>(), it.key(), D(m["rmse_deg"]["mean"]), D(m["rmse_deg"]["p50"]),
                      D(m["rmse_deg"]["p95"]), D(c["failure"]["probability"]), D(c["failure"]["wilson95"][0]),
                      D(c["failure"]["wilson95"][1]), D(m["tv_u"]["mean"]), D(m["effort"]["mean"])});
    }
  return rows;
}

// The paired comparison of gain set `title` with the baseline for one
// controller (null if there is none: the baseline itself, or no comparison).
const json* PairedOf(const json& paired, const std::string& title, const std::string& controller) {
  if (!paired.is_object() || !paired.contains("sets")) return nullptr;
  for (const auto& set : paired["sets"])
    if (set["title"] == title && set["controllers"].contains(controller)) return &set["controllers"][controller];
  return nullptr;
}

// "1 run fails", "3 runs fail".
std::string Runs(long n) { return std::to_string(n) + (n == 1 ? " run fails" : " runs fail"); }

std::string PairedText(const json& p) {
  const auto& ci = p["rmse_diff_ci95_deg"];
  return std::string(D(p["rmse_diff_mean_deg"]) >= 0 ? "+" : "") + Sig(D(p["rmse_diff_mean_deg"]), 3) + " deg [" +
         Sig(D(ci[0]), 3) + ", " + Sig(D(ci[1]), 3) + "]";
}

// Per controller, the gain set to take, against the baseline (the first
// folder, the paper's gains), run by run on the held-out set: a gain set
// other than the baseline qualifies when its paired RMSE difference has a
// 95 % interval below zero, it does not lose control significantly more
// often (exact McNemar, 5 %), and its mean TV(u) is at most twice the
// baseline's; the qualifying set with the least median RMSE is taken, and
// the baseline when none qualifies. Without a paired comparison: the least
// loss-of-control probability, then the least median RMSE.
void Recommendation(const std::vector<HeldOutRow>& rows, const json& paired, std::ostringstream& md) {
  const std::string baseline = paired.is_object() ? paired.value("baseline_title", std::string()) : std::string();
  for (const std::string controller : {"pid", "aismc"}) {
    const HeldOutRow* base = nullptr;
    for (const auto& r : rows)
      if (r.controller == controller && r.set == baseline) base = &r;
    if (!base) {
      const HeldOutRow* safest = nullptr;
      for (const auto& r : rows)
        if (r.controller == controller && (!safest || r.fail < safest->fail ||
                                            (r.fail == safest->fail && r.rmse_p50 < safest->rmse_p50)))
          safest = &r;
      if (safest)
        md << "- **" << Label(controller) << ": take the " << safest->set << "**: the least loss of control, "
           << Sig(100 * safest->fail, 3) << " %, and median RMSE " << Sig(safest->rmse_p50, 4) << " deg.\n";
      continue;
    }
    const HeldOutRow* pick = nullptr;
    const json* pick_paired = nullptr;
    std::vector<std::string> refused;
    for (const auto& r : rows) {
      if (r.controller != controller || &r == base) continue;
      const json* p = PairedOf(paired, r.set, controller);
      if (!p) continue;
      std::string why;
      if (!(*p)["rmse_improved"].get<bool>()) why = "its RMSE change " + PairedText(*p) + " does not exclude zero";
      else if ((*p)["loss_of_control_worse"].get<bool>())
        why = "it loses control in " + std::to_string((*p)["fail_only_set"].get<long>()) + " runs the " + base->set +
              " hold, they in " + std::to_string((*p)["fail_only_baseline"].get<long>()) + " it holds (McNemar p = " +
              Sig(D((*p)["mcnemar_p"]), 2) + ")";
      else if (r.tv > 2 * base->tv)
        why = "its mean TV(u) is " + Sig(r.tv / base->tv, 3) + " x the " + base->set + "' (chattering)";
      if (!why.empty()) {
        refused.push_back("the " + r.set + ": " + why);
        continue;
      }
      if (!pick || r.rmse_p50 < pick->rmse_p50) pick = &r, pick_paired = p;
    }
    md << "- **" << Label(controller) << ": take the " << (pick ? pick->set : base->set) << "**";
    if (pick) {
      md << ": against the " << base->set << ", run by run on the " << (*pick_paired)["pairs"].get<long>()
         << " held-out runs, RMSE " << PairedText(*pick_paired) << " (lower in " << (*pick_paired)["better_runs"].get<long>()
         << " runs, higher in " << (*pick_paired)["worse_runs"].get<long>() << "); loss of control "
         << Sig(100 * pick->fail, 3) << " % against " << Sig(100 * base->fail, 3) << " % (" 
         << Runs((*pick_paired)["fail_only_set"].get<long>()) << " with these gains only, "
         << (*pick_paired)["fail_only_baseline"].get<long>() << " with the " << base->set << " only; McNemar p = "
         << Sig(D((*pick_paired)["mcnemar_p"]), 2) << "); mean TV(u) " << Sig(pick->tv, 4) << ", "
         << Sig(pick->tv / base->tv, 3) << " x the " << base->set << "'.";
    } else {
      md << ": no other gain set improves on them with an interval that excludes zero.";
    }
    if (!refused.empty()) {
      md << " Not taken: ";
      for (size_t i = 0; i < refused.size(); ++i) md << (i ? "; " : "") << refused[i];
      md << ".";
    }
    md << "\n";
  }
  if (!baseline.empty())
    md << "\nThe rule: a gain set replaces the " << baseline << " only when, run by run on these held-out samples, "
          "its RMSE change has a 95 % interval below zero, it does not lose control significantly more often (exact "
          "McNemar test at 5 % on the runs that fail under one set only) and its mean TV(u) is at most twice theirs "
          "(gains that chatter wear the actuator and pass the sensor noise to it); among those, the least median "
          "RMSE.\n\n";
  else
    md << "\nThe rule: the least loss-of-control probability, then the least median RMSE.\n\n";
}

void HeldOutSection(const ReadmeInputs& in, std::ostringstream& md) {
  if (in.heldout.empty()) return;
  const json& first = in.heldout.front().second;
  md << "## Which gains to take: every gain set on one held-out Monte Carlo set\n\n";
  md << "Each gain set simulated by `tra montecarlo` on the same " << first["runs"].get<long>()
     << " samples of the uncertainty set of `" << first["study"]["study_file"].get<std::string>() << "` (mc.seed "
     << first["study"]["seed"].get<long>() << ", " << first["study"]["sampling"].get<std::string>()
     << " sampling; no optimisation saw these samples or their noise). Loss of control: a run that fails "
     << "mc.fail_if = ";
  std::string clauses;
  for (const auto& c : first["study"]["fail_if"]) clauses += (clauses.empty() ? "" : ", ") + c.get<std::string>();
  md << "`" << clauses << "` or does not complete; its probability with the Wilson 95 % interval.\n\n";
  const std::vector<HeldOutRow> rows = HeldOutRows(in);
  std::vector<std::vector<std::string>> table;
  for (const auto& r : rows)
    table.push_back({r.set, Label(r.controller), Sig(r.rmse_mean, 4), Sig(r.rmse_p50, 4), Sig(r.rmse_p95, 4),
                     Sig(100 * r.fail, 3) + " % [" + Sig(100 * r.fail_lo, 3) + ", " + Sig(100 * r.fail_hi, 3) + "]",
                     Sig(r.tv, 4), Sig(r.effort, 5)});
  md << MarkdownTable({"gain set", "controller", "RMSE mean [deg]", "RMSE median", "RMSE p95", "loss of control",
                       "TV(u) mean [rad/s²]", "effort mean [rad²/s³]"},
                      "llrrrrrr", table)
     << "\n";
  for (const auto& [dir, s] : in.heldout) md << "- " << s["title"].get<std::string>() << ": `" << dir << "/`\n";
  md << "\n";
  const json& paired = in.heldout_paired;
  if (paired.is_object() && paired.contains("sets") && !paired["sets"].empty()) {
    md << "Run by run against the " << paired["baseline_title"].get<std::string>() << " (`" << paired["baseline"].get<std::string>()
       << "/`): run i of every folder is the same plant and noise, so the difference d = RMSE(set) - RMSE("
       << paired["baseline_title"].get<std::string>() << ") cancels the spread between samples that dominates the "
          "means above. Mean of d over the runs both completed with its 95 % bootstrap interval; loss of control "
          "by the runs that fail under one set only, with the exact McNemar test (in pareto.json, `heldout_paired`).\n\n";
    std::vector<std::vector<std::string>> ptable;
    for (const auto& set : paired["sets"])
      for (const std::string controller : {"pid", "aismc"}) {
        if (!set["controllers"].contains(controller)) continue;
        const json& p = set["controllers"][controller];
        ptable.push_back({set["title"].get<std::string>(), Label(controller), std::to_string(p["pairs"].get<long>()),
                          PairedText(p) + (p["rmse_improved"].get<bool>() ? " **lower**" : ""),
                          std::to_string(p["better_runs"].get<long>()) + " / " + std::to_string(p["worse_runs"].get<long>()),
                          std::to_string(p["fail_only_set"].get<long>()) + " / " +
                              std::to_string(p["fail_only_baseline"].get<long>()),
                          Sig(D(p["mcnemar_p"]), 2)});
      }
    md << MarkdownTable({"gain set", "controller", "pairs", "RMSE change d [95 % CI]", "runs lower / higher",
                         "fail with this set only / baseline only", "McNemar p"},
                        "llrrrrr", ptable)
       << "\n";
  }
  Recommendation(rows, paired, md);
}

}  // namespace

std::string OptimisationReadme(const ReadmeInputs& in) {
  std::ostringstream md;
  const bool tv = TradesTv(in.pareto);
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
