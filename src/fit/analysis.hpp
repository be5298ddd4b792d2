// The statistics at the optimum of a weighted least-squares fit: the
// Jacobian of the weighted residuals by central differences, its singular
// values, the Gauss-Newton covariance s^2 (J^T W J)^-1, 95 % intervals, the
// correlation matrix, and which parameters the data cannot identify.
//
// With r_i = (y_sim,i - y_i) / sigma_i the weighted residuals, J = dr/dx
// already holds W^(1/2), so J^T J = J^T W J of the unweighted residuals. The
// singular values are those of J D, D = diag(upper_j - lower_j): each column
// measured over its parameter's range, so that the condition number and the
// threshold do not depend on the parameters' units. Directions whose singular
// value is below svd_tol times the largest are not identified; the covariance
// is the truncated pseudo-inverse, i.e. that of the other directions with
// those held fixed:
//
//   C = s^2 D V_r S_r^-2 V_r^T D,
//
// s^2 = 1 when every sigma is given, else the residual variance estimate
// chi2 / (n - r) (r the rank), and the 95 % half-width is q sqrt(C_jj) with q
// the normal 97.5 % point (sigmas given) or Student's t with n - r degrees
// of freedom (estimated).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "fit/evaluate.hpp"
#include "fit/options.hpp"

namespace tra::fit {

/// The Jacobian of the weighted residuals at x.
struct Jacobian {
  Eigen::MatrixXd matrix;            ///< n x p, NaN in a column whose points could not be simulated
  std::vector<double> steps;         ///< h_j = jacobian_step * max(|x_j|, 0.01 range_j)
  std::vector<std::string> schemes;  ///< "central", or "forward"/"backward" (second order, at a bound)
  long evaluations = 0;
};

/// Computes the Jacobian at x: (r(x + h e_j) - r(x - h e_j)) / 2h, or
/// (-3 r(x) + 4 r(x + h) - r(x + 2h)) / 2h (and its mirror) where x - h or x + h
/// leaves the bounds. The 2p evaluations run on `threads` threads.
/// @param at the evaluation at x (ok).
Jacobian ComputeJacobian(const Evaluator& evaluator, const std::vector<double>& x, const Evaluation& at,
                         const FitOptions& options, int threads);

/// One parameter at the optimum.
struct ParameterStats {
  double value = kUnset;
  double std_error = kUnset;        ///< NaN when not identifiable
  double lower95 = kUnset, upper95 = kUnset;
  bool identifiable = true;
  std::string reason;               ///< why not, when not
  double null_weight = 0;           ///< sum of its squared components along the not-identified directions
};

struct Analysis {
  long residuals = 0;
  int rank = 0;
  long dof = 0;                      ///< residuals - rank
  bool absolute_sigma = false;
  double chi2 = kUnset;              ///< sum of squared weighted residuals
  double residual_variance = kUnset; ///< s^2: 1 with the sigmas given, else chi2 / dof
  double quantile = kUnset;          ///< the 97.5 % point used for the intervals
  double svd_tol = kUnset;
  std::vector<double> singular_values;  ///< of J D, descending, one per parameter (0 beyond the residuals' count)
  double condition_number = kUnset;     ///< largest / smallest (infinite when the smallest is 0)
  std::vector<std::vector<double>> singular_vectors;  ///< V's columns, each over the parameters
  std::vector<ParameterStats> parameters;
  std::vector<std::vector<double>> covariance;   ///< NaN in the rows and columns of parameters not identified
  std::vector<std::vector<double>> correlation;  ///< same
  std::vector<std::string> notes;
};

/// The statistics at x from the evaluation there and the Jacobian.
Analysis Analyse(const Problem& problem, const std::vector<double>& x, const Evaluation& at, const Jacobian& jacobian,
                 const FitOptions& options);

/// Student's t 97.5 % point with `dof` degrees of freedom (dof >= 1).
double StudentQuantile975(long dof);

}  // namespace tra::fit
