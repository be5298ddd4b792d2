// The figures of `tra optimize` and `tra pareto` (and of the optimisation
// report, which shows them), as figure specs drawn by plot::DrawFigure (PNG
// and SVG; gnuplot started without a shell, the data inline).
#pragma once

#include <string>
#include <vector>

#include "optimize/objective.hpp"
#include "optimize/pareto.hpp"
#include "optimize/run.hpp"
#include "optimize/setup.hpp"
#include "plot/figure.hpp"

namespace tra::optimize {

/// convergence: J of every evaluation (log scale, by phase) and the best so far.
plot::FigureSpec ConvergenceFigure(const Problem& problem, const std::vector<Evaluation>& history,
                                     const std::string& title);

/// trajectories_<name>: start against optimised for one scenario (first
/// seed): phi with the reference, the error, and u (mean with its min-max band
/// over each 10 ms) on the axis -u_max .. u_max [rad/s^2] (1.05 x, the same in every figure).
plot::FigureSpec TrajectoryFigure(const std::string& stem, const std::string& title,
                                    const std::vector<std::vector<std::string>>& start_rows,
                                    const std::vector<std::vector<std::string>>& best_rows, double u_max);

/// One point of a front, for the figure.
struct FrontPoint {
  double effort, rmse_deg;
  double seed_lo_deg = 0, seed_hi_deg = 0;  ///< the range over the noise seeds (error bar; equal to rmse_deg with one seed)
  std::string label;  ///< written beside a point off the front ("1 knee: dominated by 2"); empty: none
};
struct FrontSeries {
  std::string label;     ///< "PID", "AISMC"
  std::string color;
  std::vector<FrontPoint> front;   ///< non-dominated points, by effort
  std::vector<FrontPoint> others;  ///< dominated or infeasible points
  FrontPoint start;                ///< the paper's (study's) gains
  std::string start_label;
};

/// pareto: RMSE against effort for each controller, start gains marked, the
/// points off the front labelled. Both quantities are non-negative: no axis
/// reaches below zero.
plot::FigureSpec ParetoFigure(const std::vector<FrontSeries>& series, const std::string& title,
                              const std::string& xlabel = "mean effort ∫u² dt over the scenario set [rad²/s³]");

/// Draws pareto.png/.svg of the fronts into `dir`.
void DrawParetoFigure(const std::vector<ParetoFront>& fronts, const std::string& dir, const std::string& gnuplot);

/// Draws the convergence and trajectory figures (PNG and SVG) of an optimisation into `dir`.
/// @return what was drawn ("convergence.png/.svg", ...).
std::vector<std::string> DrawOutputFigures(const Study& study, const OptimizationOutcome& outcome, const std::string& dir,
                                           const std::string& gnuplot);

}  // namespace tra::optimize
