#include "fit/figures.hpp"

#include <cmath>
#include <string>

#include "base/format.hpp"
#include "plot/gnuplot.hpp"

namespace tra::fit {
namespace {

using plot::DataBlock;
using plot::GnuplotQuote;
using Rows = std::vector<std::vector<std::string>>;

// At most this many rows of a trajectory are drawn: every k-th row.
constexpr size_t kMaxDrawnRows = 2000;

// t and the data's columns of every k-th row (and the last).
Rows TrajectoryRows(const Problem& problem, const std::vector<TrajectoryRow>& rows) {
  Rows out;
  const size_t step = rows.size() / kMaxDrawnRows + 1;
  for (size_t k = 0; k < rows.size(); ++k) {
    if (k % step != 0 && k + 1 != rows.size()) continue;
    std::vector<std::string> row = {General(rows[k].t, 8, "")};
    for (const DataColumn& c : problem.data->columns) row.push_back(General(rows[k].*(c.column->field), 8, ""));
    out.push_back(row);
  }
  return out;
}

Rows DataRows(const DataSet& data) {
  Rows out;
  for (size_t i = 0; i < data.t.size(); ++i) {
    std::vector<std::string> row = {General(data.t[i], 8, "")};
    for (const DataColumn& c : data.columns) row.push_back(General(c.values[i], 8, ""));
    out.push_back(row);
  }
  return out;
}

// Per data value: t, column number (1-based), weighted residual.
Rows ResidualRows(const DataSet& data, const std::vector<double>& residuals) {
  Rows out;
  size_t next = 0;
  for (size_t i = 0; i < data.t.size(); ++i)
    for (size_t c = 0; c < data.columns.size(); ++c)
      if (!std::isnan(data.columns[c].values[i]))
        out.push_back({General(data.t[i], 8, ""), std::to_string(c + 1), General(residuals.at(next++), 8, "")});
  return out;
}

// Per target: number, observed, start, fitted, weighted residual, key.
Rows TargetRows(const Problem& problem, const CombinationFit& fit) {
  Rows out;
  const size_t first = problem.residual_count() - problem.targets.size();
  for (size_t i = 0; i < problem.targets.size(); ++i) {
    const Target& t = problem.targets[i];
    const double start = fit.at_start.ok ? fit.at_start.simulated[first + i] : NAN;
    out.push_back({std::to_string(i + 1), General(t.value, 8, ""), General(start, 8, ""),
                   General(fit.Best().at.simulated[first + i], 8, ""),
                   General(fit.Best().at.residuals[first + i], 8, ""), t.key});
  }
  return out;
}

std::string Setup(int panels, const std::string& title) {
  return "set multiplot layout " + std::to_string(panels) + ",1 title " + GnuplotQuote(title) +
         " noenhanced font ',14'\nset grid\nset key outside right top box noenhanced\nset lmargin 12\n";
}

std::string OverlayBody(const FigureInputs& in, int panels) {
  const Problem& problem = *in.problem;
  std::string body = Setup(panels, "tra fit: data and simulation at the start and at the optimum");
  if (problem.data) {
    for (size_t c = 0; c < problem.data->columns.size(); ++c) {
      const TrajectoryColumn& col = *problem.data->columns[c].column;
      const std::string u = std::to_string(c + 2);
      body += std::string("set xlabel 't [s]'\nset ylabel ") + GnuplotQuote(std::string(col.name) + " [" + col.unit + "]") +
              " noenhanced\n";
      body += "plot $data using 1:" + u + " with points pt 7 ps 0.5 lc rgb '#555555' title 'data', ";
      if (!in.start_rows.empty())
        body += "$start using 1:" + u + " with lines lw 1.5 dt 2 lc rgb '#1f4e9e' title 'start', ";
      body += "$fitted using 1:" + u + " with lines lw 2 lc rgb '#c0392b' title 'fitted'\n";
    }
  }
  if (!problem.targets.empty()) {
    body += "set xlabel 'target'\nset ylabel 'value'\nset xrange [0.5:" + std::to_string(problem.targets.size()) +
            ".5]\nset xtics rotate by -20 noenhanced\n";
    body += "plot $targets using 1:2:xtic(6) with points pt 5 ps 1.6 lc rgb '#555555' title 'target', "
            "$targets using 1:3 with points pt 6 ps 1.6 lc rgb '#1f4e9e' title 'start', "
            "$targets using 1:4 with points pt 7 ps 1.4 lc rgb '#c0392b' title 'fitted'\n";
  }
  return body + "unset multiplot\n";
}

std::string ResidualBody(const FigureInputs& in, int panels) {
  const Problem& problem = *in.problem;
  std::string body = Setup(panels, "tra fit: weighted residuals (simulated - observed) / sigma at the optimum");
  if (problem.data) {
    for (size_t c = 0; c < problem.data->columns.size(); ++c) {
      const std::string name = problem.data->columns[c].column->name;
      body += "set xlabel 't [s]'\nset ylabel " + GnuplotQuote(name + " residual [sigma]") + " noenhanced\n";
      body += "plot $res using 1:($2 == " + std::to_string(c + 1) +
              " ? $3 : NaN) with points pt 7 ps 0.5 lc rgb '#c0392b' title " + GnuplotQuote(name) + " noenhanced" +
              ", 0 with lines lc rgb 'black' notitle\n";
    }
  }
  if (!problem.targets.empty()) {
    body += "set xlabel 'target'\nset ylabel 'residual [sigma]'\nset xrange [0.5:" +
            std::to_string(problem.targets.size()) + ".5]\nset xtics rotate by -20 noenhanced\n";
    body += "set style fill solid 0.6\nplot $targets using 1:5:xtic(6) with boxes lc rgb '#c0392b' title 'targets', "
            "0 with lines lc rgb 'black' notitle\n";
  }
  return body + "unset multiplot\n";
}

}  // namespace

std::vector<plot::FigureSpec> FitFigures(const FigureInputs& in) {
  const Problem& problem = *in.problem;
  const int panels = (problem.data ? static_cast<int>(problem.data->columns.size()) : 0) + (problem.targets.empty() ? 0 : 1);
  std::string data;
  if (problem.data) {
    data += DataBlock("data", DataRows(*problem.data)) + DataBlock("fitted", TrajectoryRows(problem, in.fitted_rows));
    if (!in.start_rows.empty()) data += DataBlock("start", TrajectoryRows(problem, in.start_rows));
    data += DataBlock("res", ResidualRows(*problem.data, in.fit->Best().at.residuals));
  }
  if (!problem.targets.empty()) data += DataBlock("targets", TargetRows(problem, *in.fit));
  plot::FigureSpec overlay, residuals;
  overlay.stem = "overlay";
  residuals.stem = "residuals";
  for (plot::FigureSpec* f : {&overlay, &residuals}) {
    f->width = 1100;
    f->height = 120 + 300 * panels;
    f->data = data;
  }
  overlay.body = OverlayBody(in, panels);
  residuals.body = ResidualBody(in, panels);
  return {overlay, residuals};
}

}  // namespace tra::fit
