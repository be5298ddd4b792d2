// The figures of a fit (drawn by plot::DrawFigure, PNG and SVG): the data
// (or the targets) against the simulation at the start and at the optimum,
// and the weighted residuals.
#pragma once

#include <vector>

#include "fit/run.hpp"
#include "plot/figure.hpp"

namespace tra::fit {

/// What the figures show.
struct FigureInputs {
  const Problem* problem = nullptr;
  const CombinationFit* fit = nullptr;     ///< the best combination
  std::vector<TrajectoryRow> start_rows;   ///< the data run at the start (data fits)
  std::vector<TrajectoryRow> fitted_rows;  ///< and at the optimum
};

/// overlay: one panel per data column (the data as points, the simulation at
/// the start dashed and at the optimum solid) and one for the targets (each
/// target, its start and fitted values); residuals: the weighted residuals
/// (simulated - observed) / sigma, per column against t and per target.
std::vector<plot::FigureSpec> FitFigures(const FigureInputs& inputs);

}  // namespace tra::fit
