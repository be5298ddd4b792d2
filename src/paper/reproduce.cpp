#include "paper/reproduce.hpp"

#include <filesystem>

#include <iomanip>
#include <ostream>
#include <stdexcept>
#include <thread>

#include "base/format.hpp"
#include "base/progress.hpp"
#include "model/options.hpp"
#include "io/output.hpp"
#include "plot/figure.hpp"
#include "plot/gnuplot.hpp"
#include "paper/markdown.hpp"

namespace tra::paper {
namespace {

std::string RunStem(int case_index, int controller_index) {
  return CaseName(case_index) + "_" + ControllerName(ControllerOf(controller_index));
}

std::string Opt(const std::optional<double>& v) { return v ? CsvNumber(*v) : std::string(); }

std::string MetricsCsv(const ReportData& data) {
  std::vector<std::vector<std::string>> rows;
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      const Run& run = data.Paper(c, k);
      const Metrics& m = run.result.metrics;
      rows.push_back({CaseName(c), ControllerName(ControllerOf(k)), CsvNumber(m.rmse_deg), CsvNumber(m.rmse_rad),
                      CsvNumber(m.effort), CsvNumber(m.tv_u), CsvNumber(m.max_abs_u), CsvNumber(m.saturated_fraction),
                      Opt(m.overshoot_pct), Opt(m.settling_time), std::to_string(run.result.events.size()),
                      CsvNumber(run.extra.rmse_deg), CsvNumber(run.extra.max_abs_e_deg)});
    }
  }
  return CsvText({kMetricsColumns}, rows);
}

std::string RobustnessCsv(const ReportData& data) {
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < data.readings.size(); ++i) {
    for (int c = 0; c < kCaseCount; ++c) {
      for (int k = 0; k < kControllerCount; ++k) {
        const Run* run = data.reading_runs[i][c][k];
        if (!run) continue;
        rows.push_back({data.readings[i].id, CaseName(c), ControllerName(ControllerOf(k)), FormatOverrides(run->overrides),
                        CsvNumber(run->result.metrics.rmse_deg), CsvNumber(run->result.metrics.rmse_rad),
                        CsvNumber(run->extra.rmse_deg)});
      }
    }
  }
  return CsvText({kRobustnessColumns}, rows);
}

std::string EventsCsv(const ReportData& data) {
  std::vector<std::vector<std::string>> rows;
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      for (auto row : EventRows(data.Paper(c, k))) {
        row.insert(row.begin(), {CaseName(c), ControllerName(ControllerOf(k))});
        rows.push_back(std::move(row));
      }
    }
  }
  return CsvText({std::string("case,controller,") + kEventColumns}, rows);
}

// The run of case c and controller k with `overrides` on top of the study.
Run MakeRun(const Cases& cases, int c, int k, const Overrides& overrides) {
  Run run;
  run.case_index = c;
  run.controller_index = k;
  run.overrides = overrides;
  run.params = RunParams(cases, c, k, overrides);
  return run;
}

int DefaultJobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(std::min(n, 16u));
}

// Draws every figure into DIR/figures (plot::DrawFigure: renamed into place
// once gnuplot has succeeded).
void WriteFigures(const ReportData& data, const std::string& dir, const std::string& gnuplot, std::ostream& out) {
  const std::string figures_dir = dir + "/figures";
  EnsureWritableDir(figures_dir);
  for (const plot::FigureSpec& figure : PaperFigures(data.PaperRunPointers())) {
    plot::DrawFigure(figure, figures_dir, gnuplot);
    out << "wrote " << figures_dir << "/" << figure.stem << ".png and .svg\n";
  }
}

// The full trajectories of the paper runs, in a folder git ignores.
void WriteFullTrajectories(const ReportData& data, const std::string& dir) {
  const std::string full = dir + "/full";
  EnsureWritableDir(full);
  WriteFileAtomically(full + "/.gitignore", "# written by tra reproduce --full-trajectories; never committed\n*\n");
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      const Run& run = data.Paper(c, k);
      const std::string run_dir = full + "/" + RunStem(c, k);
      EnsureWritableDir(run_dir);
      TrajectoryWriter writer(run_dir);
      for (const TrajectoryRow& row : run.rows) writer.Write(row);
      WriteFileAtomically(run_dir + "/summary.json", SummaryJson(run.params, run.result).dump(2) + "\n");
      writer.Commit();
    }
  }
}

void PrintTable(const ReportData& data, std::ostream& out) {
  out << std::left << std::setw(7) << "case" << std::setw(12) << "controller" << std::right << std::setw(11)
      << "rmse_deg" << std::setw(11) << "rmse_rad" << std::setw(10) << "effort" << std::setw(10) << "tv_u"
      << std::setw(9) << "max|u|" << std::setw(10) << "sat_frac" << std::setw(12) << "overshoot%" << std::setw(13)
      << "settle_s" << "\n";
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      const Metrics& m = data.Paper(c, k).result.metrics;
      out << std::left << std::setw(7) << CaseName(c) << std::setw(12) << ControllerName(ControllerOf(k)) << std::right
          << std::setw(11) << Sig(m.rmse_deg, 4) << std::setw(11) << Sig(m.rmse_rad, 4) << std::setw(10)
          << Sig(m.effort, 4) << std::setw(10) << Sig(m.tv_u, 4) << std::setw(9) << Sig(m.max_abs_u, 4)
          << std::setw(10) << Sig(m.saturated_fraction, 2) << std::setw(12)
          << (m.overshoot_pct ? Sig(*m.overshoot_pct, 3) : std::string("-")) << std::setw(13)
          << (m.settling_time ? Sig(*m.settling_time, 4) : std::string(m.settled ? "not settled" : "-")) << "\n";
    }
  }
}

}  // namespace

void ReproduceOptions::Validate() const {
  if (out_dir.empty()) throw std::invalid_argument("--out must name a folder");
  if (studies_dir.empty()) throw std::invalid_argument("--studies must name a folder");
  if (jobs < 0) throw std::invalid_argument("--jobs must be >= 0 (0: one per hardware thread), is " +
                                            std::to_string(jobs));
  if (figures && gnuplot.empty()) throw std::invalid_argument("--gnuplot must name a program");
}

PaperRuns ReportData::PaperRunPointers() const {
  PaperRuns runs{};
  for (int c = 0; c < kCaseCount; ++c)
    for (int k = 0; k < kControllerCount; ++k) runs[c][k] = &Paper(c, k);
  return runs;
}

std::unique_ptr<ReportData> ComputeReport(const Cases& cases, int jobs) {
  auto data = std::make_unique<ReportData>();
  data->cases = cases;
  data->readings = Readings(cases);
  // One list of runs: the paper's four (rows kept), then the readings'.
  std::vector<Run> runs;
  std::vector<bool> keep;
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      runs.push_back(MakeRun(cases, c, k, {}));
      keep.push_back(true);
    }
  }
  for (size_t i = 1; i < data->readings.size(); ++i) {
    const Reading& reading = data->readings[i];
    for (int c = 0; c < kCaseCount; ++c) {
      if (!reading.applies[c]) continue;
      for (int k = 0; k < kControllerCount; ++k) {
        runs.push_back(MakeRun(cases, c, k, reading.overrides[c]));
        keep.push_back(false);
      }
    }
  }
  ExecuteRuns(runs, keep, jobs == 0 ? DefaultJobs() : jobs);
  data->paper.assign(std::make_move_iterator(runs.begin()), std::make_move_iterator(runs.begin() + 4));
  data->robustness.assign(std::make_move_iterator(runs.begin() + 4), std::make_move_iterator(runs.end()));
  size_t next = 0;
  data->reading_runs.resize(data->readings.size());
  for (size_t i = 0; i < data->readings.size(); ++i) {
    for (int c = 0; c < kCaseCount; ++c) {
      for (int k = 0; k < kControllerCount; ++k) {
        if (i == 0) {
          data->reading_runs[i][c][k] = &data->Paper(c, k);
        } else if (!data->readings[i].applies[c]) {
          data->reading_runs[i][c][k] = nullptr;
        } else {
          data->reading_runs[i][c][k] = &data->robustness[next++];
        }
      }
    }
  }
  return data;
}

std::vector<std::pair<std::string, std::string>> ReportTextFiles(const ReportData& data) {
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back("README.md", ReportMarkdown(data));
  files.emplace_back("metrics.csv", MetricsCsv(data));
  files.emplace_back("robustness.csv", RobustnessCsv(data));
  files.emplace_back("events.csv", EventsCsv(data));
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      const Run& run = data.Paper(c, k);
      files.emplace_back("data/" + RunStem(c, k) + ".csv", CsvText({kPlotColumns}, PlotRows(run)));
      files.emplace_back("data/" + RunStem(c, k) + ".summary.json",
                         SummaryJson(run.params, run.result).dump(2) + "\n");
    }
  }
  if (data.calibration)
    for (auto& file : CalibrationFiles(*data.calibration)) files.push_back(std::move(file));
  return files;
}

void Reproduce(const ReproduceOptions& options, std::ostream& out, std::ostream& err) {
  options.Validate();
  if (options.figures) plot::CheckGnuplot(options.gnuplot);  // before minutes of work, not after
  const Cases cases = LoadCases(options.studies_dir);
  // The folders are checked before the work, and removed again if the work
  // fails and they were not there before.
  namespace fs = std::filesystem;
  const std::string data_dir = options.out_dir + "/data";
  const bool had_dir = fs::exists(options.out_dir), had_data = fs::exists(data_dir);
  EnsureWritableDir(options.out_dir);
  EnsureWritableDir(data_dir);
  std::unique_ptr<ReportData> data;
  // Progress by stage (the stages take seconds each; their parts run in parallel).
  Progress progress(err, Progress::Auto(err), "tra reproduce", 3, "stages");
  try {
    progress.Update(0, "the paper's runs and every alternative reading");
    data = ComputeReport(cases, options.jobs);
    progress.Update(1, "the calibration fits to Table I");
    data->calibration = ComputeCalibration(cases, options.out_dir, options.jobs == 0 ? DefaultJobs() : options.jobs);
    progress.Update(2, "the report and figures");
  } catch (...) {
    std::error_code ec;
    if (!had_data) fs::remove(data_dir, ec);
    if (!had_dir) fs::remove(options.out_dir, ec);
    throw;
  }
  PrintTable(*data, out);
  // One set: every file written first, then renamed, README.md (which
  // describes the others) last.
  const auto files = ReportTextFiles(*data);
  FileSet set;
  for (size_t i = 1; i <= files.size(); ++i) {
    const auto& [path, text] = files[i % files.size()];
    set.Add(options.out_dir + "/" + path, text);
  }
  set.Commit();
  out << "wrote " << options.out_dir << "/README.md, metrics.csv, robustness.csv, events.csv, data/ and calibration/\n";
  if (options.full_trajectories) {
    WriteFullTrajectories(*data, options.out_dir);
    out << "wrote " << options.out_dir << "/full/case{1,2}_{pid,aismc}/trajectory.csv (git-ignored)\n";
  }
  if (options.figures) WriteFigures(*data, options.out_dir, options.gnuplot, out);
  progress.Update(3);
  progress.Finish();
}

}  // namespace tra::paper
