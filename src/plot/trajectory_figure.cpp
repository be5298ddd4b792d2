#include "plot/trajectory_figure.hpp"

#include <algorithm>
#include <cmath>

#include "base/format.hpp"
#include "base/number.hpp"
#include "plot/gnuplot.hpp"

namespace tra::plot {
namespace {

constexpr long kMaxPoints = 2000;

}  // namespace

TrajectoryFigureRows::TrajectoryFigureRows(long expected_rows)
    : per_bin_(std::max<long>(1, (expected_rows + kMaxPoints - 1) / kMaxPoints)) {}

void TrajectoryFigureRows::Add(const TrajectoryRow& row) {
  if (in_bin_ == 0) {
    first_ = row;
    u_sum_ = 0;
    u_min_ = u_max_ = row.u;
  }
  u_sum_ += row.u;
  u_min_ = std::min(u_min_, row.u);
  u_max_ = std::max(u_max_, row.u);
  if (++in_bin_ == per_bin_) Flush();
}

void TrajectoryFigureRows::Flush() {
  if (in_bin_ == 0) return;
  rows_.push_back({CsvNumber(first_.t), CsvNumber(RadToDeg(first_.phi)), CsvNumber(RadToDeg(first_.phi_ref)),
                   CsvNumber(u_sum_ / static_cast<double>(in_bin_)), CsvNumber(u_min_), CsvNumber(u_max_),
                   CsvNumber(first_.l_m)});
  in_bin_ = 0;
}

std::vector<std::vector<std::string>> TrajectoryFigureRows::Rows() const {
  TrajectoryFigureRows copy = *this;
  copy.Flush();
  return copy.rows_;
}

FigureSpec TrajectoryFigure(const Params& params, const TrajectoryFigureRows& rows, const std::string& title) {
  const std::string u_max = FormatDouble(params.actuator.u_max), l_max = FormatDouble(params.mass.l_max);
  const std::string d = "$run";
  FigureSpec f;
  f.stem = "trajectory";
  f.width = 1000;
  f.height = 1000;
  f.data = DataBlock("run", rows.Rows());
  f.body = "set datafile separator comma\nset multiplot layout 3,1 title " + GnuplotQuote(title) +
           " noenhanced font ',14'\nset grid\nset autoscale yfix\nset offsets 0, 0, graph 0.08, graph 0.08\n"
           "set xrange [0:" + FormatDouble(params.sim.t_end) + "]\nset lmargin at screen 0.1\n"
           "set rmargin at screen 0.74\nset key at screen 0.755, graph 1 left top Left reverse box spacing 1.3\n";
  f.body += "set title '(a) roll angle (true) and reference'\nset ylabel 'angle [deg]'\n";
  f.body += "plot " + d + " using 1:2 with lines lw 2 lc rgb '#1f4e9e' title 'φ', " + d +
            " using 1:3 with lines lw 2 dt 2 lc rgb 'black' title 'φ_d'\n";
  f.body += "set title '(b) input as applied'\nset ylabel 'u [rad/s^2]'\n";
  f.body += "plot " + d + " using 1:5:6 with filledcurves fc rgb '#c6d4ee' fs solid 1.0 noborder title 'u, range', " +
            d + " using 1:4 with lines lw 1.5 lc rgb '#1f4e9e' title 'u, mean', " + u_max +
            " with lines lw 1.5 dt 3 lc rgb '#555555' title '±u_{max}', -" + u_max +
            " with lines lw 1.5 dt 3 lc rgb '#555555' notitle\n";
  f.body += "set title '(c) sliding mass'\nset ylabel 'l_m [m]'\nset xlabel 'time t [s]'\n";
  f.body += "plot " + d + " using 1:7 with lines lw 2 lc rgb '#7a4e1f' title 'l_m', " + l_max +
            " with lines lw 1.5 dt 3 lc rgb '#555555' title 'end stops ±l_{max}', -" + l_max +
            " with lines lw 1.5 dt 3 lc rgb '#555555' notitle\n";
  f.body += "unset multiplot\n";
  return f;
}

}  // namespace tra::plot
