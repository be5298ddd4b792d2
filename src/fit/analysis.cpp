#include "fit/analysis.hpp"

#include <cmath>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"

namespace tra::fit {
namespace {

constexpr double kNormal975 = 1.959963984540054;
// A parameter with more than this squared component along the directions the
// data do not determine is not identified (a component above 0.1).
constexpr double kNullWeight = 0.01;

// The points of column j: offsets (in units of h) and their weights in the difference.
struct Stencil {
  std::string scheme;
  std::vector<double> offsets, weights;
};

Stencil ChooseStencil(const Parameter& p, double x, double h) {
  if (x - h >= p.lower && x + h <= p.upper) return {"central", {-1, 1}, {-0.5, 0.5}};
  if (x + 2 * h <= p.upper) return {"forward", {1, 2}, {2.0, -0.5}};     // and -1.5 r(x)
  return {"backward", {-1, -2}, {-2.0, 0.5}};                             // and +1.5 r(x)
}

double CenterWeight(const Stencil& s) { return s.scheme == "central" ? 0.0 : (s.scheme == "forward" ? -1.5 : 1.5); }

ParameterStats NotIdentified(double value, std::string reason, double null_weight) {
  ParameterStats s;
  s.value = value;
  s.identifiable = false;
  s.reason = std::move(reason);
  s.null_weight = null_weight;
  return s;
}

// The truncated covariance (range-scaled) from the SVD, and the rank.
Eigen::MatrixXd ScaledCovariance(const Eigen::JacobiSVD<Eigen::MatrixXd>& svd, int rank) {
  const Eigen::MatrixXd& V = svd.matrixV();
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(V.rows(), V.rows());
  for (int k = 0; k < rank; ++k) {
    const double s = svd.singularValues()(k);
    c += V.col(k) * V.col(k).transpose() / (s * s);
  }
  return c;
}

std::string Interval(double lo, double hi) { return "[" + FormatDouble(lo) + ", " + FormatDouble(hi) + "]"; }

// Fills the per-parameter statistics from the covariance and the flags.
void Intervals(const std::vector<Parameter>& parameters, const std::vector<double>& x, const Eigen::MatrixXd& jd,
               const Eigen::JacobiSVD<Eigen::MatrixXd>& svd, const Eigen::MatrixXd& cov, Analysis& a) {
  const size_t p = parameters.size();
  const Eigen::MatrixXd& V = svd.matrixV();
  for (size_t j = 0; j < p; ++j) {
    const Parameter& par = parameters[j];
    double null_weight = 0;
    for (long k = a.rank; k < V.cols(); ++k) null_weight += V(static_cast<long>(j), k) * V(static_cast<long>(j), k);
    if (!jd.col(static_cast<long>(j)).allFinite()) {
      a.parameters.push_back(NotIdentified(x[j], "the model cannot be simulated at the Jacobian's steps", 1.0));
    } else if (null_weight > kNullWeight && a.scale != "refused") {
      a.parameters.push_back(NotIdentified(
          x[j], "lies along a singular value below fit.svd_tol = " + FormatDouble(a.svd_tol) +
                    " times the largest: the data do not determine it", null_weight));
      a.parameters.back().null_direction = true;
    } else if (a.scale == "refused") {
      a.parameters.push_back(NotIdentified(
          x[j], a.absolute_sigma
                    ? "no interval: the misfit leaves no degree of freedom to scale the intervals by chi2/dof"
                    : "no degree of freedom is left to estimate the residual variance (give fit.sigma.* for every "
                      "column and target to use the sigmas as they are)",
          null_weight));
    } else {
      ParameterStats s;
      s.value = x[j];
      s.null_weight = null_weight;
      s.std_error = std::sqrt(cov(static_cast<long>(j), static_cast<long>(j)));
      const double half = a.quantile * s.std_error;
      s.gn_lower95 = x[j] - half;
      s.gn_upper95 = x[j] + half;
      if (s.gn_lower95 > par.lower && s.gn_upper95 < par.upper) {
        s.lower95 = s.gn_lower95;
        s.upper95 = s.gn_upper95;
        s.method = "gauss-newton";
      } else {
        s.identifiable = false;
        s.reason = "its Gauss-Newton interval " + Interval(s.gn_lower95, s.gn_upper95) + " crosses its bounds " +
                   Interval(par.lower, par.upper);
      }
      a.parameters.push_back(s);
    }
  }
}

void Matrices(const Eigen::MatrixXd& cov, Analysis& a) {
  const size_t p = a.parameters.size();
  a.covariance.assign(p, std::vector<double>(p, kUnset));
  a.correlation.assign(p, std::vector<double>(p, kUnset));
  for (size_t i = 0; i < p; ++i) {
    for (size_t j = 0; j < p; ++j) {
      if (!std::isfinite(a.parameters[i].std_error) || !std::isfinite(a.parameters[j].std_error)) continue;
      const double c = cov(static_cast<long>(i), static_cast<long>(j));
      a.covariance[i][j] = c;
      a.correlation[i][j] = c / std::sqrt(cov(static_cast<long>(i), static_cast<long>(i)) *
                                          cov(static_cast<long>(j), static_cast<long>(j)));
    }
  }
}

// The misfit test and the scale of the intervals (the header's rules).
void Scale(Analysis& a) {
  const long d = std::max(a.dof, 1L);
  a.chi2_per_dof = a.dof > 0 ? a.chi2 / static_cast<double>(a.dof) : kUnset;
  a.misfit_threshold = Chi2Quantile(d, 0.999) / static_cast<double>(d);
  a.misfit = a.absolute_sigma && a.chi2 / static_cast<double>(d) > a.misfit_threshold;
  if (a.absolute_sigma && !a.misfit) {
    a.scale = "given";
    a.residual_variance = 1.0;
    a.quantile = kNormal975;
  } else if (a.dof > 0) {
    a.scale = a.absolute_sigma ? "scaled" : "estimated";
    a.residual_variance = a.chi2 / static_cast<double>(a.dof);
    a.quantile = StudentQuantile975(a.dof);
  } else {
    a.scale = "refused";
  }
  a.threshold = a.residual_variance * a.quantile * a.quantile;
}

// An rms residual below this fraction of the rms weighted value: the data are reproduced exactly.
constexpr double kExact = 1e-6;

}  // namespace

double StudentQuantile975(long dof) {
  return boost::math::quantile(boost::math::students_t(static_cast<double>(dof)), 0.975);
}

double Chi2Quantile(long dof, double p) {
  return boost::math::quantile(boost::math::chi_squared(static_cast<double>(dof)), p);
}

Jacobian ComputeJacobian(const Residuals& residuals, const std::vector<double>& x, const Evaluation& at,
                         const FitOptions& options, int threads) {
  const std::vector<Parameter>& parameters = residuals.parameters();
  const size_t p = parameters.size(), n = at.residuals.size();
  Jacobian jac;
  jac.matrix = Eigen::MatrixXd::Zero(static_cast<long>(n), static_cast<long>(p));
  if (options.jacobian != JacobianMethod::kDifferences) {
    const ResidualDerivatives d = residuals.Differentiate(x);
    jac.differentiated = d.simulations;
    if (d.ok && d.jacobian.size() == n * p) {
      jac.method = "sensitivity";
      for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < p; ++j) jac.matrix(static_cast<long>(i), static_cast<long>(j)) = d.jacobian[i * p + j];
      return jac;
    }
    if (options.jacobian == JacobianMethod::kSensitivity && !d.obstruction)
      throw UsageError("fit.jacobian = sensitivity: " + d.why + "; use fit.jacobian = auto or differences");
    jac.why_differences = d.why;
  }
  jac.method = "differences";
  std::vector<Stencil> stencils;
  std::vector<std::vector<double>> points;
  for (size_t j = 0; j < p; ++j) {
    const Parameter& par = parameters[j];
    double h = options.jacobian_step * std::max(std::fabs(x[j]), 0.01 * par.range());
    h = std::min(h, par.range() / 4);
    jac.steps.push_back(h);
    stencils.push_back(ChooseStencil(par, x[j], h));
    jac.schemes.push_back(stencils.back().scheme);
    for (double offset : stencils.back().offsets) {
      std::vector<double> y = x;
      y[j] = x[j] + offset * h;
      points.push_back(y);
    }
  }
  std::vector<Evaluation> values(points.size());
  ParallelFor(static_cast<long>(points.size()), threads,
              [&](long i, int) { values[static_cast<size_t>(i)] = residuals.Evaluate(points[static_cast<size_t>(i)]); });
  jac.evaluations = static_cast<long>(points.size());
  for (size_t j = 0, next = 0; j < p; ++j) {
    const Stencil& s = stencils[j];
    Eigen::VectorXd column = CenterWeight(s) * Eigen::Map<const Eigen::VectorXd>(at.residuals.data(), static_cast<long>(n));
    for (size_t k = 0; k < s.offsets.size(); ++k, ++next) {
      const Evaluation& e = values[next];
      if (!e.ok || e.residuals.size() != n) {
        column.setConstant(NAN);
        continue;
      }
      column += s.weights[k] * Eigen::Map<const Eigen::VectorXd>(e.residuals.data(), static_cast<long>(n));
    }
    jac.matrix.col(static_cast<long>(j)) = column / jac.steps[j];
  }
  return jac;
}

Analysis Analyse(const std::vector<Parameter>& parameters, bool absolute_sigma, const std::vector<double>& x,
                 const Evaluation& at, const Jacobian& jacobian, const FitOptions& options) {
  Analysis a;
  const size_t p = parameters.size();
  a.residuals = static_cast<long>(at.residuals.size());
  a.absolute_sigma = absolute_sigma;
  a.svd_tol = options.svd_tol;
  a.chi2 = at.cost;
  Eigen::MatrixXd jd = jacobian.matrix;
  for (size_t j = 0; j < p; ++j) jd.col(static_cast<long>(j)) *= parameters[j].range();
  Eigen::MatrixXd finite = jd;
  for (long j = 0; j < finite.cols(); ++j)
    if (!finite.col(j).allFinite()) finite.col(j).setZero();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(finite, Eigen::ComputeThinU | Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  // With fewer residuals than parameters the missing singular values are 0.
  for (long k = 0; k < static_cast<long>(p); ++k) a.singular_values.push_back(k < s.size() ? s(k) : 0.0);
  for (long k = 0; k < svd.matrixV().cols(); ++k) {
    std::vector<double> v(p);
    for (size_t j = 0; j < p; ++j) v[j] = svd.matrixV()(static_cast<long>(j), k);
    a.singular_vectors.push_back(v);
  }
  const double s_max = s.size() > 0 ? s(0) : 0.0;
  for (long k = 0; k < s.size(); ++k) a.rank += s(k) > options.svd_tol * s_max && s(k) > 0;
  a.condition_number = p > 0 && a.singular_values.back() > 0 ? s_max / a.singular_values.back() : HUGE_VAL;
  a.dof = a.residuals - a.rank;
  Scale(a);
  a.exact = !a.absolute_sigma && a.chi2 < kExact * kExact * at.signal;
  Eigen::MatrixXd cov = ScaledCovariance(svd, a.rank);
  Eigen::VectorXd range(static_cast<long>(p));
  for (size_t j = 0; j < p; ++j) range(static_cast<long>(j)) = parameters[j].range();
  cov = (std::isfinite(a.residual_variance) ? a.residual_variance : 0.0) * range.asDiagonal() * cov * range.asDiagonal();
  a.gauss_newton_covariance = cov;
  Intervals(parameters, x, jd, svd, cov, a);
  Matrices(cov, a);
  if (a.misfit)
    a.notes.push_back("misfit: chi2/" + std::to_string(std::max(a.dof, 1L)) + " = " +
                      Sig(a.chi2 / static_cast<double>(std::max(a.dof, 1L)), 4) +
                      " is above the 99.9 % point of chi2_d/d, " + Sig(a.misfit_threshold, 4) +
                      (a.scale == "scaled" ? ": the intervals are scaled by s^2 = chi2/dof"
                                           : ": no degree of freedom is left to scale the intervals, none is given"));
  if (a.exact)
    a.notes.push_back("the fit reproduces the data to an rms residual below 1e-6 of their rms value: they carry no "
                      "noise to set the intervals by, and the Gauss-Newton intervals (from the simulation's numerical "
                      "residue) are not checked");
  if (a.rank < static_cast<int>(p))
    a.notes.push_back("the Jacobian has rank " + std::to_string(a.rank) + " of " + std::to_string(p) +
                      ": the intervals of the identified parameters hold the others fixed");
  return a;
}

}  // namespace tra::fit
