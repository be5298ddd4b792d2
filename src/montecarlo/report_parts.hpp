// The parts of a Monte Carlo report (report.cpp puts them together): what
// every part reads (ReportContext), the pass over runs.csv behind the
// figures and the authority table (report_data.cpp), the findings
// (report_findings.cpp), the sections of tables (report_sections.cpp) and
// the figures (report_figures.cpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "montecarlo/included.hpp"
#include "montecarlo/report_doc.hpp"
#include "montecarlo/rules.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/stats.hpp"
#include "montecarlo/study.hpp"
#include "montecarlo/summary.hpp"
#include "plot/figure.hpp"

namespace tra::montecarlo {

/// What the report needs from runs.csv, in one pass of bounded memory.
struct PassData {
  std::vector<std::vector<QuantileSketch>> metric;  ///< [controller][metric], over the completed runs
  std::vector<std::uint64_t> faults;                ///< per controller: runs that did not complete
  /// Paired rmse difference of each pair: fixed bins over [lo, hi], values
  /// outside are counted in the edge bins and reported.
  struct Histogram {
    double lo = 0, hi = 1;
    std::vector<std::uint64_t> counts;
    std::uint64_t below = 0, above = 0;
  };
  std::vector<Histogram> diff;
  /// A subsample (every `stride`-th run) of (input value, rmse per controller).
  std::uint64_t stride = 1;
  std::vector<double> x;
  std::vector<std::vector<double>> y;  ///< [controller][point]
  /// Control authority (AuthorityRatio) of each sample, binned by
  /// AuthorityBin; per bin and controller the completed runs, those that
  /// lost control (LostControl) and those that failed.
  struct AuthorityBin {
    std::vector<std::uint64_t> completed, lost, failed;
  };
  std::vector<AuthorityBin> authority;
  double nominal_ratio = kNaN;
  std::vector<double> ratio;                       ///< the subsample's R
  std::vector<std::vector<double>> departure;      ///< [controller][point]: departure_deg
  std::uint64_t lost_any = 0, lost_any_above = 0;  ///< samples that lost control (any controller), and with R > 1
};

/// The pass over DIR/runs.csv; `input_index` (or -1) is the input of the scatter plot.
/// @throws UsageError naming runs.csv and the line that does not fit the study.
PassData CollectPass(const Study& study, const std::string& runs_csv, const StudySummary& summary, int input_index);

/// What every part of the report reads: the study, its folder, its summary,
/// the included folders and the pass over its runs.csv.
struct ReportContext {
  const Study& study;
  const std::string& dir;
  const StudySummary& summary;
  size_t nc;        ///< controllers
  int influential;  ///< index of the most influential input, -1 if none
  const PassData& pass;
  std::string origin;            ///< the study file named in the text
  std::vector<Outcome> nominal;  ///< per controller: the nominal plant (study.base, its sensor.seed)
  const IncludedStudies& included;

  std::string label(size_t c) const { return ControllerLabel(study.mc.controllers[c]); }
  std::string name(size_t c) const { return ControllerName(study.mc.controllers[c]); }
  const ControllerSummary& of(size_t c) const { return summary.of(name(c)); }
};

/// The nominal plant with every controller: study.base as it is (its own sensor.seed).
std::vector<Outcome> NominalOutcomes(const Study& study);

/// The Findings section.
void Findings(const ReportContext& x, Doc& doc);

/// The sections of tables, in the report's order.
void Introduction(const ReportContext& x, Doc& doc);
/// The commands that regenerate the report and what the study folder holds (near the end, before the method).
void Regeneration(const ReportContext& x, Doc& doc);
void UncertaintySet(const ReportContext& x, Doc& doc);
void Failures(const ReportContext& x, Doc& doc);
/// The study's [requirements] (none: no section): per requirement and controller p_violation, its
/// Wilson interval, violations / runs and the quantiles of rho, from summary.json.
void RequirementsSection(const ReportContext& x, Doc& doc);
void MetricsSection(const ReportContext& x, Doc& doc);
void PairedDifferences(const ReportContext& x, Doc& doc);
void Spearman(const ReportContext& x, Doc& doc);
void SobolSection(const ReportContext& x, Doc& doc);
void WorstCaseSection(const ReportContext& x, Doc& doc);
void ControlAuthority(const ReportContext& x, Doc& doc);
void MethodSection(const ReportContext& x, Doc& doc);
void Performance(const ReportContext& x, Doc& doc);

/// The section of the report a figure is shown in, directly after the
/// section's tables.
enum class FigureSection { kFailures, kRequirements, kMetrics, kPaired, kSpearman, kSobol, kWorstRuns, kAuthority };

/// A figure drawn into DIR/figures: its PNG, its caption and its section.
struct DrawnFigure {
  FigureSection section;
  std::string relative_png;  ///< "figures/STEM.png"
  std::string png_bytes;
  std::string caption;
};

/// Every figure, drawn into DIR/figures (and the worst runs, re-simulated,
/// into DIR/worst).
/// @throws SimulationFailure if a worst run's re-simulation does not complete.
std::vector<DrawnFigure> DrawFigures(const ReportContext& x, const std::string& gnuplot, std::ostream& log);

/// The figures of `section`, each with its caption, in the order they were drawn.
void PlaceFigures(const std::vector<DrawnFigure>& figures, FigureSection section, Doc& doc);

// Text shared by the parts.
/// A count as text.
inline std::string Count(std::uint64_t n) { return std::to_string(n); }
/// A probability in percent with its unit; "n/a" (without the unit) when it is not finite.
std::string Pct(double p, int digits = 3);
/// "[lo, hi]" with `digits` significant digits.
std::string IntervalText(const Interval& i, int digits = 4);
/// A Sobol index and its interval, "0.659 [0.524, 0.833]".
std::string IndexWithInterval(double value, const Interval& interval);
/// The first `shown` inputs of a ranking with their intervals and rank
/// ranges, "`a` 0.659 [0.524, 0.833] (rank 1-3), ...", then the neighbours
/// among them whose intervals overlap at N = n, each with the N at which the
/// 1/sqrt(N) extrapolation would separate them, or that it would not.
std::string RankingText(const std::vector<RankedInput>& ranked, size_t shown, std::uint64_t n);
/// "holds at twice N" or "moved at twice N (...)", with the pairs.
std::string RankingChangeText(const RankingChange& change);
/// "[lo %, hi %]".
std::string PctInterval(const Interval& i);
/// "`option`".
inline std::string InputLabel(const UncertainInput& input) { return "`" + input.option + "`"; }
/// The label of the controller named `name` ("PID", "AISMC").
std::string LabelOf(const std::string& name);

}  // namespace tra::montecarlo
