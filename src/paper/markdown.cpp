#include "paper/markdown.hpp"

#include <algorithm>
#include <cmath>

#include "base/format.hpp"
#include "model/options.hpp"
#include "model/plant.hpp"
#include "paper/analysis.hpp"
#include "paper/calibration.hpp"
#include "paper/figures.hpp"
#include "paper/linear_section.hpp"
#include "paper/reproduce.hpp"

namespace tra::paper {
namespace {

constexpr int kPid = 0, kSmc = 1;

// Numbers in the text: 4 significant digits unless said otherwise. A fraction
// in percent and an angle in degrees, each with its unit.
std::string Pct(double fraction) { return Sig(100.0 * fraction, 3) + " %"; }
std::string Deg(double rad) { return Sig(RadToDeg(rad), 4) + " deg"; }
std::string Opt(const std::string& name, const Params& p) { return FindOption(name)->get(p); }

// "a" if cond else "b": the text follows the numbers.
const std::string& If(bool cond, const std::string& a, const std::string& b) { return cond ? a : b; }

struct Ctx {
  const ReportData& d;
  const Run& R(int c, int k) const { return d.Paper(c, k); }
  const Metrics& M(int c, int k) const { return d.Paper(c, k).result.metrics; }
  const Params& P(int c, int k = kSmc) const { return d.Paper(c, k).params; }
};

// Time of the first event of a kind, or NaN.
double FirstEvent(const Run& run, EventKind kind) {
  for (const auto& e : run.result.events)
    if (e.kind == kind) return e.t;
  return kUnset;
}

int CountEvents(const Run& run, EventKind kind) {
  return static_cast<int>(std::count_if(run.result.events.begin(), run.result.events.end(),
                                        [kind](const MassEvent& e) { return e.kind == kind; }));
}

// Fraction of the rows with |s| < Gamma (inside the boundary layer).
double InsideBoundaryLayer(const Run& run) {
  long inside = 0;
  for (const auto& r : run.rows) inside += std::fabs(r.s) < run.params.controller.Gamma;
  return static_cast<double>(inside) / static_cast<double>(run.rows.size());
}

// Max |f_hat - quasi-steady prediction| over the run.
double MaxPredictionGap(const Run& run) {
  const std::vector<double> qs = QuasiSteadyEstimate(run.params, run.rows);
  double gap = 0;
  for (size_t k = 0; k < run.rows.size(); ++k) gap = std::fmax(gap, std::fabs(run.rows[k].f_hat - qs[k]));
  return gap;
}

// Smallest and largest |phi - phi_d| [deg] over the rows with t0 <= t <= t1.
std::pair<double, double> ErrorRange(const Run& run, double t0, double t1) {
  double lo = HUGE_VAL, hi = 0;
  for (const auto& r : run.rows) {
    if (r.t < t0 || r.t > t1) continue;
    const double e = std::fabs(RadToDeg(r.phi - r.phi_ref));
    lo = std::fmin(lo, e);
    hi = std::fmax(hi, e);
  }
  return {lo, hi};
}

double AuthorityOf(const Params& p) { return p.plant.l * p.actuator.u_max; }
bool BeyondAuthority(const Run& run) { return run.extra.max_abs_f_r >= AuthorityOf(run.params); }

const Reading* FindReading(const ReportData& d, const std::string& id, size_t* index = nullptr) {
  for (size_t i = 0; i < d.readings.size(); ++i) {
    if (d.readings[i].id == id) {
      if (index) *index = i;
      return &d.readings[i];
    }
  }
  return nullptr;
}

const Run* ReadingRun(const ReportData& d, const std::string& id, int c, int k) {
  size_t i = 0;
  if (!FindReading(d, id, &i)) return nullptr;
  return d.reading_runs[i][c][k];
}

std::string Header(const Ctx& x) {
  std::string md;
  md += std::string("Regenerate with `") + kRegenerateCommand +
        "` from the repository root, after the build of the top-level README. The command writes this file, "
        "the CSV files and the figures; nothing here is edited by hand, and every number in the text is computed "
        "from the runs the command makes (the text and its logic are in `src/paper/markdown.cpp`). The same "
        "build gives byte-identical Markdown and CSV on every run, and `tests/paper/reproduce_test.cpp` checks "
        "that the committed tables equal a fresh run.\n\n";
  md += "The paper is *Adaptive Integral Sliding Mode Controller for Longitudinal Rotation Control of a Tilt-Rotor "
        "Aircraft* (Figs. 4-8, Table I). `docs/model.md` is the model's contract; where the paper is silent it makes "
        "a **[choice]**, and every difference below names the choice that explains it.\n\n";
  md += "Contents: [Set-up](#set-up) · [Table I side by side](#table-i-side-by-side) · "
        "[Metrics](#metrics-per-case-and-controller) · [Differences from the paper](#differences-from-the-paper) · "
        "[Robustness of the conclusions](#robustness-of-the-conclusions) · " +
        (x.d.calibration ? "[What the paper most likely simulated](#" + std::string(kCalibrationAnchor) + ") · "
                         : std::string()) +
        "[Figures](#figures) · [Files](#files)\n\n";
  return md;
}

std::string Setup(const Ctx& x) {
  const Params& a = x.P(0);
  const Params& b = x.P(1);
  auto both = [&](const std::string& label, const std::vector<std::string>& names, const std::string& unit) {
    std::string va, vb;
    for (size_t i = 0; i < names.size(); ++i) {
      va += (i ? ", " : "") + Opt(names[i], a);
      vb += (i ? ", " : "") + Opt(names[i], b);
    }
    std::string keys;
    for (size_t i = 0; i < names.size(); ++i) keys += (i ? ", " : "") + ("`" + names[i] + "`");
    return std::vector<std::string>{label, keys, va + unit, vb + unit};
  };
  auto reference = [](const Params& p) {
    if (p.reference.type == ReferenceType::kConstant) return "constant " + Opt("reference.value_deg", p) + " deg";
    return Opt("reference.offset_deg", p) + " + " + Opt("reference.amplitude_deg", p) + " cos(" +
           Opt("reference.omega", p) + " t) deg";
  };
  std::string md = "## Set-up\n\n";
  md += "Four runs: `studies/case1.ini` and `studies/case2.ini`, each with `controller.type=pid` and `=aismc`; "
        "the values below are read back from the runs. The controller is sampled with a zero-order hold, the "
        "angle is measured with white noise, the rate by a gyro; the plant is integrated by CVODE with every "
        "mass transition located as a root.\n\n";
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"reference φ_d", "`reference.*`", reference(a), reference(b)});
  rows.push_back(both("initial roll φ(0), rate", {"sim.phi0_deg", "sim.phi_dot0"}, " (deg, rad/s)"));
  rows.push_back({"initial error e(0)", "", Sig(a.sim.phi0_deg - ReferenceAtZeroDeg(a), 4) + " deg",
                  Sig(b.sim.phi0_deg - ReferenceAtZeroDeg(b), 4) + " deg"});
  rows.push_back(both("plant l, J_b, g", {"plant.l", "plant.J_b", "plant.g"}, ""));
  rows.push_back(both("mass m, J_m", {"mass.m", "mass.J_m"}, " (kg, kg m²)"));
  rows.push_back(both("mass l_init, v_init, l_max", {"mass.l_init", "mass.v_init", "mass.l_max"}, " (m, m/s, m)"));
  rows.push_back(both("friction law, mu_k, mu_s", {"mass.friction", "mass.mu_k", "mass.mu_s"}, ""));
  rows.push_back(both("actuator limit u_max", {"actuator.u_max"}, " rad/s²"));
  rows.push_back(both("PID kP, kI, kD", {"controller.kP", "controller.kI", "controller.kD"}, ""));
  rows.push_back(both("AISMC k1, k2, C, Γ", {"controller.k1", "controller.k2", "controller.C", "controller.Gamma"}, ""));
  rows.push_back(both("AISMC adaptation, γ, switching", {"controller.adaptation", "controller.gamma", "controller.switching"}, ""));
  rows.push_back(both("sample time Ts", {"controller.sample_time"}, " s"));
  rows.push_back(both("angle noise σ, gyro noise σ, seed", {"sensor.noise_std_deg", "sensor.rate_noise_std_deg", "sensor.seed"}, " (deg, deg/s, -)"));
  rows.push_back(both("duration, integrator, rtol, atol", {"sim.t_end", "sim.method", "sim.rtol", "sim.atol"}, ""));
  md += MarkdownTable({"", "options", "Case 1", "Case 2"}, "llll", rows);
  return md + "\n";
}

std::string TableOne(const Ctx& x) {
  std::string md = "## Table I side by side\n\n";
  md += "RMSE of φ − φ_d over the " + std::to_string(x.P(0).GridIntervals() + 1) + " samples (the true angle, not the measurement). The paper prints its "
        "values \"in degrees\"; the next two columns convert them under each reading. The last column is the "
        "smallest RMSE *any* controller within |u| ≤ u_max can reach from the case's initial error "
        "(difference 1 below).\n\n";
  std::vector<std::vector<std::string>> rows;
  for (int c = 0; c < kCaseCount; ++c) {
    const std::string bound = Sig(RadToDeg(RmseLowerBound(x.P(c))), 4);
    for (int k = 0; k < kControllerCount; ++k) {
      const double paper = kPaperRmse[c][k];
      const Metrics& m = x.M(c, k);
      rows.push_back({"Case " + std::to_string(c + 1), ControllerLabel(ControllerOf(k)), Sig(paper, 3),
                      Sig(DegToRad(paper), 4),
                      Sig(RadToDeg(paper), 4), Sig(m.rmse_deg, 4), Sig(m.rmse_rad, 4), bound});
    }
    const double paper_ratio = kPaperRmse[c][kSmc] / kPaperRmse[c][kPid];
    const double ours_ratio = x.M(c, kSmc).rmse_rad / x.M(c, kPid).rmse_rad;
    rows.push_back({"Case " + std::to_string(c + 1), "**AISMC / PID**", "**" + Sig(paper_ratio, 3) + "**",
                    Sig(paper_ratio, 3), Sig(paper_ratio, 3), "**" + Sig(ours_ratio, 3) + "**", Sig(ours_ratio, 3),
                    ""});
  }
  md += MarkdownTable({"case", "controller", "paper, as printed", "paper read as deg, in rad",
                       "paper read as rad, in deg", "ours [deg]", "ours [rad]", "bound, any controller [deg]"},
                      "llrrrrrr", rows);
  md += "\n";
  md += "The bold ratios are the answer's first point (above); the differences below say why their sizes "
        "differ.\n\n";
  return md;
}

std::string MetricsTable(const Ctx& x) {
  std::string md = "## Metrics per case and controller\n\n";
  md += "docs/model.md section 6, on the sample grid. Overshoot and settling time (last exit from a band of 2 % of the "
        "step) are defined for the constant reference only. Effort is ∫u² dt (u applied, after the limit); "
        "TV(u) = Σ|u_k − u_(k−1)| measures chattering. The two columns \"after " +
        FormatDouble(kWindowStart) +
        " s\" are the report's own: the error once the initial transient is over (the AISMC's slowest "
        "sliding-surface pole, " + Sig(SurfacePoles(x.P(0))[0].real(), 4) + " 1/s, has decayed by exp(" +
        Sig(SurfacePoles(x.P(0))[0].real() * kWindowStart, 3) + ") by then).\n\n";
  std::vector<std::vector<std::string>> rows;
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      const Run& run = x.R(c, k);
      const Metrics& m = run.result.metrics;
      std::string settle = "n/a (cosine)";
      if (m.settled) {
        settle = *m.settled ? Sig(*m.settling_time, 4) : "not settled (> " + FormatDouble(run.params.sim.t_end) + ")";
      }
      rows.push_back({"Case " + std::to_string(c + 1), ControllerLabel(ControllerOf(k)), Sig(m.rmse_deg, 4),
                      Sig(run.extra.rmse_deg, 4),
                      Sig(run.extra.max_abs_e_deg, 4), m.overshoot_pct ? Sig(*m.overshoot_pct, 3) : "n/a (cosine)",
                      settle,
                      Sig(m.effort, 4), Sig(m.tv_u, 4), Sig(100.0 * m.saturated_fraction, 2), Sig(m.max_abs_u, 4),
                      std::to_string(run.result.events.size())});
    }
  }
  md += MarkdownTable({"case", "controller", "RMSE [deg]", "RMSE after 2 s [deg]", "max abs(e) after 2 s [deg]",
                       "overshoot [%]", "settling time [s]", "effort [rad²/s³]", "TV(u) [rad/s²]",
                       "saturated [% of time]", "max abs(u) [rad/s²]", "mass events"},
                      "llrrrrrrrrrr", rows);
  return md + "\n";
}

// Difference 1: the units of Table I.
// The larger of the paper's Case 1 values read as degrees, and the smaller read as radians, in degrees.
double PaperCaseOneMaxAsDeg() { return std::max(kPaperRmse[0][kPid], kPaperRmse[0][kSmc]); }
double PaperCaseOneMinAsRadInDeg() { return RadToDeg(std::min(kPaperRmse[0][kPid], kPaperRmse[0][kSmc])); }

// Table I is in radians: read as degrees its Case 1 values lie below the
// least RMSE any controller can reach, read as radians above it (difference 1).
bool TableOneIsRadians(const Ctx& x) {
  const double bound = RadToDeg(RmseLowerBound(x.P(0)));
  return PaperCaseOneMaxAsDeg() < bound && PaperCaseOneMinAsRadInDeg() >= bound;
}

std::string UnitsOfTableOne(const Ctx& x) {
  std::string md;
  const Params& p = x.P(0);
  const double bound1 = RadToDeg(RmseLowerBound(p));
  const double bound2 = RadToDeg(RmseLowerBound(x.P(1)));
  const double max_fr = p.mass.m * p.plant.g * p.mass.l_max / p.mass.J_m;
  const double paper_max_deg = PaperCaseOneMaxAsDeg();
  const double paper_min_as_rad = PaperCaseOneMinAsRadInDeg();
  md += "**1. Table I is in radians, not degrees** (**[choice]** RMSE units: we report `rmse_deg` and "
        "`rmse_rad`). ";
  md += "With |u| ≤ u_max = " + Opt("actuator.u_max", p) + " rad/s² the thrust gives at most l u_max = " +
        Sig(AuthorityOf(p), 4) + " rad/s², and the mass at most |f_r| = m g l_max / J_m = " + Sig(max_fr, 4) +
        " rad/s², so |φ''| ≤ " + Sig(MaxRollAcceleration(p), 4) + " rad/s² and from a standstill the error cannot "
        "fall faster than e(0) − a t²/2. Over the sample grid this bounds the RMSE of any controller, whatever "
        "its gains, from below: " + Sig(bound1, 4) + " deg for Case 1 (e(0) = " +
        Sig(p.sim.phi0_deg - ReferenceAtZeroDeg(p), 4) + " deg) and " + Sig(bound2, 4) + " deg for Case 2. ";
  md += "Read as degrees, the paper's Case 1 values (" + Sig(kPaperRmse[0][kPid], 3) + " and " +
        Sig(kPaperRmse[0][kSmc], 3) + ") are " +
        If(paper_max_deg < bound1, "below that bound by a factor of " + Sig(bound1 / paper_max_deg, 3) +
                                       " or more: they cannot be degrees. ",
           "not below that bound. ") +
        "Read as radians they are " + Sig(RadToDeg(kPaperRmse[0][kPid]), 4) + " and " +
        Sig(RadToDeg(kPaperRmse[0][kSmc]), 4) + " deg, " +
        If(paper_min_as_rad >= bound1, "above the bound and", "yet one is below the bound, and not quite") +
        " of the size of ours (" + Sig(x.M(0, kPid).rmse_deg, 4) + " and " + Sig(x.M(0, kSmc).rmse_deg, 4) +
        " deg)." +
        If(TableOneIsRadians(x),
           " The paper's \"degrees\" is a slip for radians; the comparisons below use radians.",
           " The unit of Table I stays open.") +
        "\n\n";
  return md;
}

// Difference 2: Case 2's reference.
std::string CaseTwoStart(const Ctx& x) {
  const ReportData& d = x.d;
  std::string md;
  const Params& p = x.P(1);
  const double bound = RmseLowerBound(p);
  const double e0 = p.sim.phi0_deg - ReferenceAtZeroDeg(p);
  const bool both_below = kPaperRmse[1][kPid] < bound && kPaperRmse[1][kSmc] < bound;
  const double e_pid = RadToDeg(LargestInitialError(p, kPaperRmse[1][kPid]));
  const double e_smc = RadToDeg(LargestInitialError(p, kPaperRmse[1][kSmc]));
  const Run* on_ref_pid = ReadingRun(d, "phi0_on_reference", 1, kPid);
  const Run* on_ref_smc = ReadingRun(d, "phi0_on_reference", 1, kSmc);
  const double ratio_all = x.M(1, kSmc).rmse_rad / x.M(1, kPid).rmse_rad;
  const double ratio_after = x.R(1, kSmc).extra.rmse_deg / x.R(1, kPid).extra.rmse_deg;
  md += "**2. Case 2 is dominated by its start: the paper's cosine must have begun near φ(0)** (**[choice]** "
        "the cosine reference, `reference.amplitude_deg=" + Opt("reference.amplitude_deg", p) +
        "`, `reference.omega=" + Opt("reference.omega", p) + "`, `reference.offset_deg=" +
        Opt("reference.offset_deg", p) + "`; the paper gives none of them). ";
  md += "Our φ_d(0) = " + Sig(ReferenceAtZeroDeg(p), 4) + " deg and φ(0) = " + Opt("sim.phi0_deg", p) +
        " deg, so Case 2 starts " + Sig(std::fabs(e0), 4) + " deg off its reference, three times Case 1's error, "
        "and the bound of difference 1 is " + Sig(RadToDeg(bound), 4) + " deg = " + Sig(bound, 4) + " rad. ";
  md += If(both_below, "Even read as radians, both of the paper's Case 2 values (" + Sig(kPaperRmse[1][kPid], 3) +
                           " and " + Sig(kPaperRmse[1][kSmc], 3) + " rad) are below it: ",
           "The paper's Case 2 values compare with it as follows: ") +
        "solving the bound for e(0), an RMSE of " + Sig(kPaperRmse[1][kPid], 3) + " rad needs |e(0)| ≤ " +
        Sig(e_pid, 4) +
        " deg and one of " + Sig(kPaperRmse[1][kSmc], 3) + " rad needs |e(0)| ≤ " + Sig(e_smc, 4) +
        " deg, whatever the controller. " +
        If(e_smc < std::fabs(e0), "The paper's Case 2 therefore started closer to its reference than ours, "
                                  "with a cosine (amplitude, phase or offset) the paper does not give. ",
           "") +
        "In our runs the first seconds decide the RMSE: "
        "after " + FormatDouble(kWindowStart) + " s it is " + Sig(x.R(1, kPid).extra.rmse_deg, 4) + " deg (PID) and " +
        Sig(x.R(1, kSmc).extra.rmse_deg, 4) + " deg (AISMC), an AISMC/PID ratio of " + Sig(ratio_after, 3) +
        " against " + Sig(ratio_all, 3) + " over the whole run";
  if (on_ref_pid && on_ref_smc) {
    md += "; started on the reference (extra row of the robustness table) the ratio is " +
          Sig(on_ref_smc->result.metrics.rmse_rad / on_ref_pid->result.metrics.rmse_rad, 3);
  }
  const double paper_ratio = kPaperRmse[1][kSmc] / kPaperRmse[1][kPid];
  md += ". The paper's ratio, " + Sig(paper_ratio, 3) + ", " +
        If(paper_ratio > std::min(ratio_after, ratio_all) && paper_ratio < std::max(ratio_after, ratio_all),
           "lies between our whole-run and post-transient ratios, as a run with a smaller initial error than "
           "ours would. ",
           "lies outside the range of our whole-run and post-transient ratios. ") +
        "The AISMC's "
        "transient is the one its integral sliding surface prescribes: s = 0 from t = 0 makes the error obey "
        "e'' + k1 e' + k2 e = 0, poles " + Sig(SurfacePoles(p)[0].real(), 4) + " and " +
        Sig(SurfacePoles(p)[1].real(), 4) + " 1/s, whose RMSE alone is " + Sig(RadToDeg(SlidingTransientRmse(p)), 4) +
        " deg here (" + Sig(RadToDeg(SlidingTransientRmse(x.P(0))), 4) + " deg in Case 1) against the " +
        Sig(x.M(1, kSmc).rmse_deg, 4) + " (" + Sig(x.M(0, kSmc).rmse_deg, 4) + ") deg of the runs.\n\n";
  return md;
}

// Difference 3: Case 1 PID: droop instead of overshoot.
std::string CaseOnePidDroop(const Ctx& x) {
  const ReportData& d = x.d;
  std::string md;
  const Run& pid = x.R(0, kPid);
  const Params& p = pid.params;
  const double t_stop = FirstEvent(pid, EventKind::kStopMinus);
  const double fr_end = pid.rows.back().f_r;
  const auto poles = PidPoles(p);
  const double slow = poles[0].real();
  const double span = std::fabs(p.reference.value_deg - p.sim.phi0_deg);
  const double e_end = RadToDeg(pid.rows.back().phi - pid.rows.back().phi_ref);
  const Run* plus_pid = ReadingRun(d, "phi0_plus10", 0, kPid);
  const Run* plus_smc = ReadingRun(d, "phi0_plus10", 0, kSmc);
  const Run* jm2 = ReadingRun(d, "J_m_double", 0, kPid);
  md += "**3. Case 1: the PID droops instead of overshooting** (**[choice]**s the sign of φ(0), "
        "`sim.phi0_deg`: section IV.A says −10 deg, eq. 26 says +10 deg; and the size of f_r, set by "
        "`mass.J_m` = J_b, `mass.mu_k`, `mass.mu_s` and `mass.l_max`, none of which the paper gives). ";
  md += "The paper reports a PID overshoot of about 60 % at 3-5 s. Ours is " +
        Sig(pid.result.metrics.overshoot_pct.value_or(kUnset), 3) + " %: ";
  if (!std::isnan(t_stop)) {
    md += "the mass slides to the −l_max stop by t = " + Sig(t_stop, 4) + " s, where f_r = " + Sig(fr_end, 4) +
          " rad/s² pushes φ down, away from φ_d = " + Opt("reference.value_deg", p) + " deg that φ approaches "
          "from below. A PID deflects under a constant disturbance f by f/(l kP) = " +
          Deg(PidStaticDeflection(p, fr_end)) + " until its integral removes it, and the integral acts through "
          "the loop's slowest pole, " + Sig(slow, 4) + " 1/s (time constant " + Sig(-1.0 / slow, 4) +
          " s; poles of s³ + "
          "l kD s² + l kP s + l kI). ";
  }
  md += "So φ never reaches φ_d: the largest error after " + FormatDouble(kWindowStart) + " s is " +
        Sig(pid.extra.max_abs_e_deg, 4) + " deg (" + Sig(100.0 * pid.extra.max_abs_e_deg / span, 3) +
        " % of the step) at t = " + Sig(pid.extra.t_max_abs_e, 4) + " s, and at t = " +
        FormatDouble(p.sim.t_end) + " s it is still " + Sig(e_end, 4) + " deg" +
        If(pid.result.metrics.settled && !*pid.result.metrics.settled,
           ", so the run never settles. ", ". ");
  const auto [lo35, hi35] = ErrorRange(pid, 3.0, 5.0);
  md += "Between 3 and 5 s the error is " + Sig(100.0 * lo35 / span, 3) + "-" + Sig(100.0 * hi35 / span, 3) +
        " % of the step: " +
        If(hi35 / span > 0.4 && lo35 / span < 0.8, "a deviation of the size and at the time of the paper's "
                                                   "\"60 % at 3-5 s\", but on the near side of the reference. ",
           "not the size of the paper's \"60 % at 3-5 s\". ");
  if (plus_pid && plus_smc && plus_pid->result.metrics.overshoot_pct) {
    md += "With eq. 26's φ(0) = +10 deg φ approaches from above, the same push carries it past φ_d, and the "
          "PID overshoots by " + Sig(*plus_pid->result.metrics.overshoot_pct, 3) + " % (AISMC: " +
          Sig(plus_smc->result.metrics.overshoot_pct.value_or(kUnset), 3) + " %) of the " +
          Sig(std::fabs(p.reference.value_deg - 10.0), 4) + " deg step: an overshoot as the paper describes, " +
          If(*plus_pid->result.metrics.overshoot_pct < 60.0, "smaller than its 60 % ", "as large as its 60 % ") +
          "(its size also depends on J_m, mu and l_max, which the paper does not give). ";
  }
  if (jm2) {
    md += "The deflection scales with 1/J_m: with J_m doubled the PID's RMSE is " +
          Sig(jm2->result.metrics.rmse_deg, 4) + " deg instead of " + Sig(pid.result.metrics.rmse_deg, 4) + ". ";
  }
  const Run& pid2 = x.R(1, kPid);
  md += "In Case 2 the paper reports a PID overshoot of about 35 %; our largest PID error after " +
        FormatDouble(kWindowStart) + " s is " + Sig(pid2.extra.max_abs_e_deg, 4) + " deg, " +
        Sig(100.0 * pid2.extra.max_abs_e_deg / std::fabs(pid2.params.reference.amplitude_deg), 3) +
        " % of the cosine's amplitude (difference 6: in Case 2 the mass mostly sticks).\n\n";
  return md;
}

// Difference 4: effort and chattering.
// Where a ratio AISMC/PID of Case 1 and Case 2 is below 1: "smaller in Case 2 only".
std::string SmallerIn(double case1, double case2) {
  return case1 < 1 && case2 < 1     ? "smaller in both cases"
         : case1 >= 1 && case2 >= 1 ? "smaller in neither case"
         : case1 < 1                ? "smaller in Case 1 only"
                                    : "smaller in Case 2 only";
}

std::string EffortAndChattering(const Ctx& x) {
  const ReportData& d = x.d;
  std::string md;
  double tv_ratio[2], effort_ratio[2], explained[2][2];
  for (int c = 0; c < kCaseCount; ++c) {
    tv_ratio[c] = x.M(c, kSmc).tv_u / x.M(c, kPid).tv_u;
    effort_ratio[c] = x.M(c, kSmc).effort / x.M(c, kPid).effort;
    for (int k = 0; k < kControllerCount; ++k) explained[c][k] = NoiseTotalVariation(x.P(c, k)) / x.M(c, k).tv_u;
  }
  const Params& ps = x.P(0, kSmc);
  const Params& pp = x.P(0, kPid);
  const Run* quiet_smc = ReadingRun(d, "noise_0", 0, kSmc);
  const Run* quiet_pid = ReadingRun(d, "noise_0", 0, kPid);
  md += "**4. The AISMC's input is not smaller; it chatters with the sensor noise** (**[choice]**s the "
        "switching function `controller.switching=sat`, the gyro for the rate "
        "`sensor.rate_noise_std_deg`, the sample time `controller.sample_time`, and the limit on u, "
        "`actuator.u_max`). ";
  const std::string where = SmallerIn(effort_ratio[0], effort_ratio[1]);
  md += "The paper says the PID needs larger inputs and more energy. Our effort ratio AISMC/PID is " +
        Sig(effort_ratio[0], 3) + " (Case 1) and " + Sig(effort_ratio[1], 3) + " (Case 2), " + where +
        ". Once the mass rests at the stop both controllers must cancel the same f_r with the same mean u, so "
        "in Case 1 the energy is alike. max |u| is " + Sig(x.M(0, kPid).max_abs_u, 4) + " (PID) and " +
        Sig(x.M(0, kSmc).max_abs_u, 4) + " rad/s² (AISMC) in Case 1, " + Sig(x.M(1, kPid).max_abs_u, 4) + " and " +
        Sig(x.M(1, kSmc).max_abs_u, 4) + " in Case 2. The limit is hardly used (saturated " +
        Pct(x.M(0, kPid).saturated_fraction) + " / " + Pct(x.M(0, kSmc).saturated_fraction) +
        " of the time in Case 1, PID / AISMC, " + Pct(x.M(1, kPid).saturated_fraction) + " / " +
        Pct(x.M(1, kSmc).saturated_fraction) + " in Case 2), so where it applies matters little. ";
  md += "The total variation of u is " + Sig(tv_ratio[0], 3) + " and " + Sig(tv_ratio[1], 3) +
        " times the PID's (Case 1, Case 2), and that is the noise: inside the boundary layer (|s| < Γ in " +
        Sig(100.0 * InsideBoundaryLayer(x.R(0, kSmc)), 4) + " % and " +
        Sig(100.0 * InsideBoundaryLayer(x.R(1, kSmc)), 4) +
        " % of the AISMC's samples) the gain from the measured angle to u is (k2 + C k1 / Γ) / l = " +
        Sig(NoiseGain(ps), 4) + " 1/s², the PID's is kP = " + Sig(NoiseGain(pp), 4) + " 1/s², and white noise of σ = " +
        Opt("sensor.noise_std_deg", ps) +
        " deg alone, passed through that gain and fed back once through the gyro (u moves the roll rate "
        "within the sample; `NoiseTotalVariation` in `src/paper/analysis.hpp`), gives an expected TV of " +
        Sig(NoiseTotalVariation(ps), 4) + " and " + Sig(NoiseTotalVariation(pp), 4) + ", i.e. " +
        Pct(explained[0][kSmc]) + " and " + Pct(explained[0][kPid]) + " of the measured TV in Case 1 (" +
        Pct(explained[1][kSmc]) + " and " + Pct(explained[1][kPid]) + " in Case 2)";
  if (quiet_smc && quiet_pid) {
    md += "; without noise the TV falls to " + Sig(quiet_smc->result.metrics.tv_u, 4) + " (AISMC) and " +
          Sig(quiet_pid->result.metrics.tv_u, 4) + " (PID)";
  }
  md += ". The chattering is the boundary layer's slope C/Γ amplifying the noise, not switching; being a sum "
        "over samples it grows as 1/Ts with the sample rate. The gyro matters more: with the rate differenced "
        "from the noisy angle, (y_k − y_(k−1)) / Ts, the noise on u would have a standard deviation of about " +
        Sig(DifferencedRateNoise(ps), 3) + " rad/s² (AISMC) and " + Sig(DifferencedRateNoise(pp), 3) +
        " rad/s² (PID), " +
        If(std::min(DifferencedRateNoise(ps), DifferencedRateNoise(pp)) > ps.actuator.u_max,
           "several times u_max: the paper's gains need a rate sensor at this sample rate.",
           "within u_max.") +
        "\n\n";
  return md;
}

// Difference 5: the adaptation.
std::string Adaptation(const Ctx& x) {
  const ReportData& d = x.d;
  std::string md;
  const Run& smc = x.R(0, kSmc);
  const Params& p = smc.params;
  const double ratio = smc.rows.back().f_hat / smc.rows.back().f_r;
  const Run* alg = ReadingRun(d, "adaptation_algebraic", 0, kSmc);
  const Run* alg2 = ReadingRun(d, "adaptation_algebraic", 1, kSmc);
  md += "**5. The estimate f̂_r hardly estimates; the integral in s rejects the disturbance** "
        "(**[choice]** the adaptation law, `controller.adaptation=gradient` f̂' = γ s with `controller.gamma=" +
        Opt("controller.gamma", p) + "`; the paper's text says f̂ = s, its Lyapunov argument needs f̂' = s). ";
  md += "At t = " + FormatDouble(p.sim.t_end) + " s the Case 1 estimate is " + Sig(smc.rows.back().f_hat, 4) +
        " rad/s² against f_r = " + Sig(smc.rows.back().f_r, 4) + " rad/s² (" + Pct(ratio) + ", Fig. 10). "
        "The reason is in the law: s' = f_r − f̂ − C sat(s), so inside the boundary layer s settles within "
        "Γ/C = " + Sig(p.controller.Gamma / p.controller.C * 1000.0, 3) + " ms to Γ (f_r − f̂) / C, and f̂ then "
        "converges with the time constant C / (γ Γ) = " + Sig(AdaptationTimeConstant(p), 4) + " s, " +
        Sig(AdaptationTimeConstant(p) / p.sim.t_end, 3) + " times the run. That quasi-steady prediction, drawn "
        "in Fig. 10, stays within " + Sig(MaxPredictionGap(smc), 3) + " rad/s² (Case 1) and " +
        Sig(MaxPredictionGap(x.R(1, kSmc)), 3) + " rad/s² (Case 2) of the estimate. What holds φ on φ_d is the "
        "term C s/Γ with the integral inside s: a constant s still forces e'' + k1 e' + k2 e = 0, so e → 0 "
        "with any f̂. ";
  if (alg && alg2) {
    md += "The literal reading f̂ = s would estimate only 1/(1 + C/Γ) = " +
          Pct(AlgebraicEstimateFraction(p)) + " of f_r, and it changes the AISMC's RMSE from " +
          Sig(smc.result.metrics.rmse_deg, 4) + " to " + Sig(alg->result.metrics.rmse_deg, 4) +
          " deg (Case 1) and from " +
          Sig(x.M(1, kSmc).rmse_deg, 4) + " to " + Sig(alg2->result.metrics.rmse_deg, 4) + " deg (Case 2). ";
  }
  const Run* none = ReadingRun(d, "adaptation_none", 0, kSmc);
  const Run* none2 = ReadingRun(d, "adaptation_none", 1, kSmc);
  if (none && none2) {
    md += "With no adaptation at all (f̂ = 0, extra row) it is " + Sig(none->result.metrics.rmse_deg, 4) + " and " +
          Sig(none2->result.metrics.rmse_deg, 4) + " deg. ";
  }
  md += "The paper credits the adaptation for overcoming the mass; in these runs the integral sliding surface "
        "does it.\n\n";
  return md;
}

// Difference 6: the motion of the mass.
std::string MassMotion(const Ctx& x) {
  const ReportData& d = x.d;
  std::string md;
  const Run& pid = x.R(0, kPid);
  const Run& smc = x.R(0, kSmc);
  const Params& p = pid.params;
  const double travel = std::fabs(-p.mass.l_max - p.mass.l_init);
  const double t_pid = FirstEvent(pid, EventKind::kStopMinus);
  const double t_smc = FirstEvent(smc, EventKind::kStopMinus);
  const Params& p2 = x.P(1);
  md += "**6. The mass does not move slowly, and in Case 2 it sticks and slips** (**[choice]** the friction "
        "law, `mass.friction=coulomb` with stiction; the paper's eq. 27 has a friction term that does not "
        "oppose motion). ";
  md += "The paper assumes f_r changes slowly (ḟ_r ≈ 0). ";
  if (!std::isnan(t_pid) && !std::isnan(t_smc)) {
    md += "In Case 1 the mass covers the " + Sig(travel, 3) + " m to the stop in " + Sig(t_pid, 4) + " s (PID) and " +
          Sig(t_smc, 4) + " s (AISMC), while f_r grows to " + Sig(pid.rows.back().f_r, 4) +
          " rad/s², and then rests there: from the −l_max stop it can leave only toward +l, which needs "
          "φ > atan(mu_s) = " + Deg(BreakAwayAngle(p)) + ", and φ stays near " + Opt("reference.value_deg", p) +
          " deg. ";
  }
  md += "In Case 2 the reference swings through ±" + Opt("reference.amplitude_deg", p2) +
        " deg, just past ±atan(mu_s), so the mass sticks and breaks away: " +
        std::to_string(CountEvents(x.R(1, kPid), EventKind::kStick)) + " sticks and " +
        std::to_string(CountEvents(x.R(1, kPid), EventKind::kBreakPlus) +
                       CountEvents(x.R(1, kPid), EventKind::kBreakMinus)) +
        " break-aways under the PID, " + std::to_string(CountEvents(x.R(1, kSmc), EventKind::kStick)) +
        " and " +
        std::to_string(CountEvents(x.R(1, kSmc), EventKind::kBreakPlus) +
                       CountEvents(x.R(1, kSmc), EventKind::kBreakMinus)) +
        " under the AISMC (Fig. 9), and |f_r| stays at or below " + Sig(x.R(1, kPid).extra.max_abs_f_r, 4) +
        " rad/s² (PID) and " + Sig(x.R(1, kSmc).extra.max_abs_f_r, 4) + " rad/s² (AISMC). ";
  const Run* lit_pid = ReadingRun(d, "friction_paper", 0, kPid);
  const Run* lit2_pid = ReadingRun(d, "friction_paper", 1, kPid);
  if (lit_pid && lit2_pid) {
    const double t_lit = FirstEvent(*lit_pid, EventKind::kStopMinus);
    const double t_lit2 = FirstEvent(*lit2_pid, EventKind::kStopMinus);
    md += "The literal eq. 27, a_m = g sin φ − mu_k g cos φ, cannot stick: its friction term always points "
          "toward −l, so the mass accelerates toward −l whenever sin φ < mu_k cos φ, for any mu_k ≥ 0 at "
          "Case 1's φ ≈ " + Opt("reference.value_deg", p) + " deg, and without the stops it would leave the "
          "wing. No mu_k keeps it on the wing by friction; the stops do, for every mu_k. The robustness "
          "table therefore uses the baseline's mu_k = " + Opt("mass.mu_k", p) +
          ", so that its row changes the law and nothing else; the mass then reaches the −l_max stop at t = " +
          (std::isnan(t_lit) ? std::string("(never)") : Sig(t_lit, 4)) + " s in Case 1 and " +
          (std::isnan(t_lit2) ? std::string("never") : "at t = " + Sig(t_lit2, 4) + " s") +
          " in Case 2 (PID runs).\n\n";
  } else {
    md += "\n\n";
  }
  return md;
}

std::string Differences(const Ctx& x) {
  std::string md = "## Differences from the paper\n\n";
  md += "One paragraph per difference, each tied to the docs/model.md **[choice]** (and the option that switches it) "
        "that explains it.\n\n";
  return md + UnitsOfTableOne(x) + CaseTwoStart(x) + CaseOnePidDroop(x) + EffortAndChattering(x) + Adaptation(x) +
         MassMotion(x);
}

std::string Verdict(const Run* pid, const Run* smc, bool after) {
  const double a = after ? pid->extra.rmse_deg : pid->result.metrics.rmse_deg;
  const double b = after ? smc->extra.rmse_deg : smc->result.metrics.rmse_deg;
  if (BeyondAuthority(*pid) && BeyondAuthority(*smc)) return "neither: both lose control †";
  if (BeyondAuthority(*pid)) return "yes: the PID loses control †";
  if (BeyondAuthority(*smc)) return "**no**: the AISMC loses control †";
  return b < a ? "yes (" + Sig(b / a, 3) + ")" : "**no** (" + Sig(b / a, 3) + ")";
}

// One robustness table: the RMSE of every reading, over the whole run or after the transient.
std::string RobustnessTable(const ReportData& d, bool after) {
  std::string md = after ? "RMSE after " + FormatDouble(kWindowStart) + " s [deg] (the error once the transient is over):\n\n"
                         : "RMSE over the whole run [deg] (Table I's measure):\n\n";
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < d.readings.size(); ++i) {
    const Reading& reading = d.readings[i];
    std::vector<std::string> row{reading.label + (reading.extra ? " *extra*" : "")};
    for (int c = 0; c < kCaseCount; ++c) {
      const Run* pid = d.reading_runs[i][c][kPid];
      const Run* smc = d.reading_runs[i][c][kSmc];
      if (!pid || !smc) {
        row.insert(row.end(), {"n/a ¹", "n/a ¹", "n/a ¹"});
        continue;
      }
      auto value = [&](const Run* r) {
        return Sig(after ? r->extra.rmse_deg : r->result.metrics.rmse_deg, 4) + (BeyondAuthority(*r) ? " †" : "");
      };
      row.insert(row.end(), {value(pid), value(smc), Verdict(pid, smc, after)});
    }
    rows.push_back(row);
  }
  md += MarkdownTable({"reading", "Case 1 PID", "Case 1 AISMC", "Case 1: AISMC better?", "Case 2 PID",
                       "Case 2 AISMC", "Case 2: AISMC better?"},
                      "lrrlrrl", rows);
  return md + "\n";
}

// Where the conclusion holds over the whole run: the case-and-reading cells,
// those the AISMC wins, those where the PID is better, those where neither
// keeps control.
struct ConclusionCells {
  int cells = 0, wins = 0;
  std::vector<std::string> fails, neither;
};

// Calls f(i, c, pid, smc) for every reading i and case c to which the reading applies.
template <typename F>
void ForEachCell(const ReportData& d, F f) {
  for (size_t i = 0; i < d.readings.size(); ++i) {
    for (int c = 0; c < kCaseCount; ++c) {
      const Run* pid = d.reading_runs[i][c][kPid];
      const Run* smc = d.reading_runs[i][c][kSmc];
      if (pid && smc) f(i, c, *pid, *smc);
    }
  }
}

ConclusionCells CountConclusions(const ReportData& d) {
  ConclusionCells out;
  ForEachCell(d, [&](size_t i, int c, const Run& pid, const Run& smc) {
    ++out.cells;
    const std::string where = d.readings[i].label + " (Case " + std::to_string(c + 1) + ")";
    const bool pid_lost = BeyondAuthority(pid), smc_lost = BeyondAuthority(smc);
    if (pid_lost && smc_lost) {
      out.neither.push_back(where);
    } else if (pid_lost != smc_lost) {
      if (pid_lost) {
        ++out.wins;  // the AISMC keeps control where the PID loses it
      } else {
        out.fails.push_back(where);
      }
    } else if (smc.result.metrics.rmse_rad < pid.result.metrics.rmse_rad) {
      ++out.wins;
    } else {
      out.fails.push_back(where);
    }
  });
  return out;
}

// The items joined by "; ".
std::string JoinedBySemicolons(const std::vector<std::string>& items) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? "; " : "") + items[i];
  return out;
}

// The cells where both keep control, and those among them where taking the
// transient out makes the AISMC's advantage larger.
std::pair<int, int> AdvantageGrowsAfterTransient(const ReportData& d) {
  int grows = 0, valid = 0;
  ForEachCell(d, [&](size_t, int, const Run& pid, const Run& smc) {
    if (BeyondAuthority(pid) || BeyondAuthority(smc)) return;
    ++valid;
    grows += smc.extra.rmse_deg / pid.extra.rmse_deg < smc.result.metrics.rmse_deg / pid.result.metrics.rmse_deg;
  });
  return {grows, valid};
}

// The paragraph under the robustness tables: where the conclusion holds.
std::string RobustnessSummary(const ReportData& d) {
  const ConclusionCells cells = CountConclusions(d);
  std::string md = "Over the whole run the AISMC is better in " + std::to_string(cells.wins) + " of the " +
                   std::to_string(cells.cells) + " case-and-reading cells";
  if (!cells.neither.empty())
    md += "; in " + std::to_string(cells.neither.size()) + " neither controller keeps control (†): " +
          JoinedBySemicolons(cells.neither);
  md += cells.fails.empty() ? "; the PID is better in none" : "; the PID is better in " + JoinedBySemicolons(cells.fails);
  md += ". ";
  const Run* half_pid = ReadingRun(d, "J_m_half", 0, kPid);
  if (half_pid) {
    const Params& h = half_pid->params;
    md += "With J_m halved the disturbance at the stop, m g l_max / J_m = " +
          Sig(h.mass.m * h.plant.g * h.mass.l_max / h.mass.J_m, 4) + " rad/s², exceeds l u_max = " +
          Sig(AuthorityOf(h), 4) +
          " rad/s²: once the mass reaches the stop the roll is lost whatever the controller, and only a run "
          "that keeps the mass from reaching the stop survives (compare the two cases). ";
  }
  const auto [grows, valid] = AdvantageGrowsAfterTransient(d);
  md += "Taking the initial transient out (second table) makes the AISMC's advantage larger in " +
        std::to_string(grows) + " of the " + std::to_string(valid) +
        " cells where both controllers keep control: its whole-run RMSE is mostly the transient its sliding "
        "surface prescribes (difference 2), the PID's mostly the disturbance (difference 3). ";
  md += cells.fails.empty() ? "The conclusion \"the AISMC tracks better\" holds under every reading that stays within "
                              "the actuator's authority; its size does not, and it depends most on the initial error, "
                              "which the paper does not pin down.\n\n"
                            : "The conclusion \"the AISMC tracks better\" does not hold under every reading (see above); "
                              "its size depends most on the initial error, which the paper does not pin down.\n\n";
  return md;
}

std::string Robustness(const Ctx& x) {
  std::string md = "## Robustness of the conclusions\n\n";
  md += "The four runs again under each alternative reading of the model, everything else as in the baseline. "
        "\"AISMC better?\" compares the RMSE; the number in brackets is AISMC/PID. † marks a run in which |f_r| "
        "reached the actuator's authority l u_max = " + Sig(AuthorityOf(x.P(0)), 4) +
        " rad/s²: φ'' = l u + f_r then has the "
        "sign of f_r whatever u, the roll runs away by tens of degrees, and the RMSE compares nothing. "
        "Rows marked *extra* are not alternative readings of a parameter but of the set-up, added because they "
        "explain differences 2, 3 and 5. All values are in `robustness.csv` with the options of each run.\n\n";
  md += RobustnessTable(x.d, false) + RobustnessTable(x.d, true);
  md += "¹ Case 1's reference is constant: `reference.omega` does not enter it, so its row would be the "
        "baseline's.\n\n";
  return md + RobustnessSummary(x.d);
}

struct FigureText {
  std::string stem, caption;
};

std::vector<FigureText> FigureCaptions(const Ctx& x) {
  std::vector<FigureText> f;
  const std::string u_max = Opt("actuator.u_max", x.P(0));
  const char* paper_fig[2][2] = {{"Fig. 4", "Fig. 5"}, {"Fig. 6", "Fig. 7"}};
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      f.push_back({"fig" + std::to_string(4 + 2 * c + k) + "_" + CaseName(c) + "_" + ControllerName(ControllerOf(k)),
                   std::string("**") + paper_fig[c][k] + " (the paper's " + paper_fig[c][k] + "): Case " +
                       std::to_string(c + 1) + ", " + ControllerLabel(ControllerOf(k)) +
                       ".** (a) The true roll angle φ and the reference φ_d in degrees; (b) the applied control "
                       "input u in rad/s² with the ±" + u_max +
                       " limit. The 1 kHz command is drawn as its range (band) and mean over each 10 ms, so the "
                       "chattering is shown in full rather than aliased."});
    }
  }
  f.push_back({"fig8_error", "**Fig. 8 (the paper's Fig. 8): the error φ − φ_d of both controllers** in degrees, "
                             "PID dashed blue, AISMC solid red as in the paper; (a, c) the whole run of Case 1 and "
                             "Case 2, (b, d) from t = " + FormatDouble(kWindowStart) +
                             " s on, with the vertical scale fitted to that window."});
  f.push_back({"fig9_mass", "**Fig. 9 (not in the paper): the position l_m of the sliding mass** under both "
                            "controllers, in metres, (a) Case 1, (b) Case 2. Each mass event is marked at its "
                            "time and position and labelled with its kind: `stick` (comes to rest), `break-away +` / "
                            "`break-away −` (breaks away toward +l / −l; `break+` / `break-` in `events.csv`), "
                            "`end stop +` / `end stop −` (hits an end stop; `stop+` / `stop-`), "
                            "`reverse`; the dotted line is an end stop that was reached."});
  f.push_back({"fig10_disturbance",
               "**Fig. 10 (not in the paper): the true disturbance f_r = l_m m g cos φ / J_m and the AISMC's "
               "estimate f̂_r**, in rad/s², (a) Case 1, (b) Case 2. The open circles are the quasi-steady "
               "prediction of the estimate, f̂' = (f_r − f̂) / τ with τ = C/(γΓ) = " +
                   Sig(AdaptationTimeConstant(x.P(0)), 4) + " s (difference 5), computed from the run's f_r."});
  return f;
}

std::string Figures(const Ctx& x) {
  std::string md = "## Figures\n\n";
  md += "Each figure is in `figures/` as PNG (shown) and SVG, drawn by gnuplot from the CSV data in `data/` "
        "(every " + std::to_string(kDecimation) + "th sample, with u's range and mean over the samples "
        "between).\n\n";
  for (const auto& fig : FigureCaptions(x)) {
    md += "![" + fig.stem + "](figures/" + fig.stem + ".png)\n\n" + fig.caption + " [SVG](figures/" + fig.stem +
          ".svg)\n\n";
  }
  return md;
}

std::string Files() {
  std::string md = "## Files\n\n";
  md += std::string("- `metrics.csv`: `") + kMetricsColumns + "`, one row per case and controller (6 significant "
        "digits; the two `after_2s` columns are the report's own, the rest docs/model.md section 6).\n";
  md += std::string("- `robustness.csv`: `") + kRobustnessColumns + "`; `overrides` lists the options set on top "
        "of the study file and `controller.type`, as `key=value;...`.\n";
  md += std::string("- `events.csv`: `case,controller,") + kEventColumns + "`, the mass events of the four runs.\n";
  md += std::string("- `data/caseN_CONTROLLER.csv`: `") + kPlotColumns + "`, the figures' data: every " +
        std::to_string(kDecimation) + "th sample (angles in degrees, SI otherwise); `u_mean`, `u_min`, `u_max` "
        "over the commands held in the next 10 ms; `f_hat_qs` the quasi-steady prediction of f̂ (AISMC).\n";
  md += "- `data/caseN_CONTROLLER.summary.json`: the run's `summary.json` (every parameter as used, metrics, "
        "events with exact times, solver statistics).\n";
  md += "- `figures/`: the PNG and SVG of every figure.\n";
  md += "- `full/` (only with `--full-trajectories`, and git-ignored): each run's complete `trajectory.csv` "
        "(10001 rows, 17 digits, about 2 MB each) and `summary.json`.\n";
  return md;
}

}  // namespace

// The answer first: the paper's conclusions against the runs, each point
// computed from them and pointing to the section that shows it.
std::string Answer(const Ctx& x) {
  std::string md = "# Paper reproduction: PID and adaptive integral SMC on the tilt-rotor roll axis\n\n## Answer\n\n";
  bool smc_better = true;
  double rmse_ratio[kCaseCount], effort_ratio[kCaseCount], tv_ratio[kCaseCount];
  for (int c = 0; c < kCaseCount; ++c) {
    smc_better = smc_better && x.M(c, kSmc).rmse_rad < x.M(c, kPid).rmse_rad;
    rmse_ratio[c] = x.M(c, kSmc).rmse_rad / x.M(c, kPid).rmse_rad;
    effort_ratio[c] = x.M(c, kSmc).effort / x.M(c, kPid).effort;
    tv_ratio[c] = x.M(c, kSmc).tv_u / x.M(c, kPid).tv_u;
  }
  md += "- **The paper's conclusion, a lower RMSE for the AISMC than for the PID in both cases, " +
        If(smc_better, "holds in our runs", "does not hold in both of our runs") + "**: AISMC/PID = " +
        Sig(rmse_ratio[0], 3) + " (Case 1) and " + Sig(rmse_ratio[1], 3) + " (Case 2), against the paper's " +
        Sig(kPaperRmse[0][kSmc] / kPaperRmse[0][kPid], 3) + " and " +
        Sig(kPaperRmse[1][kSmc] / kPaperRmse[1][kPid], 3) + " (*Table I side by side*).\n";
  md += "- The size of the advantage differs: the *Differences from the paper* say why, each tied to a modelling "
        "choice the paper leaves open.\n";
  md += If(TableOneIsRadians(x),
           "- **Table I is in radians, not degrees**: read as degrees, its Case 1 values lie below the least RMSE any "
           "controller can reach (difference 1).\n",
           "- The unit of Table I stays open (difference 1).\n");
  md += "- **The AISMC's effort is " + SmallerIn(effort_ratio[0], effort_ratio[1]) + "**: effort AISMC/PID = " +
        Sig(effort_ratio[0], 3) + " and " + Sig(effort_ratio[1], 3) + ", and its input varies " +
        Sig(tv_ratio[0], 3) + " and " + Sig(tv_ratio[1], 3) +
        " times as much (TV(u): chattering with the sensor noise; difference 4).\n";
  const ConclusionCells cells = CountConclusions(x.d);
  md += "- Under alternative readings of the model the AISMC is better in " + std::to_string(cells.wins) + " of " +
        std::to_string(cells.cells) + " case-and-reading cells" +
        (cells.neither.empty() ? std::string()
                               : "; in " + std::to_string(cells.neither.size()) + " neither controller keeps control") +
        (cells.fails.empty() ? "; the PID in none" : "; the PID in " + std::to_string(cells.fails.size())) +
        " (*Robustness of the conclusions*).\n\n";
  return md;
}

std::string ReportMarkdown(const ReportData& data) {
  const Ctx x{data};
  const std::string calibration = data.calibration ? CalibrationMarkdown(*data.calibration, data) : "";
  return Answer(x) + Header(x) + Setup(x) + TableOne(x) + MetricsTable(x) + Differences(x) + Robustness(x) +
         LinearSection(data) + calibration + Figures(x) + Files();
}

}  // namespace tra::paper
