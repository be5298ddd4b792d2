// `tra reproduce`: the paper's two cases with both controllers, the same
// under each alternative reading of the model, and the report built from
// them (reports/paper/README.md, its CSV data and its figures).
#pragma once

#include <array>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "paper/calibration.hpp"
#include "paper/figures.hpp"
#include "paper/runs.hpp"

namespace tra::paper {

struct ReproduceOptions {
  std::string out_dir = "reports/paper";  ///< --out: the report folder
  std::string studies_dir;                ///< --studies: holds case1.ini and case2.ini (required)
  bool figures = true;                    ///< false: --no-figures (no gnuplot needed)
  bool full_trajectories = false;         ///< --full-trajectories: OUT/full/caseN_C/trajectory.csv
  std::string gnuplot = "gnuplot";        ///< --gnuplot: the program (looked up on PATH)
  int jobs = 0;                           ///< --jobs: simulations at a time; 0 = one per hardware thread

  /// @throws std::invalid_argument naming the option and the rule.
  void Validate() const;
};

/// Everything the report shows, computed once.
struct ReportData {
  Cases cases;
  /// The paper's four runs, index 2 * case + controller, every row kept.
  std::vector<Run> paper;
  std::vector<Reading> readings;  ///< readings[0] is the baseline
  /// Runs of each reading (baseline: the paper runs); null where the reading
  /// does not apply to the case.
  std::vector<std::array<std::array<const Run*, kControllerCount>, kCaseCount>> reading_runs;
  /// Storage of the non-baseline runs (stable: filled before the pointers are taken).
  std::vector<Run> robustness;
  /// The calibration fits (tra reproduce computes them; null: the report has no calibration section).
  std::unique_ptr<Calibration> calibration;

  const Run& Paper(int case_index, int controller_index) const { return paper[2 * case_index + controller_index]; }
  PaperRuns PaperRunPointers() const;
};

/// Runs every simulation of the report.
/// @throws RunFailure if a run fails, std::invalid_argument for bad studies.
std::unique_ptr<ReportData> ComputeReport(const Cases& cases, int jobs);

/// The report's text files, path relative to the report folder and content:
/// README.md, metrics.csv, robustness.csv, events.csv, data/caseN_C.csv,
/// data/caseN_C.summary.json and (with a calibration) calibration/.
/// Deterministic: the same data give the same bytes.
std::vector<std::pair<std::string, std::string>> ReportTextFiles(const ReportData& data);

/// Header of metrics.csv.
constexpr const char* kMetricsColumns =
    "case,controller,rmse_deg,rmse_rad,effort,tv_u,max_abs_u,saturated_fraction,overshoot_pct,settling_time,"
    "events,rmse_deg_after_2s,max_abs_e_deg_after_2s";
/// Header of robustness.csv.
constexpr const char* kRobustnessColumns =
    "reading,case,controller,overrides,rmse_deg,rmse_rad,rmse_deg_after_2s";

/// Runs the whole command: the simulations, the files into options.out_dir,
/// the figures (unless disabled) and a table on `out`; its stages as progress
/// on `err` when that is a terminal (base/progress.hpp).
/// @throws std::invalid_argument for bad options or studies, RunFailure,
///         GnuplotError / GnuplotNotFound, std::runtime_error for I/O.
void Reproduce(const ReproduceOptions& options, std::ostream& out, std::ostream& err);

}  // namespace tra::paper
