#include "optimize/figures.hpp"

#include <algorithm>
#include <cmath>

#include "base/format.hpp"
#include "model/params.hpp"
#include "optimize/output.hpp"
#include "model/options.hpp"
#include "plot/gnuplot.hpp"

namespace tra::optimize {

using plot::DataBlock;
using plot::GnuplotQuote;

plot::FigureSpec ConvergenceFigure(const Problem& /*problem*/, const std::vector<Evaluation>& history,
                                     const std::string& title) {
  // Columns: eval, J, best J so far, phase (0 start, 1 the main algorithm or a multistart's local runs,
  // 2 the polish), failed, feasible.
  std::vector<std::vector<std::string>> rows;
  const Evaluation* best = nullptr;
  double lo = HUGE_VAL, hi = 0;
  for (const auto& e : history) {
    if (!best || Better(e, *best)) best = &e;
    const int phase = e.phase == "start" ? 0 : e.phase == "polish" ? 2 : 1;
    rows.push_back({std::to_string(e.index), CsvNumber(e.J), CsvNumber(best->J), std::to_string(phase),
                    std::to_string(e.failed > 0 ? 1 : 0), std::to_string(e.feasible ? 1 : 0)});
    if (std::isfinite(e.J) && e.J > 0) {
      lo = std::min(lo, e.J);
      hi = std::max(hi, e.J);
    }
  }
  plot::FigureSpec f;
  f.stem = "convergence";
  f.width = 1000;
  f.height = 600;
  f.data = DataBlock("conv", rows);
  f.body = "set title " + GnuplotQuote(title) + " noenhanced font ',14'\n";
  f.body += "set grid\nset xlabel 'evaluation'\nset format y '%g'\n";
  // A log scale only when J spans more than a decade (penalised failures, a global search).
  if (lo < hi && hi / lo > 10) {
    f.body += "set ylabel 'J (log scale)'\nset logscale y\nset mytics 10\n";
    f.body += "set yrange [" + FormatDouble(lo / 1.2) + ":" + FormatDouble(hi * 1.5) + "]\n";
  } else {
    f.body += "set ylabel 'J'\nset offsets 0, 0, graph 0.05, graph 0.05\n";
  }
  f.body += "set key top right box opaque\n";
  bool polish = false, infeasible = false, multistart = false;
  for (const auto& e : history) {
    polish = polish || e.phase == "polish";
    multistart = multistart || e.phase.rfind("multistart", 0) == 0;
    infeasible = infeasible || !e.feasible;
  }
  // Only the series that have points get a key entry.
  f.body += std::string("plot $conv using 1:($4 == 1 && $6 == 1 ? $2 : NaN) with points pt 7 ps 0.6 lc rgb '#7f8c8d' "
                        "title '") + (multistart ? "J, multistart (local runs from each start)" : "J, main algorithm") +
            "'";
  if (polish)
    f.body += ", $conv using 1:($4 == 2 && $6 == 1 ? $2 : NaN) with points pt 7 ps 0.6 lc rgb '#e67e22' title 'J, polish'";
  if (infeasible)
    f.body += ", $conv using 1:($6 == 0 ? $2 : NaN) with points pt 2 ps 0.9 lc rgb '#c0392b' title 'infeasible or "
              "failed (penalised)'";
  f.body += ", $conv using 1:3 with steps lw 2 lc rgb '#1f4e9e' title 'best so far', "
            "$conv using 1:($4 == 0 ? $2 : NaN) with points pt 5 ps 1.4 lc rgb 'black' title 'start'\n";
  return f;
}

plot::FigureSpec TrajectoryFigure(const std::string& stem, const std::string& title,
                                    const std::vector<std::vector<std::string>>& start_rows,
                                    const std::vector<std::vector<std::string>>& best_rows, double u_max) {
  plot::FigureSpec f;
  f.stem = stem;
  f.width = 1000;
  f.height = 950;
  f.data = DataBlock("s", start_rows) + DataBlock("b", best_rows);
  f.body = "set multiplot layout 3,1 title " + GnuplotQuote(title) + " noenhanced font ',14'\n";
  f.body += "set grid\nset autoscale yfix\nset offsets 0, 0, graph 0.06, graph 0.06\nset xlabel 'time t [s]'\n";
  f.body += "set lmargin at screen 0.09\nset rmargin at screen 0.74\n";
  f.body += "set key at screen 0.755, graph 1 left top Left reverse box\n";
  const std::string start = "lw 2 dt 2 lc rgb '#1f4e9e'", best = "lw 2 lc rgb '#c0392b'";
  f.body += "set title '(a) roll angle'\nset ylabel 'φ [deg]'\n";
  f.body += "plot $s using 1:3 with lines lw 1.5 lc rgb 'black' title 'reference φ_d', $s using 1:2 with lines " +
            start + " title 'start gains', $b using 1:2 with lines " + best + " title 'optimised gains'\n";
  f.body += "set title '(b) tracking error'\nset ylabel 'φ - φ_d [deg]'\n";
  f.body += "plot $s using 1:4 with lines " + start + " title 'start gains', $b using 1:4 with lines " + best +
            " title 'optimised gains', 0 with lines lw 1 lc rgb 'black' notitle\n";
  f.body += "set title '(c) command u (line: mean over 10 ms; band: its min-max)'\nset ylabel 'u [rad/s^2]'\n";
  f.body += "set style fill transparent solid 0.25 noborder\n";
  // The command's axis is the actuator's range, +/- u_max, in every figure (not the data's).
  f.body += "set yrange [" + FormatDouble(-1.05 * u_max) + ":" + FormatDouble(1.05 * u_max) + "]\n";
  f.body +=
      "plot $s using 1:6:7 with filledcurves lc rgb '#1f4e9e' notitle, $b using 1:6:7 with filledcurves lc rgb "
      "'#c0392b' notitle, $s using 1:5 with lines " +
      start + " title 'start gains', $b using 1:5 with lines " + best + " title 'optimised gains'\n";
  f.body += "unset multiplot\n";
  return f;
}

namespace {

// A point of a front as a data row: effort, RMSE, the seeds' range.
std::vector<std::string> PointRow(const FrontPoint& p) {
  return {CsvNumber(p.effort), CsvNumber(p.rmse_deg), CsvNumber(p.seed_lo_deg), CsvNumber(p.seed_hi_deg)};
}

// The rows (effort, RMSE, label) of the points of `points` that have a label.
std::vector<std::vector<std::string>> LabelRows(const std::vector<FrontPoint>& points) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : points)
    if (!p.label.empty()) rows.push_back({CsvNumber(p.effort), CsvNumber(p.rmse_deg), p.label});
  return rows;
}

// [lo - pad, hi + pad] with pad = `fraction` of the span (of |hi| for a single
// value), the lower end not below zero: the range of a non-negative quantity.
std::string NonNegativeRange(double lo, double hi, double fraction) {
  const double pad = fraction * (hi > lo ? hi - lo : std::fabs(hi) > 0 ? std::fabs(hi) : 1);
  return "[" + FormatDouble(std::max(0.0, lo - pad)) + ":" + FormatDouble(hi + pad) + "]";
}

}  // namespace

plot::FigureSpec ParetoFigure(const std::vector<FrontSeries>& series, const std::string& title,
                              const std::string& xlabel) {
  plot::FigureSpec f;
  f.stem = "pareto";
  f.width = 1000;
  f.height = 1100;
  // The zoom of panel (b): RMSE up to 12 % above the least, the efforts of the points in that band.
  double y_lo = HUGE_VAL;
  for (const auto& s : series)
    for (const auto& p : s.front) y_lo = std::min(y_lo, p.rmse_deg);
  const double y_hi = y_lo * 1.12;
  double x_lo = HUGE_VAL, x_hi = -HUGE_VAL;
  for (const auto& s : series)
    for (const auto* pts : {&s.front, &s.others})
      for (const auto& p : *pts)
        if (p.rmse_deg <= y_hi) {
          x_lo = std::min(x_lo, p.effort);
          x_hi = std::max(x_hi, p.effort);
        }
  // Panel (a) plots every series; panel (b) only those with a point inside its
  // ranges, so that its key lists no marker that is off the scale.
  const bool zoom = std::isfinite(x_lo) && x_hi > x_lo && std::isfinite(y_lo);
  // Panel (a): every point and error bar, padded, from zero at the least.
  double ax_lo = HUGE_VAL, ax_hi = -HUGE_VAL, ay_lo = HUGE_VAL, ay_hi = -HUGE_VAL;
  for (const auto& s : series) {
    std::vector<FrontPoint> all = s.front;
    all.insert(all.end(), s.others.begin(), s.others.end());
    all.push_back(s.start);
    for (const auto& p : all)
      for (double x : {p.effort})
        if (std::isfinite(x)) ax_lo = std::min(ax_lo, x), ax_hi = std::max(ax_hi, x);
    for (const auto& p : all)
      for (double y : {p.rmse_deg, p.seed_lo_deg, p.seed_hi_deg})
        if (std::isfinite(y)) ay_lo = std::min(ay_lo, y), ay_hi = std::max(ay_hi, y);
  }
  const double mx = zoom ? 0.03 * (x_hi - x_lo) : 0;
  auto visible = [&](const std::vector<FrontPoint>& pts) {
    if (!zoom) return !pts.empty();
    for (const auto& p : pts)
      if (p.rmse_deg >= y_lo * 0.995 && p.rmse_deg <= y_hi && p.effort >= x_lo - mx && p.effort <= x_hi + mx) return true;
    return false;
  };
  std::string plot, plot_b;
  auto add = [](std::string& to, const std::string& item) { to += (to.empty() ? "" : ", ") + item; };
  int i = 0;
  for (const auto& s : series) {
    const std::string id = std::to_string(i++);
    std::vector<std::vector<std::string>> front, others;
    for (const auto& p : s.front) front.push_back(PointRow(p));
    for (const auto& p : s.others) others.push_back(PointRow(p));
    if (!front.empty()) {
      f.data += DataBlock("front" + id, front);
      const std::string item = "$front" + id + " using 1:2 with linespoints lw 2 pt 7 ps 1.1 lc rgb '" + s.color +
                               "' title " + GnuplotQuote(s.label + " front (optimised)");
      const std::string bars = "$front" + id + " using 1:2:3:4 with yerrorbars pt 7 ps 0.5 lw 1.2 lc rgb '" + s.color +
                               "' title " + GnuplotQuote(s.label + ": range over the noise seeds");
      add(plot, bars);  // first, so that the front's markers are drawn over the bars
      add(plot, item);
      if (visible(s.front)) add(plot_b, bars), add(plot_b, item);
      const auto labelled = LabelRows(s.front);  // point 0, the one besides the requested points
      if (!labelled.empty()) {
        f.data += DataBlock("frontlabel" + id, labelled);
        const std::string labels = "$frontlabel" + id + " using 1:2:3 with labels right offset char -0.8, char 0.9 "
                                   "font ',9' noenhanced tc rgb '" + s.color + "' notitle";
        add(plot, labels);
        if (visible(s.front)) add(plot_b, labels);
      }
    }
    if (!others.empty()) {
      f.data += DataBlock("other" + id, others);
      const std::string item = "$other" + id + " using 1:2 with points pt 6 ps 1.1 lc rgb '" + s.color + "' title " +
                               GnuplotQuote(s.label + ": dominated or infeasible point of the sweep");
      // Each such point says which it is and why it is off the front.
      f.data += DataBlock("otherlabel" + id, LabelRows(s.others));
      const std::string labels = "$otherlabel" + id + " using 1:2:3 with labels left offset char 0.8, char 0.7 "
                                 "font ',9' noenhanced tc rgb '" + s.color + "' notitle";
      add(plot, item);
      add(plot, labels);
      if (visible(s.others)) add(plot_b, item), add(plot_b, labels);
    }
    f.data += DataBlock("start" + id, {PointRow(s.start)});
    const std::string item = "$start" + id + " using 1:2 with points pt 9 ps 2.6 lc rgb '" + s.color + "' title " +
                             GnuplotQuote(s.label + ", " + s.start_label);
    add(plot, item);
    if (visible({s.start})) add(plot_b, item);
  }
  if (plot_b.empty()) plot_b = plot;
  f.body = "set multiplot layout 2,1 title " + GnuplotQuote(title) + " noenhanced font ',14'\n";
  f.body += "set grid\nset format y '%g'\nset key top right box opaque\n";
  f.body += "set xlabel " + GnuplotQuote(xlabel) + "\n";
  f.body += "set ylabel 'mean RMSE of φ [deg]'\n";
  f.body += "set title '(a) the fronts and the paper''s gains'\n";
  if (ax_lo <= ax_hi) f.body += "set xrange " + NonNegativeRange(ax_lo, ax_hi, 0.04) + "\n";
  if (ay_lo <= ay_hi) f.body += "set yrange " + NonNegativeRange(ay_lo, ay_hi, 0.06) + "\n";
  f.body += "set key at graph 0.98, graph 0.8 right top\n";
  f.body += "plot " + plot + "\n";
  f.body += "set key top right\n";
  f.body += "set title '(b) zoom: RMSE within 12 % of the least'\n";
  if (zoom) {
    f.body += "set xrange [" + FormatDouble(std::max(0.0, x_lo - mx)) + ":" + FormatDouble(x_hi + mx) + "]\n";
    f.body += "set yrange [" + FormatDouble(y_lo * 0.995) + ":" + FormatDouble(y_hi) + "]\n";
  }
  f.body += "plot " + plot_b + "\n";
  f.body += "unset multiplot\n";
  return f;
}

namespace {

// "1 knee: dominated by 2", "3 epsilon: infeasible": a point drawn off the front.
std::string OffFrontLabel(const ParetoPoint& p) {
  std::string why = !p.feasible ? "infeasible"
                    : p.dominated_by >= 0 ? "dominated by " + std::to_string(p.dominated_by)
                                          : "dominated";
  return std::to_string(p.index) + " " + p.kind + ": " + why;
}

// The figure's series of one front: its non-dominated points, the others, and the study's gains.
FrontSeries Series(const ParetoFront& f) {
  FrontSeries s;
  s.label = f.controller == ControllerType::kPid ? "PID" : "AISMC";
  s.color = f.controller == ControllerType::kPid ? "#1f4e9e" : "#c0392b";
  for (const auto* p : f.Front())
    s.front.push_back({f.Cost(p->set), RadToDeg(p->set.rmse_rad), RadToDeg(p->rmse_seed_lo), RadToDeg(p->rmse_seed_hi),
                       p->index == 0 ? "0 " + p->kind + " (extra)" : ""});
  for (const auto& p : f.points)
    if (!p.feasible || p.dominated)
      s.others.push_back({f.Cost(p.set), RadToDeg(p.set.rmse_rad), RadToDeg(p.rmse_seed_lo), RadToDeg(p.rmse_seed_hi),
                          OffFrontLabel(p)});
  double lo = 0, hi = 0;
  SeedRange(f.problem, f.start, lo, hi);
  s.start = {f.Cost(f.start_set), RadToDeg(f.start_set.rmse_rad), RadToDeg(lo), RadToDeg(hi), ""};
  const Params defaults;
  bool paper = true;
  for (size_t i = 0; i < f.problem.gains.size(); ++i)
    paper = paper && f.start.x[i] == GetGain(*f.problem.gains[i], defaults.controller);
  s.start_label = paper ? "paper's gains" : "study's gains";
  return s;
}

}  // namespace

void DrawParetoFigure(const std::vector<ParetoFront>& fronts, const std::string& dir, const std::string& gnuplot) {
  std::vector<FrontSeries> series;
  for (const auto& f : fronts) series.push_back(Series(f));
  std::string scen;
  for (const auto& s : fronts.front().problem.scenarios) scen += (scen.empty() ? "" : " + ") + s.name;
  const bool tv = fronts.front().tv;
  DrawFigure(ParetoFigure(series,
                          std::string(tv ? "RMSE against TV(u)" : "RMSE against effort") + ", optimised fronts (" + scen +
                              ", " + std::to_string(fronts.front().problem.seeds) + " seed(s) each)",
                          tv ? "mean total variation of u over the scenario set [rad/s²]"
                             : "mean effort ∫u² dt over the scenario set [rad²/s³]"),
             dir, gnuplot);
}


std::vector<std::string> DrawOutputFigures(const Study& c, const OptimizationOutcome& outcome, const std::string& dir,
                                           const std::string& gnuplot) {
  std::vector<std::string> written;
  const Problem& problem = c.problem;
  const Evaluation& best = outcome.best_evaluation();
  DrawFigure(ConvergenceFigure(problem, outcome.history,
                               "Convergence: " + std::string(ControllerName(problem.controller)) + ", " + c.plan.main.algorithm +
                                   (c.plan.polish ? " then " + c.plan.polish_stage.algorithm : std::string()) +
                                   ", J " + Significant(outcome.start().J, 4) + " → " + Significant(best.J, 4)),
             dir, gnuplot);
  written.push_back("convergence.png/.svg");
  for (size_t s = 0; s < problem.scenarios.size(); ++s) {
    const long sample = static_cast<long>(s) * problem.PerScenario();
    const auto* noise = problem.scenarios[s].noise.get();
    const auto start_rows = TrajectoryPlotRows(problem.SampleParams(sample, problem.start), noise);
    const auto best_rows = TrajectoryPlotRows(problem.SampleParams(sample, best.x), noise);
    const std::string stem = "trajectories_" + problem.scenarios[s].name;
    DrawFigure(TrajectoryFigure(stem,
                                problem.scenarios[s].name + " (seed " + std::to_string(problem.SeedOf(sample)) +
                                    "), " + ControllerName(problem.controller) + ": start against optimised gains",
                                start_rows, best_rows, problem.scenarios[s].params.actuator.u_max),
               dir, gnuplot);
    written.push_back(stem + ".png/.svg");
  }
  return written;
}

}  // namespace tra::optimize
