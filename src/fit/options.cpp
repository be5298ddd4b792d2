#include "fit/options.hpp"

#include "base/number.hpp"
#include "base/text.hpp"

namespace tra::fit {
namespace {

using config::Bounds;
using config::Field;
using F = FitOptions;

// The derivative-free local NLopt algorithms that honour bounds and need no subsidiary, and the
// project's own Levenberg-Marquardt on the Jacobian of fit.jacobian.
const std::vector<std::string>& LocalAlgorithms() {
  static const std::vector<std::string> names = {"LN_BOBYQA", "LN_COBYLA", "LN_NELDERMEAD", "LN_SBPLX",
                                                 "LN_NEWUOA_BOUND", kLevenbergMarquardt};
  return names;
}

std::vector<config::Option<F>> WhatIsFitted() {
  auto data = config::Text<F>("fit.data", "-",
                              "CSV with a column t [s] and any of trajectory.csv's columns (phi, phi_dot, l_m, "
                              "l_m_dot, phi_ref, phi_meas, u_cmd, u, s, f_hat, f_r; SI units); an empty field is "
                              "a value not measured",
                              Field(&F::data));
  data.path = config::PathKind::kFile;
  auto cases = config::List<F>("fit.cases", "-",
                               "study files of the targets, comma-separated; a case is named by its file's stem "
                               "(case1); empty: the study itself, named 'study'",
                               Field(&F::cases));
  cases.path = config::PathKind::kFileList;
  return {
      data,
      config::List<F>("fit.params", "-",
                      "parameters, comma-separated: any numeric option of tra simulate, or OPTION+OPTION+... for "
                      "one value that sets several (mass.mu_k+mass.mu_s keeps mu_s = mu_k); the start is the "
                      "study's value of the first option, its bounds fit.lower/upper.FIRST",
                      Field(&F::params)),
      cases,
      config::Text<F>("fit.enumerate", "-",
                      "discrete choices fitted one combination at a time and compared, "
                      "OPTION:v1|v2;OPTION:v1|v2 (e.g. mass.friction:coulomb|paper;sim.phi0_deg:-10|10)",
                      Field(&F::enumerate)),
  };
}

std::vector<config::Option<F>> HowItIsFitted() {
  using config::Integer;
  using config::Real;
  auto algorithm = config::Text<F>("fit.algorithm", "-",
                                   "local algorithm minimising the weighted sum of squares: a derivative-free NLopt "
                                   "one, or levenberg-marquardt (bounded, on the Jacobian of fit.jacobian at every "
                                   "step; fit.max_evals counts its cost evaluations and the differences' ones): " +
                                       Join(LocalAlgorithms(), ", "),
                                   Field(&F::algorithm));
  return {
      Integer<F, long>("fit.starts", "-",
                       "local fits per combination: from the study's values, then from the Sobol points "
                       "1, 2, ... of the box (the first is its centre); their end points are grouped into distinct "
                       "minima, each reported",
                       Field(&F::starts), Bounds::AtLeast(1)),
      algorithm,
      Integer<F, long>("fit.max_evals", "-", "cost evaluations per start", Field(&F::max_evals), Bounds::AtLeast(1)),
      Real<F>("fit.xtol", "-", "stop when a step moves every parameter by less than this fraction of its range",
              Field(&F::xtol), Bounds::NonNegative().Below(1)),
      Real<F>("fit.ftol_rel", "-", "stop when the cost changes by less than this, relative", Field(&F::ftol_rel),
              Bounds::NonNegative().Below(1)),
      Real<F>("fit.initial_step", "-", "the algorithm's first step, as a fraction of each parameter's range",
              Field(&F::initial_step), Bounds::Positive().AtMost(0.5)),
      config::Choice<F, JacobianMethod>(
          "fit.jacobian",
          "the Jacobian of the intervals and the identifiability analysis at each minimum: sensitivity (the exact "
          "derivatives of the simulated run, as sim.sensitivity computes them; every fitted option, data column "
          "and target must have them), differences (central differences at fit.jacobian_step), or auto "
          "(sensitivity where it applies, else differences; fit.json and the terminal say which and why)",
          Field(&F::jacobian),
          {{"auto", JacobianMethod::kAuto}, {"sensitivity", JacobianMethod::kSensitivity},
           {"differences", JacobianMethod::kDifferences}}),
      Real<F>("fit.jacobian_step", "-",
              "central-difference step of the Jacobian at the optimum: h = this * max(|x|, 0.01 (upper - lower)) "
              "(one-sided, second order, at a bound)",
              Field(&F::jacobian_step), Bounds::Positive().Below(0.1)),
      Real<F>("fit.svd_tol", "-",
              "a parameter is not identifiable when it lies along a singular value of the range-scaled Jacobian "
              "below this times the largest (or when its 95 % interval is wider than its bounds)",
              Field(&F::svd_tol), Bounds::Positive().Below(1)),
      Real<F>("fit.peak_after", "s",
              "target metric peak_error_pct: max |phi - phi_d| over t >= this, in % of the cosine's amplitude "
              "(constant reference: of |phi_d - phi(0)|)",
              Field(&F::peak_after), Bounds::NonNegative()),
      Integer<F, long>("fit.threads", "-",
                       "simulations at a time (0 = one per hardware thread); the results do not depend on it",
                       Field(&F::threads), Bounds::NonNegative()),
  };
}

config::OptionTable<F> MakeTable() {
  std::vector<config::Option<F>> all = WhatIsFitted();
  for (auto& o : HowItIsFitted()) all.push_back(o);
  return config::OptionTable<F>(std::move(all));
}

}  // namespace

const config::OptionTable<FitOptions>& FitTable() {
  static const config::OptionTable<FitOptions> table = MakeTable();
  return table;
}

const std::vector<std::string>& TargetMetricNames() {
  static const std::vector<std::string> names = {"rmse_rad",          "rmse_deg",      "effort",
                                                 "tv_u",              "max_abs_u",     "saturated_fraction",
                                                 "overshoot_pct",     "settling_time", "peak_error_pct"};
  return names;
}

const std::vector<Family>& FitFamilyHelp() {
  static const std::vector<Family> families = {
      {"fit.lower.OPTION", "option's unit",
       "lower bound of the fitted parameter OPTION (required for each; within OPTION's own rule, at most the start)",
       "none"},
      {"fit.upper.OPTION", "option's unit", "upper bound of the fitted parameter OPTION (required for each)", "none"},
      {"fit.target.CASE.CONTROLLER.METRIC", "metric's unit",
       "a value to match: METRIC (" + Join(TargetMetricNames(), "|") +
           ") of the run of case CASE (fit.cases) with controller.type=CONTROLLER (pid|aismc)",
       "none"},
      {"fit.sigma.COLUMN", "column's unit",
       "noise level of a data column: residual = (simulated - data) / sigma. With a sigma for every column and "
       "target the intervals use them as given; otherwise the residual variance is estimated (chi2 / dof) and the "
       "sigmas are relative weights",
       "1"},
      {"fit.sigma.CASE.CONTROLLER.METRIC", "metric's unit", "the same for a target", "1"},
  };
  return families;
}

void FitOptions::Validate() const {
  FitTable().Check(*this);
  bool known = false;
  for (const auto& a : LocalAlgorithms()) known = known || a == algorithm;
  if (!known) config::Fail("fit.algorithm", "be one of " + Join(LocalAlgorithms(), ", "), "'" + algorithm + "'");
  if (xtol == 0 && ftol_rel == 0)
    throw config::InvalidOption("fit.xtol", "fit.xtol and fit.ftol_rel are both 0: only fit.max_evals would stop "
                                            "a fit; give one of them");
}

}  // namespace tra::fit
