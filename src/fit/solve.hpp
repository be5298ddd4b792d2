// Weighted least squares by a derivative-free local NLopt algorithm on the
// sum of squares, from one start or many (the study's values, then Sobol
// points of the box). The algorithm works on the parameters scaled to
// [0, 1] by their bounds, so that its steps and tolerances are fractions of
// each range.
#pragma once

#include <string>
#include <vector>

#include "fit/evaluate.hpp"
#include "fit/options.hpp"

namespace tra::fit {

/// One local fit.
struct StartResult {
  std::string origin;         ///< "the study's values", "Sobol point K", "the profile of PARAMETER"
  std::vector<double> start;  ///< x0
  bool start_ok = false;      ///< the start itself could be evaluated
  std::string message;        ///< why not, when it could not
  double start_cost = kUnset;
  std::vector<double> x;      ///< the best point evaluated
  double cost = kUnset;       ///< its cost
  long evaluations = 0;       ///< cost evaluations (failed ones included)
  long failed = 0;            ///< of which could not be simulated (cost: the penalty)
  std::string stop;           ///< NLopt's result: XTOL_REACHED, FTOL_REACHED, MAXEVAL_REACHED, ROUNDOFF_LIMITED, ...
};

/// The start points: the problem's start, then the Sobol points 1, 2, ...
/// (Boost.Random's Joe-Kuo sequence, the first being the centre of the box)
/// mapped into the box, `count` in all.
std::vector<std::vector<double>> StartPoints(const Problem& problem, long count);

/// A local fit from x0. A candidate that cannot be simulated costs
/// 1000 * max(cost(x0), number of residuals), so the algorithm turns away from it.
/// @param threads simulations at a time within one evaluation.
StartResult LocalFit(const Residuals& residuals, const std::vector<double>& x0, const FitOptions& options,
                     int threads = 1);

}  // namespace tra::fit
