// The statistics at a minimum of a weighted least-squares fit: the
// Jacobian of the weighted residuals by central differences, its singular
// values, the misfit test, the Gauss-Newton covariance s^2 (J^T W J)^-1, 95 %
// intervals (checked against the profile of chi2 and replaced by the
// profile-likelihood interval where they disagree), the correlation matrix,
// and which parameters the data identify.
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
//   C = s^2 D V_r S_r^-2 V_r^T D.
//
// The misfit test and the scale s^2 (dof = n - r, r the rank):
//   - sigmas estimated (not every column and target has one): s^2 = chi2 / dof,
//     Student's t with dof degrees of freedom;
//   - sigmas given: chi2 is a test of the fit. A MISFIT is chi2 / d above the
//     upper 99.9 % point of chi2_d / d, d = max(dof, 1) (chi2 above 10.83 for
//     d = 1; about 1 + 4.4 / sqrt(d) for large d). Without a misfit s^2 = 1 and
//     the normal 97.5 % point; with one the intervals are scaled by
//     s^2 = chi2 / dof with Student's t (and refused when dof = 0: nothing is
//     left to estimate s^2 from).
// The 95 % half-width is q sqrt(C_jj) with q that 97.5 % point.
//
// The profile of parameter j is chi2 minimised over the others with x_j held
// at each of a grid of values; its 95 % interval is where it rises by
// Delta = s^2 q^2 above the minimum (3.84 = chi2_1(0.95) with the sigmas given;
// for a model linear in its parameters exactly the Gauss-Newton interval).
// CheckIntervals computes it for a parameter along a vanishing singular
// value (which has no Gauss-Newton interval), one on a bound, one whose
// Gauss-Newton interval crosses a bound, and one whose chi2 at the ends of
// its Gauss-Newton interval, along the linearised profile x + d C_j / C_jj,
// rises by less than 3/4 or more than 4/3 of Delta (far from quadratic).
// Data the fit reproduces exactly (sigmas estimated and chi2 below 1e-12
// times the sum of the squared weighted values: an rms residual below 1e-6
// of the rms value) carry no noise to set the intervals by: their
// Gauss-Newton intervals come from the simulation's numerical residue and are
// not checked.
// A parameter is IDENTIFIABLE when it has an interval, that interval lies
// inside its bounds, and (when it was profiled) the profile closes on both sides.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "fit/evaluate.hpp"
#include "fit/options.hpp"

namespace tra::fit {

/// The 95 % point of chi2 with one degree of freedom: the rise of chi2 that
/// bounds a 95 % interval with the sigmas given, and the largest difference
/// of chi2 between two minima that the data do not tell apart.
constexpr double kChi2One95 = 3.841458820694124;

/// The Jacobian of the weighted residuals at x.
struct Jacobian {
  Eigen::MatrixXd matrix;            ///< n x p, NaN in a column whose points could not be simulated
  std::vector<double> steps;         ///< h_j = jacobian_step * max(|x_j|, 0.01 range_j); empty for "sensitivity"
  std::vector<std::string> schemes;  ///< "central", or "forward"/"backward" (second order, at a bound); empty for "sensitivity"
  long evaluations = 0;              ///< cost evaluations of the differences
  long differentiated = 0;           ///< simulations with derivatives
  std::string method;                ///< "sensitivity" (exact) or "differences"
  std::string why_differences;       ///< with fit.jacobian = auto: why not the exact derivatives; empty otherwise
};

/// Computes the Jacobian at x: by fit.jacobian, the exact derivatives
/// (Residuals::Differentiate), or (r(x + h e_j) - r(x - h e_j)) / 2h, or
/// (-3 r(x) + 4 r(x + h) - r(x + 2h)) / 2h (and its mirror) where x - h or x + h
/// leaves the bounds. The 2p evaluations run on `threads` threads.
/// @param at the evaluation at x (ok).
/// @throws UsageError "fit.jacobian = sensitivity: ..." when the model has no derivatives for a reason other
///         than an obstruction at x (which falls back to differences, with the reason).
Jacobian ComputeJacobian(const Residuals& residuals, const std::vector<double>& x, const Evaluation& at,
                         const FitOptions& options, int threads);

/// One point of a profile: x_j, and chi2 minimised over the others.
struct ProfilePoint {
  double value = kUnset;
  double chi2 = kUnset;
};

/// One side of a profile: where it reaches the threshold, or why it does not.
struct ProfileSide {
  double limit = kUnset;  ///< the interval's end: the crossing, or the bound (or last point) when open
  bool closed = false;    ///< the profile rose by the threshold before the bound
  std::string why;        ///< when open
};

/// The profile of one parameter.
struct Profile {
  bool computed = false;
  std::string trigger;               ///< why it was computed
  std::vector<ProfilePoint> points;  ///< by value, the minimum's own point included
  ProfileSide lower, upper;
  long evaluations = 0;
  double lowest_chi2 = kUnset;       ///< the lowest chi2 it met (below the minimum's: that was no minimum)
  std::vector<double> lowest_x;      ///< where
};

/// One parameter at a minimum.
struct ParameterStats {
  double value = kUnset;
  double std_error = kUnset;                 ///< Gauss-Newton, with the scale s^2; NaN when there is none
  double lower95 = kUnset, upper95 = kUnset; ///< the interval reported (Gauss-Newton or profile); NaN when none
  std::string method;                        ///< "gauss-newton", "gauss-newton, unchecked", "profile"; "" when none
  double gn_lower95 = kUnset, gn_upper95 = kUnset;  ///< the Gauss-Newton interval, also where it is not reported
  /// chi2's rise at the Gauss-Newton interval's lower and upper ends along the
  /// linearised profile, over the threshold (1 for a quadratic chi2); empty when not checked.
  std::vector<double> path_rise;
  Profile profile;
  bool identifiable = true;
  std::string reason;      ///< why not, when not
  double null_weight = 0;  ///< sum of its squared components along the not-identified directions
  bool null_direction = false;  ///< it lies along them: no Gauss-Newton interval, the profile says how far it goes
};

struct Analysis {
  long residuals = 0;
  int rank = 0;
  long dof = 0;                      ///< residuals - rank
  bool absolute_sigma = false;
  double chi2 = kUnset;              ///< sum of squared weighted residuals
  double chi2_per_dof = kUnset;      ///< chi2 / dof (NaN when dof = 0)
  double misfit_threshold = kUnset;  ///< the 99.9 % point of chi2_d / d, d = max(dof, 1)
  bool misfit = false;               ///< sigmas given and chi2 / d above it
  bool exact = false;                ///< sigmas estimated and the data reproduced exactly (the header's rule)
  /// How the intervals are scaled: "given" (s^2 = 1), "estimated" (chi2 / dof, no sigmas given),
  /// "scaled" (chi2 / dof, a misfit), "refused" (no degree of freedom to estimate s^2: no interval).
  std::string scale;
  double residual_variance = kUnset; ///< s^2 (NaN when refused)
  double quantile = kUnset;          ///< the 97.5 % point used for the intervals
  double threshold = kUnset;         ///< s^2 q^2: the rise of chi2 that ends a 95 % profile interval
  double svd_tol = kUnset;
  std::vector<double> singular_values;  ///< of J D, descending, one per parameter (0 beyond the residuals' count)
  double condition_number = kUnset;     ///< largest / smallest (infinite when the smallest is 0)
  std::vector<std::vector<double>> singular_vectors;  ///< V's columns, each over the parameters
  std::vector<ParameterStats> parameters;
  std::vector<std::vector<double>> covariance;   ///< NaN in the rows and columns of parameters without one
  std::vector<std::vector<double>> correlation;  ///< same
  Eigen::MatrixXd gauss_newton_covariance;       ///< C with s^2, zero in the not-identified directions
  std::vector<std::string> notes;
};

/// The statistics at x from the evaluation there and the Jacobian: the misfit
/// test, the scale, and the Gauss-Newton intervals (a parameter whose
/// interval crosses a bound gets none here, only gn_lower95 / gn_upper95).
Analysis Analyse(const std::vector<Parameter>& parameters, bool absolute_sigma, const std::vector<double>& x,
                 const Evaluation& at, const Jacobian& jacobian, const FitOptions& options);

/// Checks each Gauss-Newton interval against the chi2 along its linearised
/// profile and computes the profile where the header says; the profile's
/// interval then replaces it, and identifiability follows the header's rule.
/// @param at the evaluation at x, the minimum analysed by Analyse.
/// @return the evaluations it made.
long CheckIntervals(const Residuals& residuals, const std::vector<double>& x, const Evaluation& at,
                    const FitOptions& options, int threads, Analysis& analysis);

/// The profile of parameter j about the minimum x (chi2 = chi2_min): each side
/// marched from x_j towards its bound, the step starting at `first_step` and
/// doubling while chi2 rises by less than a quarter of `threshold`, the others
/// re-minimised at each point (from the previous point's values), until chi2
/// has risen by `threshold` (the crossing then refined) or the bound is reached.
/// Its trigger is left empty.
Profile ProfileParameter(const Residuals& residuals, const std::vector<double>& x, double chi2_min, size_t j,
                         double threshold, double first_step, const FitOptions& options, int threads);

/// Marks every Gauss-Newton interval of `analysis` as unchecked (a minimum not profiled).
void MarkUnchecked(Analysis& analysis);

/// Student's t 97.5 % point with `dof` degrees of freedom (dof >= 1).
double StudentQuantile975(long dof);
/// The `p` point of chi2 with `dof` degrees of freedom (dof >= 1).
double Chi2Quantile(long dof, double p);

}  // namespace tra::fit
