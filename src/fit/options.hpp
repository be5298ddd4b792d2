// The options of `tra fit`: the [fit] section of a study file, also
// `--fit.key=value` on the command line. The fixed keys are one table
// (unit, default, rule, help); the open-ended families (a bound per fitted
// option, a sigma per data column or target, a target per case, controller
// and metric) are kept as given, with where each came from, and declared
// once in a list that --help prints beside the table.
#pragma once

#include <string>
#include <vector>

#include "config/option.hpp"
#include "config/settings.hpp"

namespace tra::fit {

/// `fit.algorithm` of the bounded Levenberg-Marquardt iteration on the Jacobian (fit/solve.hpp).
inline constexpr const char* kLevenbergMarquardt = "levenberg-marquardt";

/// How the Jacobian at a minimum is computed (`fit.jacobian`).
enum class JacobianMethod {
  kAuto,         ///< the exact derivatives where every fitted option, data column and target has them, else differences
  kSensitivity,  ///< the exact derivatives (sim.sensitivity's); refused where the model has none
  kDifferences,  ///< central differences at fit.jacobian_step
};

/// `[fit]`: what is fitted to what, how, and the analysis at the optimum.
struct FitOptions {
  std::string data;                     ///< `fit.data`: CSV with t and trajectory columns; empty: targets only
  std::vector<std::string> params;      ///< `fit.params`: OPTION or OPTION+OPTION+... (one value driving several)
  std::vector<std::string> cases;       ///< `fit.cases`: study files of the targets; empty: the study itself
  std::string enumerate;                ///< `fit.enumerate`: OPTION:v1|v2;OPTION:... fitted one combination at a time
  /// `fit.starts`: the study's values, then Sobol points of the box. 4: from one start Case 2's PID fit of
  /// J_m and mu_k stops at a local minimum (tests/fit/run_test.cpp), the coverage check passes at 1 to 4
  /// and costs about 2.6 times as much at 4 (docs/commands.md, tra fit: the trade-off measured).
  long starts = 4;
  std::string algorithm = "LN_BOBYQA";  ///< `fit.algorithm`: a derivative-free local NLopt algorithm (LN_*), or kLevenbergMarquardt
  long max_evals = 500;                 ///< `fit.max_evals` per start
  double xtol = 1e-7;                   ///< `fit.xtol`: stop when a step moves every parameter by less (fraction of its range)
  double ftol_rel = 1e-12;              ///< `fit.ftol_rel`: stop when the cost changes by less, relative
  double initial_step = 0.1;            ///< `fit.initial_step`: NLopt's first step, fraction of each range
  JacobianMethod jacobian = JacobianMethod::kAuto;  ///< `fit.jacobian`
  double jacobian_step = 1e-5;          ///< `fit.jacobian_step`: h_j = this * max(|x_j|, 0.01 range_j)
  double svd_tol = 1e-6;                ///< `fit.svd_tol`: singular values below this * the largest are not identified
  double peak_after = 2.0;              ///< `fit.peak_after` [s]: the window t >= this of the target metric peak_error_pct
  long threads = 0;                     ///< `fit.threads`: 0 = one per hardware thread

  /// Checks each option and the rules between them.
  /// @throws config::InvalidOption "fit.NAME must ..., is VALUE".
  void Validate() const;
};

/// The fixed [fit] keys.
const config::OptionTable<FitOptions>& FitTable();

/// The open-ended [fit] keys, each kept with its source (FILE:LINE or --key).
struct FitFamilies {
  config::RawGroup lower{"fit.lower.", {}};    ///< fit.lower.OPTION: lower bound of a fitted parameter
  config::RawGroup upper{"fit.upper.", {}};    ///< fit.upper.OPTION
  config::RawGroup sigma{"fit.sigma.", {}};    ///< fit.sigma.COLUMN or fit.sigma.CASE.CONTROLLER.METRIC
  config::RawGroup target{"fit.target.", {}};  ///< fit.target.CASE.CONTROLLER.METRIC: a value to match

  std::vector<config::Group*> Groups() { return {&lower, &upper, &sigma, &target}; }
};

/// One family of open-ended keys, for --help.
struct Family {
  std::string pattern;  ///< "fit.lower.OPTION"
  std::string unit;
  std::string help;
  std::string default_text;
};

/// The families of FitFamilies, in the order --help lists them (cli::DescribeFitOptions).
const std::vector<Family>& FitFamilyHelp();

/// The metrics a target can name: docs/model.md section 6 and peak_error_pct.
const std::vector<std::string>& TargetMetricNames();

}  // namespace tra::fit
