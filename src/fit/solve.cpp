#include "fit/solve.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include <Eigen/Dense>
#include <boost/random/sobol.hpp>
#include <nlopt.hpp>

#include "fit/analysis.hpp"

namespace tra::fit {
namespace {

// What the NLopt callback needs.
struct Context {
  const Residuals* residuals;
  int threads;
  double penalty;
  StartResult* result;
  nlopt::opt* opt;
  std::exception_ptr error;
};

std::vector<double> FromUnit(const std::vector<Parameter>& parameters, const double* z) {
  std::vector<double> x(parameters.size());
  for (size_t j = 0; j < x.size(); ++j) {
    const Parameter& p = parameters[j];
    x[j] = std::min(std::max(p.lower + z[j] * p.range(), p.lower), p.upper);
  }
  return x;
}

double Cost(unsigned n, const double* z, double* gradient, void* data) {
  (void)n;
  (void)gradient;  // derivative-free algorithms only
  Context& c = *static_cast<Context*>(data);
  try {
    const std::vector<double> x = FromUnit(c.residuals->parameters(), z);
    const Evaluation e = c.residuals->Evaluate(x, c.threads);
    StartResult& r = *c.result;
    ++r.evaluations;
    if (!e.ok) {
      ++r.failed;
      return c.penalty;
    }
    if (!(e.cost >= r.cost)) {  // also the first (cost NaN)
      r.cost = e.cost;
      r.x = x;
    }
    return e.cost;
  } catch (...) {
    c.error = std::current_exception();
    c.opt->force_stop();
    return c.penalty;
  }
}

std::string ResultName(nlopt::result code) {
  const char* name = nlopt_result_to_string(static_cast<nlopt_result>(code));
  return name ? name : std::to_string(static_cast<int>(code));
}

// The Jacobian with respect to the scaled parameters z (x = lower + z range): J diag(range).
Eigen::MatrixXd ScaledJacobian(const Residuals& residuals, const std::vector<double>& x, const Evaluation& at,
                               const FitOptions& options, int threads, StartResult& result) {
  const Jacobian jac = ComputeJacobian(residuals, x, at, options, threads);
  result.evaluations += jac.evaluations + (jac.method == "sensitivity" ? 1 : 0);
  Eigen::MatrixXd j = jac.matrix;
  const std::vector<Parameter>& parameters = residuals.parameters();
  for (size_t k = 0; k < parameters.size(); ++k) j.col(static_cast<long>(k)) *= parameters[k].range();
  return j;
}

// Bounded Levenberg-Marquardt on the scaled parameters: the step solves
// (J^T J + lambda D) dz = -J^T r, D the diagonal of J^T J (Marquardt's
// scaling), projected onto [0, 1]; an accepted step divides lambda by 3, a
// rejected one multiplies it by 4. Stops when an accepted step moves every
// scaled parameter by at most fit.xtol (XTOL_REACHED), lowers the cost by at
// most fit.ftol_rel relative (FTOL_REACHED), the gradient vanishes
// (SUCCESS), lambda outgrows any step (ROUNDOFF_LIMITED) or the evaluations
// reach fit.max_evals (MAXEVAL_REACHED).
void LevenbergMarquardt(const Residuals& residuals, const Evaluation& first, const FitOptions& options, int threads,
                        StartResult& result) {
  const std::vector<Parameter>& parameters = residuals.parameters();
  const long p = static_cast<long>(parameters.size());
  std::vector<double> x = result.x;
  Eigen::VectorXd z(p);
  for (long k = 0; k < p; ++k) {
    const Parameter& par = parameters[static_cast<size_t>(k)];
    z(k) = par.range() > 0 ? (x[static_cast<size_t>(k)] - par.lower) / par.range() : 0.0;
  }
  Evaluation at = first;
  Eigen::MatrixXd j = ScaledJacobian(residuals, x, at, options, threads, result);
  double lambda = 1e-3;
  while (true) {
    if (result.evaluations >= options.max_evals) {
      result.stop = "MAXEVAL_REACHED";
      return;
    }
    if (!j.allFinite()) {
      result.stop = "FAILURE: the Jacobian is not finite at the current point";
      return;
    }
    const Eigen::Map<const Eigen::VectorXd> r(at.residuals.data(), static_cast<long>(at.residuals.size()));
    const Eigen::MatrixXd a = j.transpose() * j;
    const Eigen::VectorXd g = j.transpose() * r;
    if (g.cwiseAbs().maxCoeff() == 0) {
      result.stop = "SUCCESS";
      return;
    }
    const Eigen::VectorXd d = a.diagonal().cwiseMax(1e-12 * std::max(1.0, a.diagonal().maxCoeff()));
    bool accepted = false;
    while (!accepted) {
      if (result.evaluations >= options.max_evals) {
        result.stop = "MAXEVAL_REACHED";
        return;
      }
      if (lambda > 1e16) {
        result.stop = "ROUNDOFF_LIMITED";
        return;
      }
      Eigen::MatrixXd m = a;
      m.diagonal() += lambda * d;
      const Eigen::VectorXd step = m.ldlt().solve(-g);
      const Eigen::VectorXd z_new = (z + step).cwiseMax(0.0).cwiseMin(1.0);
      const double moved = (z_new - z).cwiseAbs().maxCoeff();
      if (!(moved > 0)) {
        result.stop = "XTOL_REACHED";  // the projected step is nil: a bound holds every descent direction
        return;
      }
      const std::vector<double> x_new = FromUnit(parameters, z_new.data());
      const Evaluation e = residuals.Evaluate(x_new, threads);
      ++result.evaluations;
      if (!e.ok) ++result.failed;
      if (e.ok && e.cost < at.cost) {
        const double drop = (at.cost - e.cost) / at.cost;
        z = z_new;
        x = x_new;
        at = e;
        result.x = x;
        result.cost = e.cost;
        lambda = std::max(lambda / 3, 1e-12);
        accepted = true;
        if (options.xtol > 0 && moved <= options.xtol) {
          result.stop = "XTOL_REACHED";
          return;
        }
        if (options.ftol_rel > 0 && drop <= options.ftol_rel) {
          result.stop = "FTOL_REACHED";
          return;
        }
      } else {
        if (options.xtol > 0 && moved <= options.xtol) {
          result.stop = "XTOL_REACHED";
          return;
        }
        lambda *= 4;
      }
    }
    j = ScaledJacobian(residuals, x, at, options, threads, result);
  }
}

}  // namespace

std::vector<std::vector<double>> StartPoints(const Problem& problem, long count) {
  std::vector<std::vector<double>> starts = {problem.Start()};
  const size_t d = problem.parameters.size();
  if (count <= 1 || d == 0) return starts;
  // 64-bit fractions of 2^64; the engine's first vector is the centre (textbook point 1).
  boost::random::sobol engine(d);
  for (long k = 1; k < count; ++k) {
    std::vector<double> z(d);
    for (size_t j = 0; j < d; ++j) z[j] = std::ldexp(static_cast<double>(engine()), -64);
    starts.push_back(FromUnit(problem.parameters, z.data()));
  }
  return starts;
}

StartResult LocalFit(const Residuals& residuals, const std::vector<double>& x0, const FitOptions& options,
                     int threads) {
  const std::vector<Parameter>& parameters = residuals.parameters();
  const unsigned n = static_cast<unsigned>(parameters.size());
  StartResult result;
  result.start = x0;
  const Evaluation first = residuals.Evaluate(x0, threads);
  result.evaluations = 1;
  if (!first.ok) {
    result.message = first.message;
    result.failed = 1;
    result.stop = "START_FAILED";
    return result;
  }
  result.start_ok = true;
  result.start_cost = result.cost = first.cost;
  result.x = x0;
  if (options.algorithm == kLevenbergMarquardt) {
    LevenbergMarquardt(residuals, first, options, threads, result);
    return result;
  }

  nlopt::opt opt(options.algorithm.c_str(), n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  Context context{&residuals, threads,
                  1000.0 * std::max(first.cost, static_cast<double>(residuals.residual_count())), &result, &opt,
                  nullptr};
  opt.set_min_objective(Cost, &context);
  opt.set_maxeval(static_cast<int>(std::min<long>(options.max_evals, 2000000000L)));
  if (options.xtol > 0) opt.set_xtol_abs(options.xtol);
  if (options.ftol_rel > 0) opt.set_ftol_rel(options.ftol_rel);
  opt.set_initial_step(options.initial_step);
  std::vector<double> z(n);
  for (unsigned j = 0; j < n; ++j) {
    const Parameter& p = parameters[j];
    z[j] = p.range() > 0 ? (x0[j] - p.lower) / p.range() : 0.0;
  }
  double f = 0;
  try {
    opt.optimize(z, f);
    result.stop = ResultName(opt.last_optimize_result());
  } catch (const nlopt::roundoff_limited&) {
    result.stop = "ROUNDOFF_LIMITED";
  } catch (const nlopt::forced_stop&) {
    result.stop = "FORCED_STOP";
  } catch (const std::runtime_error& e) {
    result.stop = std::string("FAILURE: ") + e.what();
  }
  if (context.error) std::rethrow_exception(context.error);
  return result;
}

}  // namespace tra::fit
