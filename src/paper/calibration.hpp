// The calibration section of the paper report ("What the paper most likely
// simulated"): the options the paper leaves open (J_m, mu_k = mu_s, the sign
// of phi(0), the cosine's amplitude, phase and offset) fitted by `tra fit` to
// what the paper reports (Table I's RMSE values read as radians and, where
// the bound of difference 1 allows it, as degrees; the PID overshoots its
// text describes), the fitted set re-run with the studies' own integrator,
// and the fit's 95 % intervals checked on synthetic data.
//
// Each fit is a `tra fit` study file written into DIR/calibration and read
// back by the same code as `tra fit FILE`, so that the report names a
// command that repeats it.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fit/coverage.hpp"
#include "fit/run.hpp"
#include "fit/setup.hpp"
#include "paper/runs.hpp"

namespace tra::paper {

/// One fit of the calibration.
struct CalibrationFit {
  std::string id;     ///< "case1_rad": calibration/ID.ini and calibration/ID.json
  std::string title;  ///< for the tables
  int case_index = 0;
  std::string ini;    ///< the study file
  fit::FitStudy study;
  fit::FitOutcome outcome;  ///< at the study file's budget (fit.starts, fit.max_evals)
  fit::FitOutcome twice;    ///< the same fit at twice it: twice the starts, each of twice the evaluations
};

struct Calibration {
  std::vector<CalibrationFit> fits;  ///< case1_rad, case2_rad, case2_deg
  /// The fitted set (case 1 from case1_rad; case 2 from case2_rad, with
  /// case1_rad's J_m and mu) re-run with the studies' own integrator; index
  /// 2 * case + controller.
  std::vector<Run> reproduced;
  fit::CoverageResult coverage;

  const CalibrationFit& Fit(const std::string& id) const;
  const Run& Reproduced(int case_index, int controller_index) const {
    return reproduced[static_cast<size_t>(2 * case_index + controller_index)];
  }
};

/// Repetitions of the synthetic coverage check.
constexpr long kCoverageRepetitions = 50;

/// Runs the fits (their study files written into OUT_DIR/calibration first),
/// the fitted set and the coverage check, `jobs` simulations at a time.
/// @throws UsageError / SimulationFailure if a fit cannot run.
std::unique_ptr<Calibration> ComputeCalibration(const Cases& cases, const std::string& out_dir, int jobs);

struct ReportData;

/// The section, with its heading (the report's runs give the noise floor of
/// the degrees reading). Deterministic.
std::string CalibrationMarkdown(const Calibration& calibration, const ReportData& data);

/// calibration/ID.ini and calibration/ID.json for every fit (fit.json
/// without its timing), and calibration/coverage.json.
std::vector<std::pair<std::string, std::string>> CalibrationFiles(const Calibration& calibration);

/// The value of `option` in a fit's best combination (an enumerated option or a parameter's option), as text.
std::string FittedValue(const CalibrationFit& fit, const std::string& option);

/// A target metric of a report run (docs/model.md section 6, or peak_error_pct
/// over t >= kWindowStart in % of the cosine's amplitude).
double RunMetric(const Run& run, const std::string& metric);

/// The section's anchor, for the table of contents.
constexpr const char* kCalibrationAnchor = "what-the-paper-most-likely-simulated";

}  // namespace tra::paper
