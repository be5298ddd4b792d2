// The figure of one run, as `tra simulate --plot` draws it: (a) the roll angle and its reference,
// (b) the applied input with the actuator limit, (c) the sliding mass's position with the end stops,
// in the style of the paper's Figs. 4-7 and 9.
#pragma once

#include <string>
#include <vector>

#include "model/events.hpp"
#include "model/params.hpp"
#include "plot/figure.hpp"

namespace tra::plot {

/// Collects the rows a trajectory figure needs, thinned to at most about 2000 points: each point is
/// a bin of consecutive rows with its first angle, reference and mass position and its input's
/// mean, least and largest value (so that a chattering input shows as a band, not as aliasing).
class TrajectoryFigureRows {
 public:
  explicit TrajectoryFigureRows(long expected_rows);
  void Add(const TrajectoryRow& row);
  /// CSV rows: t, phi_deg, phi_ref_deg, u_mean, u_min, u_max, l_m.
  std::vector<std::vector<std::string>> Rows() const;

 private:
  long per_bin_ = 1, in_bin_ = 0;
  TrajectoryRow first_;
  double u_sum_ = 0, u_min_ = 0, u_max_ = 0;
  std::vector<std::vector<std::string>> rows_;
  void Flush();
};

/// The figure "trajectory" (trajectory.png and .svg) of a run of `params` from its rows; `title` heads it.
FigureSpec TrajectoryFigure(const Params& params, const TrajectoryFigureRows& rows, const std::string& title);

}  // namespace tra::plot
