#include "linear/output.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "base/format.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "model/options.hpp"
#include "plot/figure.hpp"
#include "plot/gnuplot.hpp"

namespace tra::linear {
namespace {

constexpr double kPi = 3.14159265358979323846;

nlohmann::json Matrix(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json System(const StateSpace& g) {
  return {{"A", Matrix(g.A)}, {"B", Matrix(g.B)}, {"C", Matrix(g.C)}, {"D", Matrix(g.D)}, {"Ts", g.Ts}};
}

nlohmann::json Optional(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json PoleJson(const Pole& q, bool discrete) {
  nlohmann::json j;
  if (discrete) j["z"] = {q.z.real(), q.z.imag()};
  j["s"] = q.s ? nlohmann::json{q.s->real(), q.s->imag()} : nlohmann::json(nullptr);
  j["damping"] = q.damping;
  j["natural_frequency"] = q.natural_frequency;
  return j;
}

nlohmann::json MarginsJson(const Margins& m) {
  return {{"upper_gain_margin_db", Optional(m.upper_gain_margin_db)},
          {"upper_phase_crossover", Optional(m.upper_phase_crossover)},
          {"lower_gain_margin_db", Optional(m.lower_gain_margin_db)},
          {"lower_phase_crossover", Optional(m.lower_phase_crossover)},
          {"phase_margin_deg", Optional(m.phase_margin_deg)},
          {"gain_crossover", Optional(m.gain_crossover)},
          {"delay_margin_s", Optional(m.delay_margin_s)},
          {"delay_margin_crossover", Optional(m.delay_margin_crossover)},
          {"delay_margin_samples", Optional(m.delay_margin_samples)},
          {"delay_margin_fraction", Optional(m.delay_margin_fraction)},
          {"peak_sensitivity", m.peak_sensitivity},
          {"peak_sensitivity_frequency", m.peak_sensitivity_frequency},
          {"modulus_margin", 1.0 / m.peak_sensitivity},
          {"gain_crossovers", m.gain_crossovers},
          {"phase_crossovers", m.phase_crossovers}};
}

// {"lower", "upper"}, an unbounded side null; null for an unstable loop.
nlohmann::json GainRangeJson(const std::optional<GainRange>& g) {
  if (!g) return nullptr;
  return {{"lower", g->lower}, {"upper", std::isfinite(g->upper) ? nlohmann::json(g->upper) : nlohmann::json(nullptr)}};
}

// A number of the terminal table (a plain double converts), or "none" for a
// margin that does not exist.
std::string Num(const std::optional<double>& v, int digits = 5) { return v ? Significant(*v, digits) : "none"; }

std::string Complex(std::complex<double> z) {
  std::ostringstream os;
  os << Num(z.real(), 8) << (z.imag() < 0 ? " - " : " + ") << Num(std::fabs(z.imag()), 6) << "j";
  return os.str();
}

// One row per frequency: w, |L| dB, phase deg (unwrapped), Re L, Im L.
std::vector<std::vector<std::string>> ResponseRows(const LinearResult& r, const FrequencyRange& range) {
  std::vector<std::vector<std::string>> rows;
  const std::vector<double> grid = FrequencyGrid(r.model.loop, range);
  const size_t step = std::max<size_t>(1, grid.size() / 2000);
  double previous = 0, offset = 0;
  for (size_t i = 0; i < grid.size(); i += step) {
    const std::complex<double> l = r.model.loop.FrequencyResponse(grid[i])(0, 0);
    double phase = std::arg(l) * 180.0 / kPi;
    if (!rows.empty()) {
      while (phase + offset - previous > 180) offset -= 360;
      while (phase + offset - previous < -180) offset += 360;
    }
    previous = phase + offset;
    rows.push_back({FormatDouble(grid[i]), FormatDouble(20 * std::log10(std::abs(l))), FormatDouble(previous),
                    FormatDouble(l.real()), FormatDouble(l.imag())});
  }
  return rows;
}

std::string Label(const std::string& text, double x, double y, const std::string& coords = "first") {
  return "set label " + plot::GnuplotQuote(text) + " at " + coords + " " + FormatDouble(x) + ", " + coords + " " +
         FormatDouble(y) + " front\n";
}

std::string VerticalLine(double w, const std::string& color) {
  return "set arrow from " + FormatDouble(w) + ", graph 0 to " + FormatDouble(w) + ", graph 1 nohead lc rgb '" +
         color + "' dt 2\n";
}

// The vertical marks of the Bode plot, and their key entries (a mark is an arrow, which has none).
struct BodeMark {
  std::optional<double> w;
  const char* color;
  std::string what;
};

std::vector<BodeMark> BodeMarkList(const Margins& m) {
  return {{m.gain_crossover, "#1f7a1f", "gain crossover |L| = 1 (phase margin)"},
          {m.upper_phase_crossover, "#c0392b", "phase crossover of the upper gain margin"},
          {m.lower_phase_crossover, "#8e44ad", "phase crossover of the lower gain margin"}};
}

std::string BodeMarks(const Margins& m) {
  std::string out;
  for (const BodeMark& mark : BodeMarkList(m))
    if (mark.w) out += VerticalLine(*mark.w, mark.color);
  return out;
}

std::string BodeKeyEntries(const Margins& m) {
  std::string out;
  for (const BodeMark& mark : BodeMarkList(m))
    if (mark.w)
      out += ", NaN with lines dt 2 lc rgb '" + std::string(mark.color) + "' title " +
             plot::GnuplotQuote(mark.what + ", " + Num(*mark.w, 4) + " rad/s");
  return out;
}

std::string MarginText(const Margins& m) {
  return "PM " + Num(m.phase_margin_deg, 4) + " deg at " + Num(m.gain_crossover, 4) + " rad/s, GM " +
         Num(m.upper_gain_margin_db, 4) + " dB at " + Num(m.upper_phase_crossover, 4) + " rad/s" +
         (m.lower_gain_margin_db ? ", lower GM " + Num(m.lower_gain_margin_db, 4) + " dB" : std::string()) +
         ", delay margin " + Num(m.delay_margin_s, 4) + " s";
}

plot::FigureSpec BodeFigure(const LinearResult& r, const FrequencyRange& range, const std::string& title) {
  const Margins& m = r.margins;
  plot::FigureSpec f;
  f.stem = "bode";
  f.width = 1000;
  f.height = 800;
  f.data = plot::DataBlock("L", ResponseRows(r, range));
  const std::vector<double> grid = FrequencyGrid(r.model.loop, range);
  // The x axis ends a little past the response's last frequency (a sampled loop's Nyquist frequency,
  // whose mark then stands clear of the frame), the curves keep a margin from the frame, and the key
  // (top right, where |L| has fallen below 0 dB) says what each dashed line marks.
  f.body = "set datafile separator comma\nset multiplot layout 2,1 title " +
           plot::GnuplotQuote("Bode plot of the loop L, broken at the plant input: " + title) +
           " noenhanced\nset title " + plot::GnuplotQuote(MarginText(m)) +
           " noenhanced\nset grid\nset logscale x\nset xrange [" + FormatDouble(grid.front()) + ":" +
           FormatDouble(grid.back() * 1.5) + "]\nset autoscale yfix\nset offsets 0, 0, graph 0.08, graph 0.08\n" +
           "set key top right box opaque noenhanced font ',9'\n" + BodeMarks(m) +
           "set ylabel '|L| [dB]'\nplot $L using 1:2 with lines lw 2 lc rgb '#1f4e9e' title '|L|', 0 with lines lc "
           "rgb '#555555' title '0 dB'" +
           BodeKeyEntries(m) + "\n" +
           "set ylabel 'arg L [deg]'\nunset title\nset key off\nset xlabel 'frequency w [rad/s]'\n" +
           "plot $L using 1:3 with lines lw 2 lc rgb '#1f4e9e', -180 with lines lc rgb '#555555'\nunset multiplot\n";
  return f;
}

plot::FigureSpec NyquistFigure(const LinearResult& r, const FrequencyRange& range, const std::string& title) {
  const Margins& m = r.margins;
  plot::FigureSpec f;
  f.stem = "nyquist";
  f.width = 900;
  f.height = 850;
  f.data = plot::DataBlock("L", ResponseRows(r, range));
  std::string marks = Label("-1", -1.0, 0.08);
  if (m.upper_gain_margin_db) {
    const double x = -std::pow(10.0, -*m.upper_gain_margin_db / 20.0);
    marks += "set object circle at " + FormatDouble(x) + ",0 size 0.03 fc rgb '#c0392b' fs solid front\n" +
             Label("GM " + Num(m.upper_gain_margin_db, 4) + " dB", x, -0.15);
  }
  if (m.lower_gain_margin_db) {
    const double x = -std::pow(10.0, -*m.lower_gain_margin_db / 20.0);
    if (x > -3.0)
      marks += "set object circle at " + FormatDouble(x) + ",0 size 0.03 fc rgb '#8e44ad' fs solid front\n" +
               Label("lower GM " + Num(m.lower_gain_margin_db, 4) + " dB", x, 0.15);
  }
  if (m.gain_crossover) {
    const std::complex<double> l = r.model.loop.FrequencyResponse(*m.gain_crossover)(0, 0);
    marks += "set object circle at " + FormatDouble(l.real()) + "," + FormatDouble(l.imag()) +
             " size 0.03 fc rgb '#1f7a1f' fs solid front\n" +
             Label("PM " + Num(m.phase_margin_deg, 4) + " deg", l.real() + 0.05, l.imag() - 0.1);
  }
  f.body = "set datafile separator comma\nset title " +
           plot::GnuplotQuote("Nyquist plot of L: " + title) +
           " noenhanced\nset grid\nset size ratio -1\nset xrange [-3:1.5]\nset yrange [-2.5:2.5]\n"
           "set xlabel 'Re L'\nset ylabel 'Im L'\nset key bottom right\nset parametric\nset trange [0:2*pi]\n"
           "set object circle at -1,0 size 0.025 fc rgb 'black' fs solid front\n" +
           marks +
           "plot $L using 4:5 with lines lw 2 lc rgb '#1f4e9e' title 'L(e^{jwTs}), 0 < w < pi/Ts', "
           "$L using 4:(-$5) with lines lw 1 dt 2 lc rgb '#1f4e9e' title 'negative frequencies', "
           "cos(t), sin(t) with lines lc rgb '#555555' title 'unit circle'\n";
  return f;
}

}  // namespace

std::string EffectivenessRangeText(const GainRange& eta, int digits) {
  return "(" + Significant(eta.lower, digits) + ", " +
         (std::isfinite(eta.upper) ? Significant(eta.upper, digits) : std::string("inf")) + ")";
}

std::string Caption(const Params& p, const LinearResult& r) {
  return std::string(ControllerLabel(p.controller.type)) + ", operating point t = " + Num(r.model.op.t, 6) +
         " s, phi* = " + Num(RadToDeg(r.model.op.phi), 5) + " deg, l_m = " + Num(r.model.op.l_m, 5) + " m";
}

nlohmann::json LinearJson(const Params& p, const LinearizeOptions& options, const LinearResult& r) {
  const LinearModel& m = r.model;
  nlohmann::json j;
  j["operating_point"] = {{"t", m.op.t},         {"phi", m.op.phi},   {"phi_deg", RadToDeg(m.op.phi)},
                          {"omega", m.op.omega}, {"l_m", m.op.l_m},   {"u_cmd", m.op.u_cmd},
                          {"s", m.op.s},         {"mass_mode", m.op.mass_mode}, {"a", m.a}};
  j["plant"] = System(m.plant);
  if (!p.continuous()) j["plant_sampled"] = System(m.plant_sampled);
  j["controller"] = System(m.controller);
  j["loop"] = System(m.loop);
  j["closed_loop"] = System(m.noise_to_input);
  j["stable"] = r.stable;
  nlohmann::json poles = nlohmann::json::array();
  for (const Pole& q : r.poles) poles.push_back(PoleJson(q, !p.continuous()));
  j["poles"] = poles;
  j["margins"] = MarginsJson(r.margins);
  j["noise_to_input_gain"] = Optional(r.noise_to_input_gain);
  j["stable_gain_range"] = GainRangeJson(r.stable_gain_range);
  j["stable_effectiveness"] = GainRangeJson(StableEffectiveness(p, r));
  j["parameters"] = ResolvedParameters(p);
  j["linearize"] = LinearizeTable().Json(options)["linearize"];
  return j;
}

std::string LinearTable(const Params& p, const LinearResult& r) {
  const LinearModel& m = r.model;
  const Margins& g = r.margins;
  std::ostringstream os;
  os << Caption(p, r) << (m.op.mass_mode != 0 ? " (the mass was moving there; held)" : "") << ", a = " << Num(m.a)
     << " 1/s^2\n"
     << "closed loop " << (r.stable ? "stable" : "UNSTABLE") << "; poles, slowest first:\n";
  for (const Pole& q : r.poles) {
    if (q.z.imag() < 0) continue;  // its conjugate is listed
    os << "  " << (p.continuous() ? "" : "z = " + Complex(q.z) + "  ") << "s = " << (q.s ? Complex(*q.s) : "-inf")
       << " 1/s  damping " << Num(q.damping, 4) << "  wn " << Num(q.natural_frequency, 5) << " rad/s\n";
  }
  os << "upper gain margin   " << Num(g.upper_gain_margin_db) << " dB at " << Num(g.upper_phase_crossover)
     << " rad/s\n"
     << "lower gain margin   " << Num(g.lower_gain_margin_db) << " dB at " << Num(g.lower_phase_crossover)
     << " rad/s\n"
     << "phase margin        " << Num(g.phase_margin_deg) << " deg at " << Num(g.gain_crossover) << " rad/s\n"
     << "delay margin        " << Num(g.delay_margin_s) << " s";
  if (g.delay_margin_samples)
    os << " = " << Num(g.delay_margin_samples) << " samples (fraction " << Num(g.delay_margin_fraction, 3) << ")";
  os << "\npeak sensitivity Ms " << Num(g.peak_sensitivity) << " at " << Num(g.peak_sensitivity_frequency)
     << " rad/s (modulus margin " << Num(1.0 / g.peak_sensitivity) << ")\n"
     << "noise to input      " << Num(r.noise_to_input_gain) << " (RMS u per RMS angle noise, rad/s^2 per rad)\n";
  if (const auto eta = StableEffectiveness(p, r))
    os << "stable for actuator.effectiveness in " << EffectivenessRangeText(*eta)
       << (eta->lower > 0 ? " (conditionally stable: a weaker actuator destabilises it too)" : "") << "\n";
  if (p.actuator.lagged() && !p.continuous() && p.actuator.tau < 1e-9 * p.controller.sample_time)
    os << "note: actuator.tau = " << FormatDouble(p.actuator.tau) << " s relaxes within "
       << Num(p.actuator.tau / p.controller.sample_time, 2)
       << " of a sample; the discretisation is exact, and the loop is that without a lag to that order\n";
  return os.str();
}

void DrawLinearFigures(const LinearResult& r, const FrequencyRange& range, const std::string& title,
                       const std::string& dir, const std::string& gnuplot) {
  plot::DrawFigure(BodeFigure(r, range, title), dir, gnuplot);
  plot::DrawFigure(NyquistFigure(r, range, title), dir, gnuplot);
}

}  // namespace tra::linear
