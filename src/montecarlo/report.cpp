#include "montecarlo/report.hpp"

#include <algorithm>
#include <filesystem>
#include <ostream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/report_parts.hpp"
#include "plot/gnuplot.hpp"

namespace tra::montecarlo {

void WriteReport(const Study& study, const std::string& dir, const ReportOptions& options, std::ostream& log) {
  const std::string summary_json = dir + "/" + kSummaryJson;
  const StudySummary summary = ReadSummary(summary_json);
  for (ControllerType c : study.mc.controllers)
    try {
      summary.of(ControllerName(c));
    } catch (const std::out_of_range&) {
      throw UsageError(summary_json + ": has no results of controller " + ControllerName(c) + " of " + dir + "/" +
                       kStudyIni + " (not the summary of this study)");
    }
  const std::string runs_csv = dir + "/" + kRunsCsv;
  if (!std::filesystem::exists(runs_csv)) throw std::runtime_error(runs_csv + ": missing (is the study finished?)");
  if (options.figures) {
    plot::CheckGnuplot(options.gnuplot);
    EnsureWritableDir(dir + "/figures");
  }
  const int influential = summary.most_influential ? InputIndex(study, summary.most_influential->input) : -1;
  const PassData pass = CollectPass(study, runs_csv, summary, influential);
  const IncludedStudies included = ReadIncludedStudies(dir, summary);
  const ReportContext x{study,
                        dir,
                        summary,
                        study.mc.controllers.size(),
                        influential,
                        pass,
                        study.mc.origin.empty() ? dir + "/study.ini" : study.mc.origin,
                        NominalOutcomes(study),
                        included};
  // Each figure is shown directly after the section whose tables it draws.
  const std::vector<DrawnFigure> figures =
      options.figures ? DrawFigures(x, options.gnuplot, log) : std::vector<DrawnFigure>();
  Doc doc;
  Introduction(x, doc);
  Findings(x, doc);
  UncertaintySet(x, doc);
  Failures(x, doc);
  PlaceFigures(figures, FigureSection::kFailures, doc);
  RequirementsSection(x, doc);
  PlaceFigures(figures, FigureSection::kRequirements, doc);
  MetricsSection(x, doc);
  PlaceFigures(figures, FigureSection::kMetrics, doc);
  PairedDifferences(x, doc);
  PlaceFigures(figures, FigureSection::kPaired, doc);
  Spearman(x, doc);
  PlaceFigures(figures, FigureSection::kSpearman, doc);
  SobolSection(x, doc);
  PlaceFigures(figures, FigureSection::kSobol, doc);
  WorstCaseSection(x, doc);
  if (std::any_of(figures.begin(), figures.end(),
                  [](const DrawnFigure& f) { return f.section == FigureSection::kWorstRuns; })) {
    doc.Heading(2, "The worst runs, re-simulated");
    PlaceFigures(figures, FigureSection::kWorstRuns, doc);
  }
  ControlAuthority(x, doc);
  PlaceFigures(figures, FigureSection::kAuthority, doc);
  Regeneration(x, doc);
  MethodSection(x, doc);
  Performance(x, doc);
  WriteFileAtomically(dir + "/report.md", doc.markdown());
  WriteFileAtomically(dir + "/report.html", doc.Html(study.mc.title));
  log << "wrote " << dir << "/report.md and " << dir << "/report.html\n";
}

}  // namespace tra::montecarlo
