// The Markdown of the calibration section: every number from the fits, the
// re-run of the fitted set and the coverage check.
#include <algorithm>
#include <cmath>

#include "base/format.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "model/options.hpp"
#include "model/plant.hpp"
#include "paper/analysis.hpp"
#include "paper/calibration.hpp"
#include "paper/markdown.hpp"
#include "paper/reproduce.hpp"

namespace tra::paper {
namespace {

const fit::CombinationFit& Best(const CalibrationFit& f) { return f.outcome.Best(); }

// The combination of a fit with the other sign of phi(0) than the best.
const fit::CombinationFit& Other(const CalibrationFit& f) {
  return f.outcome.combinations[f.outcome.best == 0 ? 1 : 0];
}

std::string Sign(const fit::CombinationFit& c) { return c.assignment.front().second; }

// "not identifiable (why, in short)".
std::string WhyNot(const fit::ParameterStats& s) {
  if (s.reason.find("svd_tol") != std::string::npos) return "not identifiable: along a vanishing singular value";
  if (s.reason.find("no degree of freedom") != std::string::npos || s.reason.find("misfit leaves") != std::string::npos)
    return "no interval: no degree of freedom is left to scale it by χ²/dof";
  return "not identifiable: " + s.reason;
}

// The interval column: the interval (its method when a profile) and, when not identifiable, why.
std::string IntervalText(const fit::ParameterStats& s) {
  if (!std::isfinite(s.lower95) || !std::isfinite(s.upper95)) return WhyNot(s);
  std::string text = "[" + Sig(s.lower95, 4) + ", " + Sig(s.upper95, 4) + "]";
  if (s.method == "profile") text += " (profile)";
  return s.identifiable ? text : text + "; " + WhyNot(s);
}

// The fitted value of a target: the CVODE re-run of the fitted set, or (case2_deg) the fit's own.
double FittedTarget(const Calibration& c, const CalibrationFit& f, size_t t) {
  const fit::Target& target = f.study.problem.targets[t];
  if (f.id == "case2_deg") return Best(f).Best().at.simulated[t];
  const int controller = target.key.find(".pid.") != std::string::npos ? 0 : 1;
  return RunMetric(c.Reproduced(f.case_index, controller), target.metric);
}

double Residual(const Calibration& c, const CalibrationFit& f, size_t t) {
  const fit::Target& target = f.study.problem.targets[t];
  return (FittedTarget(c, f, t) - target.value) / target.sigma;
}

void ParameterRows(const CalibrationFit& f, std::vector<std::vector<std::string>>& rows) {
  const fit::CombinationFit& best = Best(f);
  rows.push_back({f.title, "`sim.phi0_deg` [deg]", "-10", Sign(best),
                  "enumerated: χ² = " + Sig(best.cost(), 4) + " (" + Sign(Other(f)) + ": " + Sig(Other(f).cost(), 4) +
                  ")",
                  "-10 \\| 10"});
  const auto& parameters = f.study.problem.parameters;
  for (size_t j = 0; j < parameters.size(); ++j) {
    const fit::Parameter& p = parameters[j];
    const fit::ParameterStats& s = best.Best().analysis.parameters[j];
    std::string names;
    for (const std::string& o : p.options) names += (names.empty() ? "" : " = ") + ("`" + o + "`");
    rows.push_back({"", names + " [" + p.unit + "]", Sig(p.start, 4), Sig(s.value, 4),
                    IntervalText(s),
                    "[" + FormatDouble(p.lower) + ", " + FormatDouble(p.upper) + "]"});
  }
}

void TargetRows(const Calibration& c, const CalibrationFit& f, std::vector<std::vector<std::string>>& rows) {
  const auto& targets = f.study.problem.targets;
  for (size_t t = 0; t < targets.size(); ++t) {
    const fit::CombinationFit& best = Best(f);
    const size_t at = f.study.problem.residual_count() - targets.size() + t;
    rows.push_back({t == 0 ? f.title : "", "`" + targets[t].key.substr(6) + "`", Sig(targets[t].value, 3),
                    Sig(targets[t].sigma, 3), best.at_start.ok ? Sig(best.at_start.simulated[at], 4) : "n/a",
                    Sig(FittedTarget(c, f, t), 4), Fixed(Residual(c, f, t), 1)});
  }
}

// "a" or "a to b" over the fits' values of an option.
std::string Span(const Calibration& c, long fit::FitOptions::*field, const std::string& joiner) {
  long lo = 0, hi = 0;
  for (const CalibrationFit& f : c.fits) {
    const long v = f.study.setup.options.*field;
    lo = lo == 0 ? v : std::min(lo, v);
    hi = std::max(hi, v);
  }
  return lo == hi ? std::to_string(lo) : std::to_string(lo) + joiner + std::to_string(hi);
}

std::string Introduction(const Calibration& c) {
  return "The paper gives no J_m, no friction coefficient and no cosine for Case 2, and two signs for φ(0) "
         "(−10 deg in section IV.A, +10 deg in eq. 26). `tra fit` fits them to what the paper reports: Table I's "
         "RMSE values and the two PID overshoots its text describes, Case 1's \"about 60 % at 3-5 s\" "
         "(`overshoot_pct`) and Case 2's \"about 35 %\", read as the largest |φ − φ_d| after t = " +
         FormatDouble(kWindowStart) + " s in % of the cosine's amplitude (`peak_error_pct`). Each target's sigma "
         "is 5 % of its value for an RMSE (a tolerance for a model that is not the paper's, not the print's "
         "three digits) and 10 percentage points for an \"about\"; χ² says how far from each other the targets "
         "are, and the intervals take the sigmas as given only when χ² shows no misfit (below). The sign of φ(0) is enumerated (each sign fitted, the "
         "lower χ² kept); the cosine is offset + amplitude cos(ω t + phase) (`reference.phase_deg`) with ω kept "
         "at 1 rad/s; mu_k and mu_s are one parameter (`mass.mu_k+mass.mu_s`).\n\n"
         "Each fit is a `tra fit` study written into `calibration/` with its results (`calibration/ID.json`: "
         "every start, the singular values, covariance and correlation); `build/src/tra fit "
         "reports/paper/calibration/case1_rad.ini --out DIR` repeats one, and `" + std::string(kRegenerateCommand) +
         "` regenerates the whole section. So that `tra reproduce` stays quick the fits are small (" +
         Span(c, &fit::FitOptions::starts, " or ") + " starts, the study's values then Sobol points of the box, "
         "of at most " + Span(c, &fit::FitOptions::max_evals, " to ") + " evaluations each, LN_BOBYQA; the stop "
         "reasons are below) "
         "and integrate with `sim.method=dopri5` (a fifth of CVODE's time, within 1e-9 rad of the reference "
         "solution in `tests/sim/accuracy_test.cpp`); the fitted set is then re-run with the studies' CVODE, "
         "and the \"fitted\" column of the targets is that re-run.\n\n"
         "Three fits: **Case 1** (J_m and mu to Case 1's RMSE values and overshoot), **Case 2** (the cosine's "
         "amplitude, phase and offset to Case 2's, with J_m and mu from Case 1), and **Case 2 in degrees** "
         "(the same, to Table I's Case 2 values read as printed).";
}

// Why Case 1 is not fitted in degrees: the bound of difference 1 at the lightest J_m of the box.
std::string DegreesExcluded(const Calibration& c, const Cases& cases) {
  Params p = cases[0];
  p.mass.J_m = c.Fit("case1_rad").study.problem.parameters[0].lower;  // the largest f_r: the lowest bound
  const double bound = RadToDeg(RmseLowerBound(p));
  const double paper = std::max(kPaperRmse[0][0], kPaperRmse[0][1]);
  if (bound <= paper) return " Case 1 could be fitted in degrees too, but is not.";
  return " Case 1 is not fitted in degrees: with J_m at the box's lower bound (" + FormatDouble(p.mass.J_m) +
         " kg m², the largest f_r and so the lowest bound) the bound of difference 1 is " + Sig(bound, 4) +
         " deg, above both of its values (" + Sig(kPaperRmse[0][0], 3) + " and " + Sig(kPaperRmse[0][1], 3) +
         "), and φ(0) = +10 deg only makes e(0) larger.";
}

// The misfit test of each fit's best minimum, stated before its numbers.
std::string Misfit(const Calibration& c) {
  std::vector<std::string> items;
  bool any = false;
  for (const CalibrationFit& f : c.fits) {
    const fit::Analysis& a = Best(f).Best().analysis;
    const long d = std::max(a.dof, 1L);
    std::string item = f.title + ": χ² = " + Sig(a.chi2, 4) + " over " + std::to_string(a.dof) +
                       " degree(s) of freedom (χ²/" + std::to_string(d) + " = " +
                       Sig(a.chi2 / static_cast<double>(d), 4) + " against " + Sig(a.misfit_threshold, 4) + ")";
    if (a.misfit) {
      any = true;
      item += a.scale == "scaled" ? ", a misfit: its intervals are scaled by s² = χ²/dof = " + Sig(a.residual_variance, 4) +
                                        " with Student's t at " + std::to_string(a.dof) + " degree(s) of freedom"
                                  : ", a misfit with no degree of freedom left: no interval is given";
    } else {
      item += ", no misfit: the sigmas are taken as given";
    }
    items.push_back(item);
  }
  return std::string("**Misfit first.** With the sigmas given, χ² tests each fit: χ²/d above the 99.9 % point of "
                     "χ²_d/d (d = max(dof, 1)) is a misfit, the targets further from the fitted model than their "
                     "sigmas allow, and its intervals are then scaled by s² = χ²/dof (or refused at 0 degrees of "
                     "freedom) instead of being given at s² = 1. ") +
         Join(items, "; ") + "." +
         (any ? " The targets do not agree with each other within their sigmas under this model: the intervals "
                "below say how far the options can move for a fit that is equally poor, not where the paper's "
                "values lie."
              : "") +
         "\n\n";
}

// How far a fit's answer moved at twice its budget.
std::string Moved(const CalibrationFit& f) {
  const fit::CombinationFit& a = f.outcome.Best();
  const fit::CombinationFit& b = f.twice.Best();
  double largest = 0;
  std::string which;
  const auto& parameters = f.study.problem.parameters;
  for (size_t j = 0; j < parameters.size(); ++j) {
    const double m = std::fabs(b.x()[j] - a.x()[j]) / parameters[j].range();
    if (m >= largest) largest = m, which = parameters[j].name;
  }
  return (Sign(a) == Sign(b) ? "same sign" : "**the sign changes**") + std::string(", χ² ") + Sig(a.cost(), 4) +
         " → " + Sig(b.cost(), 4) + " (" + Sig(b.cost() - a.cost(), 3) + "), largest move `" + which + "` " +
         Sig(100 * largest, 2) + " % of its range";
}

// Whether a fit's best sign is told from the other at a budget: no rival of the other sign.
bool SignDecided(const fit::FitOutcome& o) {
  for (const fit::Rival& r : o.uniqueness.rivals)
    if (Sign(o.combinations[r.combination]) != Sign(o.Best())) return false;
  return true;
}

void BudgetRow(const CalibrationFit& f, const fit::FitOutcome& o, long starts, long evals,
               std::vector<std::vector<std::string>>& rows) {
  const fit::CombinationFit& best = o.Best();
  const fit::CombinationFit& other = o.combinations[o.best == 0 ? 1 : 0];
  std::vector<std::string> values;
  const auto& parameters = f.study.problem.parameters;
  for (size_t j = 0; j < parameters.size(); ++j) values.push_back(Sig(best.x()[j], 4));
  std::vector<std::string> rivals;
  for (const fit::Rival& r : o.uniqueness.rivals)
    rivals.push_back("φ(0) = " + Sign(o.combinations[r.combination]) + ", χ² " +
                     Sig(o.combinations[r.combination].minima[r.minimum].cost(), 4));
  rows.push_back({f.title, std::to_string(starts) + " × " + std::to_string(evals), Sign(best),
                  Sig(best.cost(), 4) + " (" + Sign(other) + ": " + Sig(other.cost(), 4) + ")", Join(values),
                  o.uniqueness.unique ? "unique"
                                      : "**not unique**: " + Join(rivals) + " within 3.84 s² = " +
                                            Sig(fit::kChi2One95 * o.uniqueness.scale, 4) + " of it"});
}

std::string Budgets(const Calibration& c) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> moved;
  bool sign_changed = false;
  std::vector<std::string> undecided;
  for (const CalibrationFit& f : c.fits) {
    if (!SignDecided(f.outcome) || !SignDecided(f.twice))
      undecided.push_back(f.title + (SignDecided(f.outcome) ? " (at twice the budget)"
                                     : SignDecided(f.twice) ? " (at the committed budget)" : " (at both budgets)"));
    const fit::FitOptions& o = f.study.setup.options;
    BudgetRow(f, f.outcome, o.starts, o.max_evals, rows);
    BudgetRow(f, f.twice, 2 * o.starts, 2 * o.max_evals, rows);
    moved.push_back(f.title + ": " + Moved(f));
    sign_changed = sign_changed || Sign(f.outcome.Best()) != Sign(f.twice.Best());
  }
  return "**The budget.** Every fit again at twice its budget (twice the starts, each of twice the evaluations; "
         "Case 2's fits keep Case 1's mass from the committed budget), to show how much its conclusions depend "
         "on it (the parameters in the order of the table above; unique: no other minimum within "
         "χ²₁(0.95) = 3.84 s² of the best, the minima found by the starts):\n\n" +
         MarkdownTable({"fit", "starts × evaluations", "φ(0)", "χ² (other sign)", "fitted", "minimum"}, "lrlrll",
                       rows) +
         "\nHow much moved: " + Join(moved, "; ") + ". " +
         (sign_changed ? "A preferred sign that changes with the budget is not a conclusion of these fits. "
                       : "The preferred signs are the same at both budgets. ") +
         (undecided.empty() ? std::string("Each is decided: the other sign's χ² is more than 3.84 s² higher.")
                            : "The data do not decide the sign of φ(0) in " + Join(undecided, "; ") +
                                  ": the other sign's χ² lies within 3.84 s² of the best (with the misfit's scale "
                                  "s² = χ²/dof where there is one), so that preference is not a finding.") +
         " The χ² values and fitted values are the best found at each budget, not proven minima.\n\n";
}

// Targets matched within 2 sigma, and the others with their residuals.
std::string Matches(const Calibration& c, const CalibrationFit& f) {
  std::vector<std::string> in, out;
  for (size_t t = 0; t < f.study.problem.targets.size(); ++t) {
    const std::string name = "`" + f.study.problem.targets[t].key.substr(6) + "`";
    const double r = Residual(c, f, t);
    (std::fabs(r) <= 2 ? in : out).push_back(name + (std::fabs(r) <= 2 ? "" : " (" + Fixed(r, 1) + " σ)"));
  }
  return "within 2 σ: " + (in.empty() ? std::string("none") : Join(in)) + "; further: " +
         (out.empty() ? std::string("none") : Join(out));
}

std::string CaseOneReading(const Calibration& c) {
  const CalibrationFit& f = c.Fit("case1_rad");
  const Run& smc = c.Reproduced(0, 1);
  const double e0 = std::fabs(smc.params.sim.phi0_deg - ReferenceAtZeroDeg(smc.params));
  const double transient = SlidingTransientRmse(smc.params);
  const double needed = e0 * kPaperRmse[0][1] / transient;
  const Params& p = smc.params;
  std::string md = "**Case 1.** φ(0) = " + Sign(Best(f)) + " deg fits better (χ² " + Sig(Best(f).cost(), 4) +
                   " against " + Sig(Other(f).cost(), 4) + "); " + Matches(c, f) + ". ";
  md += "The AISMC's RMSE is the transient its sliding surface prescribes (difference 2): e'' + k1 e' + k2 e = 0 "
        "from e(0) gives " + Sig(transient, 4) + " rad for |e(0)| = " + Sig(e0, 4) +
        " deg, whatever J_m and mu, against " +
        Sig(smc.result.metrics.rmse_rad, 4) +
        " rad in the run. That transient is proportional to e(0), so the paper's " +
        Sig(kPaperRmse[0][1], 3) + " rad needs |e(0)| ≈ " + Sig(needed, 3) + " deg, i.e. φ(0) ≈ " +
        Sig(p.reference.value_deg - needed, 3) + " or " + Sig(p.reference.value_deg + needed, 3) +
        " deg: neither −10 nor +10. ";
  const size_t overshoot = 2, aismc = 1;  // the order of case1_rad's targets
  md += "The PID's overshoot is " + Sig(RunMetric(c.Reproduced(0, 0), "overshoot_pct"), 3) + " % with φ(0) = " +
        Sign(Best(f)) + " deg; at the other sign's optimum (φ(0) = " + Sign(Other(f)) + " deg, J_m = " +
        Sig(Other(f).x()[0], 4) + ") it is " + Sig(Other(f).Best().at.simulated[overshoot], 3) +
        " % and the AISMC's RMSE " + Sig(Other(f).Best().at.simulated[aismc], 4) +
        " rad: no sign gives both the paper's overshoot and its AISMC RMSE.\n\n";
  return md;
}

// The AISMC's Case 2 run started on its reference (the robustness table's last row), or null.
const Run* OnReference(const ReportData& d) {
  for (size_t i = 0; i < d.readings.size(); ++i)
    if (d.readings[i].id == "phi0_on_reference") return d.reading_runs[i][1][1];
  return nullptr;
}

std::string CaseTwoReading(const Calibration& c, const ReportData& data) {
  const CalibrationFit& f = c.Fit("case2_rad");
  const Params& p = c.Reproduced(1, 1).params;
  const double phi_d0 = ReferenceAtZeroDeg(p);
  std::string md = "**Case 2.** φ(0) = " + Sign(Best(f)) + " deg fits better (χ² " + Sig(Best(f).cost(), 4) +
                   " against " + Sig(Other(f).cost(), 4) + "); " + Matches(c, f) +
                   ". The fitted cosine starts at φ_d(0) = " +
                   Sig(phi_d0, 4) + " deg, so e(0) = " + Sig(p.sim.phi0_deg - phi_d0, 4) + " deg (docs/model.md's Case 2: " +
                   Sig(data.cases[1].sim.phi0_deg - ReferenceAtZeroDeg(data.cases[1]), 4) + " deg), and φ_d'(0) = " +
                   Sig(RadToDeg(EvaluateReference(p.reference, 0.0).phi_d_dot), 4) + " deg/s. ";
  const CalibrationFit& d = c.Fit("case2_deg");
  const size_t smc = 1;  // the order of case2_deg's targets: pid, aismc
  md += "**Case 2 in degrees**: the best fit (φ(0) = " + Sign(Best(d)) + " deg, χ² " + Sig(Best(d).cost(), 4) +
        ") reaches an AISMC RMSE of " + Sig(Best(d).Best().at.simulated[smc], 4) + " deg against the paper's " +
        Sig(kPaperRmse[1][1], 3) + " and a PID RMSE of " + Sig(Best(d).Best().at.simulated[0], 4) + " deg against " +
        Sig(kPaperRmse[1][0], 3) + "; " + Matches(c, d) + ". ";
  const Run* floor = OnReference(data);
  if (floor && floor->result.metrics.rmse_deg > kPaperRmse[1][1])
    md += "Started exactly on its reference, the AISMC's Case 2 RMSE is still " +
          Sig(floor->result.metrics.rmse_deg, 4) +
          " deg (robustness table, last row), " +
          Sig(floor->result.metrics.rmse_deg / kPaperRmse[1][1], 3) + " times the paper's " + Sig(kPaperRmse[1][1], 3) +
          ": no cosine brings it to Table I's value read as degrees.";
  return md + "\n\n";
}

// How the local fits of each fit's best sign stopped, and the conditioning of its Jacobian.
std::string Convergence(const Calibration& c) {
  std::vector<std::string> items;
  for (const CalibrationFit& f : c.fits) {
    std::vector<std::string> stops;
    for (const fit::StartResult& s : Best(f).starts)
      stops.push_back(s.stop + " after " + std::to_string(s.evaluations));
    const double cond = Best(f).Best().analysis.condition_number;
    items.push_back(f.title + ": " + Join(stops) + " evaluations, condition number " +
                    (std::isfinite(cond) ? Sig(cond, 3) : std::string("infinite (fewer targets than parameters)")));
  }
  return "**Convergence** (the local fits of the best sign, and the condition number of the range-scaled "
         "Jacobian at its optimum): " + Join(items, "; ") + ". A fit stopped by MAXEVAL_REACHED is near, not at, "
         "its local optimum, and different starts reaching different costs mean several local optima: its "
         "values are the best found, not proven best.\n\n";
}

// The target of a fit furthest from the paper.
size_t Worst(const Calibration& c, const CalibrationFit& f) {
  size_t worst = 0;
  for (size_t t = 1; t < f.study.problem.targets.size(); ++t)
    if (std::fabs(Residual(c, f, t)) > std::fabs(Residual(c, f, worst))) worst = t;
  return worst;
}

std::string WorstText(const Calibration& c, const CalibrationFit& f) {
  const size_t w = Worst(c, f);
  return "`" + f.study.problem.targets[w].key.substr(6) + "` at " + Fixed(Residual(c, f, w), 1) + " σ";
}

// What the paper most likely simulated, in one paragraph.
std::string Verdict(const Calibration& c) {
  const CalibrationFit& one = c.Fit("case1_rad");
  const CalibrationFit& two = c.Fit("case2_rad");
  const fit::ParameterStats& j_m = Best(one).Best().analysis.parameters[0];
  const Params& p2 = c.Reproduced(1, 1).params;
  const bool radians = Best(c.Fit("case2_deg")).cost() > Best(two).cost();
  std::string md = std::string("**Most likely**, of the readings fitted: Table I in ") +
                   (radians ? "radians" : "degrees") + "; Case 1 from φ(0) = " +
                   Sign(Best(one)) + " deg with J_m ≈ " + Sig(j_m.value, 3) +
                   (j_m.identifiable ? " kg m² (95 %: " + Sig(j_m.lower95, 3) + " to " + Sig(j_m.upper95, 3) + ")"
                    : " kg m²") +
                   "; Case 2 from φ(0) = " + Sign(Best(two)) + " deg with a cosine that starts " +
                   Sig(std::fabs(p2.sim.phi0_deg - ReferenceAtZeroDeg(p2)), 3) + " deg from φ(0)" +
                   (Sign(Best(one)) == Sign(Best(two)) ? "" : " (the two cases prefer different signs)") + ". ";
  for (const CalibrationFit* f : {&one, &two})
    if (!SignDecided(f->outcome) || !SignDecided(f->twice))
      md += f->title + ": the sign of φ(0) is not decided by the data (the budget table below). ";
  const bool matched = std::fabs(Residual(c, one, Worst(c, one))) <= 2 && std::fabs(Residual(c, two, Worst(c, two))) <= 2;
  if (matched) return md + "The fitted set reproduces every target within 2 σ.\n\n";
  md += "No set of these options reproduces every number the paper gives: the furthest targets are " +
        WorstText(c, one) + " (Case 1) and " + WorstText(c, two) + " (Case 2): the paper's runs differ from this "
        "model in something the fitted options cannot express" +
        (std::fabs(Residual(c, one, 1)) > 2 ? " (in Case 1 the initial error, as the AISMC's transient shows)" : "") +
        ".\n\n";
  return md;
}

// Parameters no fit could identify, by fit.
std::string Unidentified(const Calibration& c) {
  std::vector<std::string> items;
  for (const CalibrationFit& f : c.fits) {
    const auto& parameters = f.study.problem.parameters;
    for (size_t j = 0; j < parameters.size(); ++j)
      if (!Best(f).Best().analysis.parameters[j].identifiable)
        items.push_back("`" + parameters[j].name + "` (" + f.title + ")");
  }
  if (items.empty()) return "Every fitted parameter is identified by its targets.\n\n";
  return "**Not identified** (an interval that crosses a bound, an open profile, or none): " + Join(items, "; ") +
         ". The targets determine these options only in combinations, or so weakly (with the misfit's scale) "
         "that the 95 % interval reaches a bound: what the paper reports cannot pin them down.\n\n";
}

std::string Coverage(const Calibration& c) {
  const fit::CoverageResult& r = c.coverage;
  std::vector<std::string> per;
  for (const auto& p : r.parameters)
    per.push_back("`" + p.name + "` " + std::to_string(p.covered) + " of " + std::to_string(r.settings.repetitions));
  long flagged = 0;
  for (const auto& p : r.parameters) flagged += p.flagged;
  return "**The intervals on synthetic data** (`src/fit/coverage.hpp`; `build/src/tra fit --coverage " +
         std::to_string(r.settings.repetitions) + "`): " + std::to_string(r.settings.repetitions) +
         " truths of J_m, mu_k = mu_s and l_init drawn in the box, each simulated as Case 1 with the PID over " +
         FormatDouble(r.settings.t_end) +
         " s (φ and l_m every 10 ms with white noise of 0.002 rad and 0.002 m, the sigmas given) and fitted at the "
         "defaults (" + std::to_string(r.settings.fit.starts) + " starts) from a start 30 % off: the true value "
         "lies inside its 95 % interval in " + Join(per) + " (all three at once in " + std::to_string(r.all_covered) +
         "); " + std::to_string(r.failed) + " fits failed and " + std::to_string(flagged) +
         " intervals were not identifiable. Verdict: " + (r.Pass() ? "PASS" : "FAIL") +
         " (every parameter inside in at least 90 % of the truths). `tests/fit/coverage_test.cpp` runs 40 of "
         "them. The run ends before the mass hits its stop for most truths: past the impact the l_m samples near "
         "it are not differentiable in the parameters, which linearised intervals do not know about.\n\n";
}

}  // namespace

std::string CalibrationMarkdown(const Calibration& c, const ReportData& data) {
  std::string md =
      "## What the paper most likely simulated\n\n" + Introduction(c) + DegreesExcluded(c, data.cases) + "\n\n";
  std::vector<std::vector<std::string>> parameters, targets;
  for (const CalibrationFit& f : c.fits) {
    ParameterRows(f, parameters);
    TargetRows(c, f, targets);
  }
  md += Misfit(c);
  md += "Fitted parameters (the best sign of φ(0) of each fit; start: the study's value):\n\n" +
        MarkdownTable({"fit", "parameter", "start", "fitted", "95 % interval", "bounds"}, "llrrll", parameters) +
        "\n";
  md += "Targets (start: the fit's start; fitted: the fitted set re-run with CVODE, Case 2 in degrees: the fit's "
        "own run; residual (fitted − paper) / σ):\n\n" +
        MarkdownTable({"fit", "target", "paper", "σ", "start", "fitted", "residual [σ]"}, "llrrrrr", targets) + "\n";
  return md + CaseOneReading(c) + CaseTwoReading(c, data) + Verdict(c) + Budgets(c) + Convergence(c) + Unidentified(c) +
         Coverage(c);
}

}  // namespace tra::paper
