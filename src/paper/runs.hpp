// The simulations behind the paper report: the paper's two cases with both
// controllers, and the same four runs under each alternative reading of the
// model (the robustness-of-conclusions table).
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "base/errors.hpp"
#include "model/params.hpp"
#include "sim/result.hpp"

namespace tra::paper {

/// Start of the post-transient window [s]. The AISMC's sliding-surface poles
/// (s^2 + k1 s + k2, paper gains: -3.47 and -11.5 1/s) bring a transient
/// down by exp(-3.47 * 2) < 1e-3 by then, so what remains is tracking and
/// disturbance rejection, not the response to the initial error.
constexpr double kWindowStart = 2.0;

/// Statistics the report adds to docs/model.md's metrics: the error over the grid
/// rows with t >= kWindowStart (its own split of the RMSE into the transient
/// and the rest) and the largest disturbance of the whole run.
struct ExtraMetrics {
  double rmse_deg = kUnset;       ///< sqrt(mean (phi - phi_d)^2) over t >= kWindowStart, true angle
  double max_abs_e_deg = kUnset;  ///< max |phi - phi_d| over t >= kWindowStart
  double t_max_abs_e = kUnset;    ///< when it occurs [s]
  double max_abs_f_r = kUnset;    ///< max |f_r| over the whole run [rad/s^2]
};

/// Accumulates ExtraMetrics row by row, without storage.
class ExtraAccumulator {
 public:
  void Add(const TrajectoryRow& row);
  ExtraMetrics Finish() const;

 private:
  long rows_ = 0, window_rows_ = 0;
  double sum_sq_ = 0, max_abs_ = -1, t_max_ = kUnset, max_abs_f_r_ = 0;
};

/// The paper's two cases, read from STUDIES/case1.ini and case2.ini.
struct Cases {
  Params case1, case2;
  const Params& operator[](int index) const { return index == 0 ? case1 : case2; }
};
/// @throws std::invalid_argument (UsageError) if a study file is unreadable or invalid.
Cases LoadCases(const std::string& studies_dir);

constexpr int kCaseCount = 2;
constexpr int kControllerCount = 2;
/// "case1", "case2".
std::string CaseName(int case_index);
/// The controller of the report's index 0 (the PID) and 1 (the AISMC).
constexpr ControllerType ControllerOf(int controller_index) {
  return controller_index == 0 ? ControllerType::kPid : ControllerType::kAismc;
}

/// Option overrides, applied in order with SetOption ("key", "value").
using Overrides = std::vector<std::pair<std::string, std::string>>;
/// "key=value;key=value" (empty for none), as in robustness.csv.
std::string FormatOverrides(const Overrides& overrides);

/// One simulation of the report, and what it produced.
struct Run {
  int case_index = 0;        ///< 0: Case 1, 1: Case 2
  int controller_index = 0;  ///< 0: PID, 1: AISMC
  Overrides overrides;       ///< on top of the case's study file and controller.type
  Params params;             ///< as run
  SimResult result;
  ExtraMetrics extra;
  std::vector<TrajectoryRow> rows;  ///< every grid row, if kept
};

/// Builds the run's Params: the case's study, controller.type, then the overrides.
/// @throws std::invalid_argument if an override is unknown or the result does not validate.
Params RunParams(const Cases& cases, int case_index, int controller_index, const Overrides& overrides);

/// A run that failed (integrator failure or non-finite state).
class RunFailure : public SimulationFailure {
 public:
  explicit RunFailure(const std::string& what) : SimulationFailure("a simulation failed: " + what) {}
};

/// Runs every element of `runs` (params already set), `jobs` at a time, one
/// Simulator per thread; rows are kept for the runs with keep_rows[i]. The
/// results do not depend on `jobs`: every run is independent.
/// @throws RunFailure naming the first failed run in order.
void ExecuteRuns(std::vector<Run>& runs, const std::vector<bool>& keep_rows, int jobs);

/// An alternative reading of the model: one row of the robustness table.
struct Reading {
  std::string id;          ///< robustness.csv key, e.g. "friction_paper"
  std::string label;       ///< Markdown, e.g. "`mass.friction=paper`, mu_k = 0.08"
  Overrides overrides[kCaseCount];
  bool applies[kCaseCount] = {true, true};  ///< false: the option does not enter this case
  bool extra = false;      ///< beyond the model's own choices; added because it explains a difference
};

/// The readings of the robustness table, baseline first. `cases` gives the
/// values that depend on the case (phi_d(0)).
std::vector<Reading> Readings(const Cases& cases);

/// phi_d(0) of a case [deg].
double ReferenceAtZeroDeg(const Params& params);

}  // namespace tra::paper
