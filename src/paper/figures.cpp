#include "paper/figures.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "base/format.hpp"
#include "model/options.hpp"
#include "plot/gnuplot.hpp"
#include "paper/analysis.hpp"

namespace tra::paper {
namespace {

using plot::DataBlock;
using plot::FigureSpec;

// Column numbers of kPlotColumns, 1-based as gnuplot counts.
enum Column { kT = 1, kPhiDeg, kPhiDDeg, kEDeg, kU, kUMean, kUMin, kUMax, kLm, kFr, kFhat, kMode, kFhatQs };

const char* kColor[kControllerCount] = {"#1f4e9e", "#c0392b"};  // PID blue, AISMC red (the paper's Fig. 8)
const char* kBand[kControllerCount] = {"#a9c1ea", "#f2b8b0"};
const char* kDash[kControllerCount] = {"2", "1"};               // PID dashed, AISMC solid (Fig. 8)
const char* kGrey = "#555555";

std::string BlockName(int case_index, int controller_index, const char* what) {
  return std::string(what) + "_" + CaseName(case_index) + "_" + ControllerName(ControllerOf(controller_index));
}

std::string CaseLabel(int case_index) { return "Case " + std::to_string(case_index + 1); }

// An event's label in a figure: its kind in words, the sign of an end stop
// or a break-away written as a minus or plus sign that cannot be read as a
// word cut at a hyphen.
const char* EventLabel(EventKind kind) {
  switch (kind) {
    case EventKind::kStick: return "stick";
    case EventKind::kReverse: return "reverse";
    case EventKind::kBreakPlus: return "break-away +";
    case EventKind::kBreakMinus: return "break-away −";
    case EventKind::kStopPlus: return "end stop +";
    case EventKind::kStopMinus: return "end stop −";
  }
  return "?";
}

// The data blocks of the given runs ("d_caseN_C" rows, "ev_caseN_C" events:
// EventRows and the event's label as a 4th column).
std::string Blocks(const PaperRuns& runs, const std::vector<std::pair<int, int>>& which, bool events) {
  std::string out;
  for (const auto& [c, k] : which) {
    out += DataBlock(BlockName(c, k, "d"), PlotRows(*runs[c][k]));
    if (events) {
      auto rows = EventRows(*runs[c][k]);
      for (size_t i = 0; i < rows.size(); ++i) rows[i].push_back(EventLabel(runs[c][k]->result.events[i].kind));
      if (!rows.empty()) out += DataBlock(BlockName(c, k, "ev"), rows);
    }
  }
  return out;
}

std::string Col(int column) { return std::to_string(column); }

// Settings of every panel: a grid, y ranges fitted to the data plus a margin
// (so that curves and limit lines never sit on the frame).
const char* kPanelSettings =
    "set grid\nset autoscale yfix\nset offsets 0, 0, graph 0.06, graph 0.06\nset xlabel 'time t [s]'\n";

// Single-column figures: the same plot area in every panel, the keys in a
// column on the right where they cover no data.
const char* kColumnLayout =
    "set lmargin at screen 0.09\nset rmargin at screen 0.72\n"
    "set key at screen 0.735, graph 1 left top Left reverse box spacing 1.3\n";

// `layout_options`: margins and spacing of the panels, if not gnuplot's own.
std::string Multiplot(int rows, int cols, const std::string& title, const std::string& layout_options = "") {
  return "set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + layout_options + " title '" +
         title + "' font ',15'\n";
}

// A figure of panels: its size, its data blocks, then the multiplot line
// and the settings every panel shares.
FigureSpec PanelFigure(const std::string& stem, int width, int height, std::string data, const std::string& multiplot) {
  FigureSpec f;
  f.stem = stem;
  f.width = width;
  f.height = height;
  f.data = std::move(data);
  f.body = multiplot + kPanelSettings;
  return f;
}

std::string XRange(double from, double to) { return "set xrange [" + FormatDouble(from) + ":" + FormatDouble(to) + "]\n"; }

// Figs. 4-7: (a) phi and phi_d, (b) u, for one case and controller.
FigureSpec ResponseFigure(const PaperRuns& runs, int figure_number, int c, int k) {
  const Run& run = *runs[c][k];
  const std::string d = "$" + BlockName(c, k, "d");
  const std::string u_max = FormatDouble(run.params.actuator.u_max);
  FigureSpec f = PanelFigure(
      "fig" + std::to_string(figure_number) + "_" + CaseName(c) + "_" + ControllerName(ControllerOf(k)), 1000, 800,
      Blocks(runs, {{c, k}}, false),
      Multiplot(2, 1, "Fig. " + std::to_string(figure_number) + ": " + CaseLabel(c) + ", " + ControllerLabel(ControllerOf(k))));
  f.body += kColumnLayout;
  f.body += XRange(0, run.params.sim.t_end);
  f.body += "set ylabel 'roll angle [deg]'\n";
  f.body += "set title '(a) roll angle φ (true angle) and reference φ_d'\n";
  f.body += "plot " + d + " using 1:" + Col(kPhiDeg) + " with lines lw 2 lc rgb '" + kColor[k] +
            "' title 'φ', " + d + " using 1:" + Col(kPhiDDeg) +
            " with lines lw 2 dt 2 lc rgb 'black' title 'φ_d'\n";
  f.body += "set ylabel 'u [rad/s^2]'\n";
  f.body += "set title '(b) control input u as applied (limit ±" + u_max + " rad/s^2)'\n";
  f.body += "plot " + d + " using 1:" + Col(kUMin) + ":" + Col(kUMax) + " with filledcurves fc rgb '" + kBand[k] +
            "' fs solid 1.0 noborder title 'u, 10 ms range', " + d + " using 1:" + Col(kUMean) +
            " with lines lw 1.5 lc rgb '" + kColor[k] + "' title 'u, 10 ms mean', " + u_max +
            " with lines lw 1.5 dt 3 lc rgb '" + kGrey + "' title '±u_{max}', -" + u_max +
            " with lines lw 1.5 dt 3 lc rgb '" + kGrey + "' notitle\n";
  f.body += "unset multiplot\n";
  return f;
}

// Fig. 8: the error of both controllers, per case, whole run and after the transient.
FigureSpec ErrorFigure(const PaperRuns& runs) {
  // The panels leave a strip at the bottom of the figure for the one key of
  // the four panels (the same two curves in each), clear of the title.
  FigureSpec f = PanelFigure("fig8_error", 1300, 950, Blocks(runs, {{0, 0}, {0, 1}, {1, 0}, {1, 1}}, false),
                              Multiplot(2, 2, "Fig. 8: tracking error e_φ = φ − φ_d, PID and AISMC",
                                        " margins 0.07, 0.98, 0.13, 0.91 spacing 0.08, 0.12"));
  f.body += "set ylabel 'e_φ [deg]'\n";
  f.body += "set key at screen 0.5, screen 0.015 center bottom horizontal box width 1\n";
  const char letters[] = "abcd";
  for (int c = 0; c < kCaseCount; ++c) {
    for (int zoom = 0; zoom < 2; ++zoom) {
      const double t_end = runs[c][0]->params.sim.t_end;
      // A run no longer than the window has no zoom: the panel shows it whole.
      const double from = zoom && kWindowStart < t_end ? kWindowStart : 0.0;
      // The one key is panel (a)'s: a panel without key entries would still draw an empty key box, a
      // stray line below the key.
      if (c != 0 || zoom != 0) f.body += "unset key\n";
      f.body += std::string("set title '(") + letters[2 * c + zoom] + ") " + CaseLabel(c) +
                (from > 0 ? ", t ≥ " + FormatDouble(from) + " s (zoom)'\n" : ", whole run'\n");
      f.body += XRange(from, t_end);
      f.body += "plot ";
      for (int k = 0; k < kControllerCount; ++k) {
        const std::string d = "$" + BlockName(c, k, "d");
        // Zoomed panels plot only the window, so that the y range fits it.
        const std::string x = from > 0 ? "($1 >= " + FormatDouble(from) + " ? $1 : NaN)" : "1";
        f.body += std::string(k ? ", " : "") + d + " using " + x + ":" + Col(kEDeg) + " with lines lw 2 dt " +
                  kDash[k] + " lc rgb '" + kColor[k] + "' " +
                  (c == 0 && zoom == 0 ? std::string("title '") + ControllerLabel(ControllerOf(k)) + "'" : "notitle");
      }
      f.body += ", 0 with lines lw 1 lc rgb 'black' notitle\n";
    }
  }
  f.body += "unset multiplot\n";
  return f;
}

// The mass position l_m(t) of both controllers with the events, per case.
FigureSpec MassFigure(const PaperRuns& runs) {
  FigureSpec f = PanelFigure("fig9_mass", 1000, 850, Blocks(runs, {{0, 0}, {0, 1}, {1, 0}, {1, 1}}, true),
                              Multiplot(2, 1, "Fig. 9: position l_m of the sliding mass, with its events"));
  f.body += kColumnLayout;
  f.body += "set ylabel 'l_m [m]'\nset offsets 0, 0, graph 0.12, graph 0.12\n";
  for (int c = 0; c < kCaseCount; ++c) {
    const Params& p = runs[c][0]->params;
    f.body += std::string("set title '(") + (c ? "b" : "a") + ") " + CaseLabel(c) +
              ", PID and AISMC: events at (t, l_m), labelled with their kind'\n";
    f.body += XRange(0, p.sim.t_end);
    bool stop_plus = false, stop_minus = false;
    for (int k = 0; k < kControllerCount; ++k) {
      for (const auto& e : runs[c][k]->result.events) {
        stop_plus = stop_plus || e.kind == EventKind::kStopPlus;
        stop_minus = stop_minus || e.kind == EventKind::kStopMinus;
      }
    }
    f.body += "plot ";
    for (int k = 0; k < kControllerCount; ++k) {
      const std::string d = "$" + BlockName(c, k, "d");
      f.body += std::string(k ? ", " : "") + d + " using 1:" + Col(kLm) + " with lines lw 2 dt " + kDash[k] +
                " lc rgb '" + kColor[k] + "' title 'l_m, " + ControllerLabel(ControllerOf(k)) + "'";
    }
    for (int k = 0; k < kControllerCount; ++k) {
      if (runs[c][k]->result.events.empty()) continue;
      const std::string ev = "$" + BlockName(c, k, "ev");
      // PID labels below the point, AISMC labels above, so that they do not collide; an end stop's label
      // to the right of its point as well, where the mass rests on the stop and no curve passes.
      const std::string side = k ? "1.1" : "-1.1";
      f.body += ", " + ev + " using 1:3:(stringcolumn(4) eq 'end stop −' || stringcolumn(4) eq 'end stop +' ? '' : "
                "stringcolumn(4)) with labels point pt " + (k ? "7" : "5") + " ps 1.4 lc rgb '" + kColor[k] +
                "' tc rgb '" + kColor[k] + "' offset char 0," + side + " font ',11' notitle";
      f.body += ", " + ev + " using 1:3:(stringcolumn(4) eq 'end stop −' || stringcolumn(4) eq 'end stop +' ? "
                "stringcolumn(4) : '') with labels left tc rgb '" + kColor[k] + "' offset char 1.5," + side +
                " font ',11' notitle";
      f.body += std::string(", NaN with points pt ") + (k ? "7" : "5") + " ps 1.4 lc rgb '" + kColor[k] +
                "' title 'events, " + ControllerLabel(ControllerOf(k)) + "'";
    }
    const std::string l_max = FormatDouble(p.mass.l_max);
    if (stop_minus)
      f.body += ", -" + l_max + " with lines lw 1.5 dt 3 lc rgb '" + kGrey + "' title 'end stop −l_{max}'";
    if (stop_plus)
      f.body += ", " + l_max + " with lines lw 1.5 dt 3 lc rgb '" + kGrey + "' title 'end stop +l_{max}'";
    f.body += "\n";
  }
  f.body += "unset multiplot\n";
  return f;
}

// The true disturbance f_r and the AISMC's estimate f_hat, per case.
FigureSpec DisturbanceFigure(const PaperRuns& runs) {
  FigureSpec f = PanelFigure("fig10_disturbance", 1000, 850, Blocks(runs, {{0, 1}, {1, 1}}, false),
                              Multiplot(2, 1, "Fig. 10: disturbance f_r and the AISMC estimate f̂_r"));
  f.body += kColumnLayout;
  f.body += "set ylabel 'f [rad/s^2]'\n";
  for (int c = 0; c < kCaseCount; ++c) {
    const std::string d = "$" + BlockName(c, 1, "d");
    f.body += std::string("set title '(") + (c ? "b" : "a") + ") " + CaseLabel(c) +
              ", AISMC: f_r = l_m m g cos φ / J_m, its estimate f̂_r'\n";
    f.body += XRange(0, runs[c][1]->params.sim.t_end);
    // The estimate is the one line of f_hat; its quasi-steady prediction is
    // drawn as about 25 open circles on it, so that where the two coincide
    // the figure shows one curve, checked at the circles.
    const size_t rows = (runs[c][1]->rows.size() + kDecimation - 1) / kDecimation;  // PlotRows' count
    const std::string every = std::to_string(std::max<size_t>(1, rows / 25));
    f.body += "plot " + d + " using 1:" + Col(kFr) + " with lines lw 2 lc rgb '" + kColor[1] +
              "' title 'f_r (true)', " + d + " using 1:" + Col(kFhat) +
              " with lines lw 2 lc rgb 'black' title 'f̂_r, the estimate', " + d + " using 1:" + Col(kFhatQs) +
              " every " + every + " with points pt 6 ps 1.3 lw 1.5 lc rgb '#1e8449' title 'f̂_r predicted (quasi-steady)', " +
              "0 with lines lw 1 lc rgb '" + kGrey + "' notitle\n";
  }
  f.body += "unset multiplot\n";
  return f;
}

}  // namespace

std::vector<std::vector<std::string>> PlotRows(const Run& run) {
  if (run.rows.empty()) throw std::invalid_argument("PlotRows: the run kept no rows");
  std::vector<std::vector<std::string>> out;
  const size_t n = run.rows.size();
  const std::vector<double> estimate = QuasiSteadyEstimate(run.params, run.rows);
  for (size_t k = 0; k < n; k += kDecimation) {
    const TrajectoryRow& r = run.rows[k];
    // The commands held on [t_k, t_k + 10 ms): rows k .. k+9 (the last row's
    // command acts after the end, so the final bin is that row alone).
    size_t end = std::min(k + kDecimation, n - 1);
    if (end <= k) end = k + 1;
    double sum = 0, lo = r.u, hi = r.u;
    for (size_t j = k; j < end; ++j) {
      sum += run.rows[j].u;
      lo = std::min(lo, run.rows[j].u);
      hi = std::max(hi, run.rows[j].u);
    }
    const double mean = sum / static_cast<double>(end - k);
    const std::string qs = run.params.controller.type == ControllerType::kAismc ? CsvNumber(estimate[k]) : "";
    out.push_back({CsvNumber(r.t), CsvNumber(RadToDeg(r.phi)), CsvNumber(RadToDeg(r.phi_ref)),
                   CsvNumber(RadToDeg(r.phi - r.phi_ref)), CsvNumber(r.u), CsvNumber(mean), CsvNumber(lo),
                   CsvNumber(hi), CsvNumber(r.l_m), CsvNumber(r.f_r), CsvNumber(r.f_hat),
                   std::to_string(r.mass_mode), qs});
  }
  return out;
}

std::vector<std::vector<std::string>> EventRows(const Run& run) {
  if (run.rows.empty()) throw std::invalid_argument("EventRows: the run kept no rows");
  std::vector<std::vector<std::string>> out;
  const double step = run.params.GridStep();
  const long last = static_cast<long>(run.rows.size()) - 1;
  for (const MassEvent& e : run.result.events) {
    const long k = std::clamp(static_cast<long>(std::floor(e.t / step)), 0L, last);
    const long k1 = std::min(k + 1, last);
    const TrajectoryRow& a = run.rows[k];
    const TrajectoryRow& b = run.rows[k1];
    double l = a.l_m;
    switch (e.kind) {
      case EventKind::kStopPlus: l = run.params.mass.l_max; break;
      case EventKind::kStopMinus: l = -run.params.mass.l_max; break;
      case EventKind::kStick: l = b.l_m; break;
      case EventKind::kBreakPlus:
      case EventKind::kBreakMinus: l = a.l_m; break;
      case EventKind::kReverse:
        l = b.t > a.t ? a.l_m + (b.l_m - a.l_m) * (e.t - a.t) / (b.t - a.t) : a.l_m;
        break;
    }
    out.push_back({CsvNumber(e.t), EventName(e.kind), CsvNumber(l)});
  }
  return out;
}

std::vector<FigureSpec> PaperFigures(const PaperRuns& runs) {
  return {ResponseFigure(runs, 4, 0, 0), ResponseFigure(runs, 5, 0, 1), ResponseFigure(runs, 6, 1, 0),
          ResponseFigure(runs, 7, 1, 1), ErrorFigure(runs),          MassFigure(runs),
          DisturbanceFigure(runs)};
}

}  // namespace tra::paper
