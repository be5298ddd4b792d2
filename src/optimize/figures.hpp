// The figures of `tra optimize` and `tra pareto`, as gnuplot scripts run by
// report::RunGnuplot (gnuplot started without a shell, the data inline).
#pragma once

#include <string>
#include <vector>

#include "optimize/objective.hpp"
#include "optimize/run.hpp"
#include "report/figures.hpp"

namespace tra::optimize {

/// convergence: J of every evaluation (log scale, by phase) and the best so far.
report::FigureSpec ConvergenceFigure(const Problem& problem, const std::vector<Evaluation>& history,
                                     const std::string& title);

/// trajectories_<name>: start against optimised for one scenario (first
/// seed): phi with the reference, the error, and u (mean with its min-max band
/// over each 10 ms).
report::FigureSpec TrajectoryFigure(const std::string& stem, const std::string& title,
                                    const std::vector<std::vector<std::string>>& start_rows,
                                    const std::vector<std::vector<std::string>>& best_rows);

/// One point of a front, for the figure.
struct FrontPoint {
  double effort, rmse_deg;
};
struct FrontSeries {
  std::string label;     ///< "PID", "AISMC"
  std::string color;
  std::vector<FrontPoint> front;   ///< non-dominated points, by effort
  std::vector<FrontPoint> others;  ///< dominated or infeasible points
  FrontPoint start;                ///< the paper's (study's) gains
  std::string start_label;
};

/// pareto: RMSE against effort for each controller, start gains marked.
report::FigureSpec ParetoFigure(const std::vector<FrontSeries>& series, const std::string& title);

/// Runs the figure's script (PNG and SVG into dir/STEM.png, .svg).
void DrawFigure(const report::FigureSpec& figure, const std::string& dir, const std::string& gnuplot);

}  // namespace tra::optimize
