#include "fit/solve.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include <boost/random/sobol.hpp>
#include <nlopt.hpp>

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
