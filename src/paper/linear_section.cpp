#include "paper/linear_section.hpp"

#include <cmath>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "linear/analysis.hpp"
#include "paper/reproduce.hpp"

namespace tra::paper {
namespace {

std::string Opt(const std::optional<double>& v, int digits = 3) { return v ? Sig(*v, digits) : "none"; }

// The slowest pole (and, if it differs, the slowest oscillating one), in s.
std::string DominantPoles(const linear::LinearResult& r) {
  auto text = [](std::complex<double> s) {
    return Sig(s.real(), 3) + (s.imag() != 0 ? " ± " + Sig(std::fabs(s.imag()), 3) + "j" : "");
  };
  std::string out;
  for (const linear::Pole& q : r.poles) {
    if (!q.s) continue;
    out = text(*q.s);
    break;
  }
  for (const linear::Pole& q : r.poles) {
    if (q.s && q.s->imag() > 0) {
      if (out != text(*q.s)) out += "; " + text(*q.s);
      break;
    }
  }
  return out;
}

std::string Row(const Run& run) {
  const TrajectoryRow& end = run.rows.back();
  const linear::OperatingPoint op{end.t, end.phi, end.phi_dot, end.l_m, end.u_cmd, end.s, end.mass_mode};
  std::string md = "| " + std::to_string(run.case_index + 1) + " | " + ControllerLabel(run.params.controller.type) +
                   " | " + Sig(RadToDeg(op.phi), 4) + ", " + Sig(op.l_m, 3) + " | ";
  try {
    const linear::LinearResult r = linear::AnalyseAt(run.params, op);
    const linear::Margins& m = r.margins;
    md += DominantPoles(r) + " | " + Opt(m.upper_gain_margin_db) + " | " + Opt(m.lower_gain_margin_db) + " | " +
          Opt(m.phase_margin_deg) + " at " + Opt(m.gain_crossover) + " | " +
          (m.delay_margin_s ? Sig(1000 * *m.delay_margin_s, 3) + " (" + Opt(m.delay_margin_samples) + ")" : "none") +
          " | " + Sig(m.peak_sensitivity, 3) + " | " + (r.stable ? "yes" : "**no**") + " |\n";
  } catch (const UsageError& e) {
    md += "no linearisation: " + std::string(e.what()) + " | | | | | | |\n";
  }
  return md;
}

}  // namespace

std::string LinearSection(const ReportData& data) {
  std::string md = "## Poles and margins of the paper's gains\n\n";
  md += "The loop linearised about each run's end state (t = 10 s; the mass held where it is) as `tra linearize` "
        "does (docs/model.md 8, src/linear): exact zero-order hold at Ts, loop broken at the plant input. Poles in "
        "s = ln(z)/Ts [1/s], the slowest first and the slowest oscillating pair; gain margins in dB, phase "
        "margin in degrees at the gain crossover [rad/s], delay margin in ms (samples), peak sensitivity Ms. "
        "Case 2's end state lies on a moving reference: its row is a frozen-time analysis. "
        "`reports/analysis/` has the Bode and Nyquist plots and how the margins move with the plant.\n\n";
  md += "| case | controller | phi* [deg], l_m [m] | dominant poles [1/s] | upper GM [dB] | lower GM [dB] | "
        "PM [deg] at [rad/s] | delay margin [ms] (samples) | Ms | stable |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|\n";
  for (int c = 0; c < kCaseCount; ++c)
    for (int k = 0; k < kControllerCount; ++k) md += Row(data.Paper(c, k));
  return md + "\n";
}

}  // namespace tra::paper
