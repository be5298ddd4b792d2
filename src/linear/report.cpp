#include "linear/report.hpp"

#include <cmath>
#include <optional>
#include <vector>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "linear/analysis.hpp"
#include "linear/output.hpp"
#include "model/options.hpp"

namespace tra::linear {
namespace {

// A number of the report (a plain double converts), or "none" for a margin
// that does not exist.
std::string N(const std::optional<double>& v, int digits = 3) { return v ? Significant(*v, digits) : "none"; }

// One analysis, or why there is none.
struct Entry {
  Params params;
  std::optional<LinearResult> result;
  std::string refusal;
};

Entry AnalyseEntry(const Params& p, std::optional<double> t_op) {
  Entry e{p, std::nullopt, ""};
  try {
    e.result = linear::Analyse(p, t_op);
  } catch (const UsageError& err) {
    e.refusal = err.what();
  } catch (const SimulationFailure& err) {
    e.refusal = err.what();
  }
  return e;
}

Params WithController(Params p, ControllerType type) {
  p.controller.type = type;
  return p;
}

std::string Stem(ControllerType type, bool at_start) {
  return std::string(ControllerName(type)) + (at_start ? "_t0" : "_end");
}

std::string PolesText(const LinearResult& r) {
  std::vector<std::string> items;
  for (const Pole& q : r.poles) {
    if (!q.s || q.z.imag() < 0) continue;
    items.push_back(N(q.s->real()) + (q.s->imag() > 0 ? " ± " + N(q.s->imag()) + "j" : ""));
  }
  return Join(items, ", ");
}

// The actuator effectiveness range of a stable loop, bold when it is bounded below (conditionally stable).
std::string EffectivenessCell(const Entry& e) {
  const auto eta = StableEffectiveness(e.params, *e.result);
  if (!eta) return "none";
  const std::string text = EffectivenessRangeText(*eta, 3);
  return eta->lower > 0 ? "**" + text + "**" : text;
}

std::string MarginCells(const Entry& e) {
  if (!e.result) return MarkdownCell("no linearisation: " + e.refusal) + " | | | | | |";
  const Margins& m = e.result->margins;
  return N(m.upper_gain_margin_db) + " | " + N(m.lower_gain_margin_db) + " | " + N(m.phase_margin_deg) + " | " +
         (m.delay_margin_s ? N(1000 * *m.delay_margin_s) + " (" + N(m.delay_margin_samples) + ")" : "none") + " | " +
         N(m.peak_sensitivity) + " | " + (e.result->stable ? "yes" : "**no**") + " | " + EffectivenessCell(e);
}

std::string OperatingPointsSection(const std::vector<Entry>& points) {
  std::string md = "## The paper's gains at the Case 1 operating points\n\n";
  md += "| controller | t [s] | phi* [deg] | l_m [m] | a [1/s^2] | closed-loop poles s [1/s] | upper GM [dB] | "
        "lower GM [dB] | PM [deg] | delay margin [ms] (samples) | Ms | stable | stable for effectiveness | noise to input |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Entry& e : points) {
    const LinearResult& r = *e.result;
    md += std::string("| ") + ControllerLabel(e.params.controller.type) + " | " + N(r.model.op.t) + " | " +
          N(RadToDeg(r.model.op.phi), 4) + " | " + N(r.model.op.l_m) + " | " + N(r.model.a, 4) + " | " +
          PolesText(r) + " | " + MarginCells(e) + " | " + N(r.noise_to_input_gain) + " |\n";
  }
  md += "\nPoles in s = ln(z)/Ts, one of each conjugate pair; the noise-to-input gain is the RMS of u [rad/s^2] "
        "per unit RMS of white angle noise [rad] (with the paper's 0.115 deg = 0.002 rad of noise, the RMS of u "
        "from the noise alone is 0.002 times it). *Stable for effectiveness* is the range of actuator.effectiveness over "
        "which the linear loop stays stable (the loop gain is proportional to it), in bold where it is bounded below: "
        "such a loop is conditionally stable, and a weaker actuator destabilises it as a stronger one does.\n\n";
  return md;
}

// One sweep: the option's values, each analysed at the end of Case 1.
std::string Sweep(const Params& base, const std::string& option, const std::vector<std::string>& values,
                  const std::string& unit, std::vector<std::vector<Entry>>& out) {
  std::string md = "### " + option + "\n\n| controller | " + option + " [" + unit +
                   "] | upper GM [dB] | lower GM [dB] | PM [deg] | delay margin [ms] (samples) | Ms | stable | "
                   "stable for effectiveness |\n|---|---|---|---|---|---|---|---|---|\n";
  for (ControllerType type : {ControllerType::kPid, ControllerType::kAismc}) {
    std::vector<Entry> row;
    for (const std::string& v : values) {
      Params p = WithController(base, type);
      SetOption(p, option, v);
      row.push_back(AnalyseEntry(p, std::nullopt));
      md += std::string("| ") + ControllerLabel(type) + " | " + v + " | " + MarginCells(row.back()) + " |\n";
    }
    out.push_back(row);
  }
  return md + "\n";
}

// The first value of a sweep row whose loop is unstable or has no linearisation, and why; empty if none.
std::string FirstUnstable(const std::vector<Entry>& row, const std::string& option) {
  for (const Entry& e : row) {
    const std::string v = FindOption(option)->get(e.params);
    if (!e.result) return v + ", where there is no linear loop to analyse (" + e.refusal + ")";
    if (!e.result->stable) return v + ", where the linear loop is unstable";
  }
  return "";
}

std::string Reading(const std::vector<Entry>& points, const std::vector<std::vector<Entry>>& sweeps) {
  std::string md = "## What this shows\n\n";
  for (size_t i = 0; i < 2; ++i) {
    const Entry& end = points[2 * i];
    const LinearResult& r = *end.result;
    const Margins& m = r.margins;
    const std::string who = ControllerLabel(end.params.controller.type);
    md += "- **" + who + "** at the end of Case 1: the delay margin is " + N(m.delay_margin_samples) +
          " samples (" + N(1000 * m.delay_margin_s.value_or(0)) + " ms), so a computation delay of " +
          N(std::ceil(m.delay_margin_samples.value_or(0)), 3) +
          " whole samples destabilises the loop; the gain can rise by " + N(m.upper_gain_margin_db) +
          " dB (a factor " + N(m.upper_gain_margin_db ? std::pow(10.0, *m.upper_gain_margin_db / 20) : 0.0) +
          " on actuator.effectiveness) before it does.";
    if (m.lower_gain_margin_db) {
      const double k = std::pow(10.0, *m.lower_gain_margin_db / 20);
      md += " The loop is only **conditionally stable**: it also goes unstable if its gain falls by " +
            N(-*m.lower_gain_margin_db) + " dB, i.e. if actuator.effectiveness drops below " + N(k) + " (a loss of " +
            N(100 * (1 - k)) + " % of the rotor's effectiveness); a margin quoted as the upper gain margin alone "
            "hides that a weaker actuator can destabilise it too.";
    } else {
      md += " It has no lower gain margin: reducing the gain (a loss of rotor effectiveness) does not "
            "destabilise the linear loop.";
    }
    if (r.noise_to_input_gain)
      md += " Angle noise of the paper's 0.115 deg alone gives an RMS input of " +
            N(*r.noise_to_input_gain * DegToRad(end.params.sensor.noise_std_deg)) + " rad/s^2.";
    md += "\n";
  }
  const char* names[3] = {"mass.J_m", "actuator.tau", "controller.delay_samples"};
  for (int s = 0; s < 3; ++s) {
    for (size_t c = 0; c < 2; ++c) {
      const std::vector<Entry>& row = sweeps[static_cast<size_t>(2 * s) + c];
      const std::string first = FirstUnstable(row, names[s]);
      md += std::string("- ") + ControllerLabel(c == 0 ? ControllerType::kPid : ControllerType::kAismc) + ", " +
            names[s] + ": " +
            (first.empty() ? "the linear loop is stable over the whole sweep." : "the first value without a stable "
                                                                                 "linear loop is " + first + ".") +
            "\n";
    }
  }
  md += "\nThese are small-signal statements about a loop at rest at its operating point. They do not cover large "
        "transients, where the input may be limited or the AISMC outside its boundary layer (`tra linearize` "
        "refuses such operating points, as in the sweeps below), nor the sliding of the mass, which is held where "
        "it is.\n\n";
  md += "With an integral in both controllers and the plant's poles on the imaginary axis (a < 0), |L| is infinite "
        "at zero frequency and at sqrt(-a): the Nyquist plot runs to infinity there, and the margins are read off "
        "its finite crossings.\n\n";
  return md;
}

void DrawFigures(const std::vector<Entry>& points, const std::string& dir, const std::string& gnuplot,
                 std::ostream& out) {
  EnsureWritableDir(dir + "/figures");
  for (const Entry& e : points) {
    const std::string sub = dir + "/figures/" + Stem(e.params.controller.type, e.result->model.op.t == 0);
    EnsureWritableDir(sub);
    DrawLinearFigures(*e.result, FrequencyRange{}, Caption(e.params, *e.result), sub, gnuplot);
    out << "wrote " << sub << "/bode.png/.svg and nyquist.png/.svg\n";
  }
}

}  // namespace

void WriteAnalysisReport(const Params& base, const std::string& dir, bool figures, const std::string& gnuplot,
                         std::ostream& out) {
  EnsureWritableDir(dir);
  std::vector<Entry> points;
  for (ControllerType type : {ControllerType::kPid, ControllerType::kAismc})
    for (std::optional<double> t : {std::optional<double>{}, std::optional<double>{0.0}})
      points.push_back(AnalyseEntry(WithController(base, type), t));
  for (const Entry& e : points)
    if (!e.result) throw UsageError("the report needs the paper's operating points: " + e.refusal);
  // The sweeps first: the reading of them opens the report.
  std::vector<std::vector<Entry>> sweeps;
  std::string sweep_md = Sweep(base, "mass.J_m", {"0.25", "0.5", "1.25", "2.5", "5"}, "kg m^2", sweeps);
  sweep_md += Sweep(base, "actuator.tau", {"0", "0.005", "0.01", "0.02", "0.05", "0.1"}, "s", sweeps);
  sweep_md += Sweep(base, "controller.delay_samples", {"0", "1", "2", "5", "10", "20", "40"}, "samples", sweeps);
  std::string md = "# Linear analysis of the paper's controllers\n\n";
  md += Reading(points, sweeps);
  md += "## How it was computed\n\n";
  md += std::string("Regenerate with `") + kAnalysisCommand +
        "` from the repository root (after the build of the top-level README); nothing here is edited by hand. "
        "Each analysis is `tra linearize` (docs/model.md section 8, `src/linear`): the loop linearised about the state "
        "of the Case 1 simulation (paper gains, 1 kHz, noise seed 1) at the end, t = 10 s (the mass at rest at "
        "its -l_max stop), and at t = 0 (the mass at l_init, the roll angle at -10 deg).\n\n";
  md += "The mass is held where it is; the hold is an exact zero-order hold; the loop is broken at the plant "
        "input.\n\n";
  md += OperatingPointsSection(points);
  md += "## Bode and Nyquist plots\n\n";
  for (const Entry& e : points) {
    const std::string stem = "figures/" + Stem(e.params.controller.type, e.result->model.op.t == 0);
    md += "**" + Caption(e.params, *e.result) + "**\n\n![bode](" + stem + "/bode.png) ![nyquist](" + stem +
          "/nyquist.png)\n\n";
  }
  md += "## How the margins move\n\nAt the end of Case 1, one option changed at a time (the simulation to the "
        "operating point is rerun with it).\n\n";
  md += sweep_md;
  WriteFileAtomically(dir + "/README.md", md);
  out << "wrote " << dir << "/README.md\n";
  if (figures) DrawFigures(points, dir, gnuplot, out);
}

}  // namespace tra::linear
