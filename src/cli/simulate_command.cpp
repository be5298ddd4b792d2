// `tra simulate`: one simulation, its trajectory.csv and summary.json.
#include <cstdio>
#include <optional>
#include <memory>
#include <stdexcept>
#include <ostream>

#include "base/files.hpp"
#include "base/format.hpp"
#include "base/text.hpp"
#include "cli/commands.hpp"
#include "cli/command_line.hpp"
#include "cli/help.hpp"
#include "io/output.hpp"
#include "io/noise_file.hpp"
#include "model/options.hpp"
#include "plot/figure.hpp"
#include "plot/gnuplot.hpp"
#include "plot/trajectory_figure.hpp"
#include "model/params_of.hpp"
#include "sim/simulator.hpp"

namespace po = boost::program_options;

namespace tra::cli {
namespace {

const char* kUsage =
    "usage: tra simulate [STUDY.ini] [--section.key=value ...] --out DIR\n\n"
    "Simulates one run: trajectory.csv (one row per sample) and summary.json\n"
    "(metrics, resolved parameters, mass events, solver statistics) in DIR.\n"
    "Defaults are the paper's Case 1 (docs/model.md section 5); a study file's\n"
    "values override them and command-line values override the file. --plot also\n"
    "draws trajectory.png and trajectory.svg: the roll angle and its reference, the\n"
    "applied input, and the sliding mass.\n\n";

// Rows of trajectory.csv above which the command warns before it starts
// (about 250 bytes a row); sim.t_end allows at most 1e8 grid intervals.
constexpr long kLargeTrajectoryRows = 10000000;

// Runs one simulation and writes its files into `dir`. Returns the exit code.
int RunAndWrite(const Params& params, const std::string& dir, std::ostream& err, SimResult& result,
                plot::TrajectoryFigureRows* figure) {
  const auto noise = AsUsage("", [&] { return ReadRunNoise(params); });
  const std::vector<NoiseSample>* noise_ptr = noise ? &*noise : nullptr;
  EnsureWritableDir(dir);
  const long rows = params.GridIntervals() + 1;
  if (rows > kLargeTrajectoryRows)
    err << "tra simulate: warning: trajectory.csv will have " << rows << " rows (about "
        << Significant(static_cast<double>(rows) * 250e-9, 2) << " GB)\n";
  TrajectoryWriter writer(dir);
  Simulator simulator;
  const RowObserver write_row = [&](const TrajectoryRow& row) {
    writer.Write(row);
    if (figure) figure->Add(row);
  };
  nlohmann::json summary_json;
  std::unique_ptr<SensitivityWriter> tangents;
  if (params.sim.sensitivity.empty()) {
    result = simulator.Run(params, write_row, noise_ptr);
    summary_json = SummaryJson(params, result);
  } else {
    const std::vector<std::string> options = ParseSensitivityOptions(params.sim.sensitivity, params);
    tangents = std::make_unique<SensitivityWriter>(dir, options);
    Sensitivity sens;
    result = simulator.Differentiate(
        params, options, sens, write_row, [&](double t, const double* d, bool valid) { tangents->Write(t, d, valid); },
        noise_ptr);
    summary_json = SummaryJson(params, result);
    AddSensitivityJson(summary_json, sens);
  }
  const std::string summary = summary_json.dump(2) + "\n";
  if (!result.ok()) {
    writer.CommitPartial();
    if (tangents) tangents->CommitPartial();
    WriteFileAtomically(dir + "/summary.partial.json", summary);
    err << "tra simulate: " << StatusName(result.status) << ": " << result.message << "\n"
        << "tra simulate: the " << result.rows << " rows computed are in " << dir
        << "/trajectory.partial.csv; earlier results in " << dir << " are untouched\n";
    return kExitSolver;
  }
  // summary.json describes trajectory.csv: the old one goes first and the new
  // one comes last, so that no reader ever sees a summary beside a trajectory
  // of another run, whatever stops the process in between.
  AtomicFile summary_file(dir + "/summary.json");
  if (std::fputs(summary.c_str(), summary_file.get()) < 0) throw std::runtime_error("cannot write " + dir + "/summary.json");
  std::remove((dir + "/summary.json").c_str());
  writer.Commit();
  if (tangents) {
    tangents->Commit();
    std::remove((dir + "/sensitivity.partial.csv").c_str());
  }
  summary_file.Commit();
  // A complete run supersedes the leftovers of an earlier failed one.
  std::remove((dir + "/trajectory.partial.csv").c_str());
  std::remove((dir + "/summary.partial.json").c_str());
  return kExitOk;
}

// The metrics of a run with their units, one line.
std::string MetricsText(const SimResult& result) {
  const Metrics& m = result.metrics;
  std::string text = "RMSE " + Significant(m.rmse_deg, 5) + " deg (" + Significant(m.rmse_rad, 5) + " rad), effort " +
                     Significant(m.effort, 5) + " rad^2/s^3, TV(u) " + Significant(m.tv_u, 5) + " rad/s^2, max |u| " +
                     Significant(m.max_abs_u, 5) + " rad/s^2, saturated " +
                     Significant(100 * m.saturated_fraction, 3) + " % of the time";
  if (m.overshoot_pct) text += ", overshoot " + Significant(*m.overshoot_pct, 3) + " %";
  if (m.settled) text += *m.settled ? ", settled at " + Significant(*m.settling_time, 4) + " s" : ", not settled";
  const size_t events = result.events.size();
  text += ", " + std::to_string(events) + " mass event" + (events == 1 ? "" : "s");
  return text + "\n";
}

}  // namespace

int Simulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  po::options_description flags("simulate options");
  flags.add_options()("help,h", "print this help")("out,o", po::value<std::string>()->value_name("DIR"),
                                                    "output folder (created if needed)")(
      "plot", po::bool_switch(), "also draw trajectory.png and trajectory.svg (needs gnuplot)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  Params params;
  config::TableGroup<Params> model(ModelOptions(), params);
  Invocation inv = ParseArgs(args, flags, {&model});
  if (inv.Has("help")) {
    out << kUsage << flags << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << "trajectory.csv has one row per sample (at most 1e8; a warning above 1e7 rows, about 2.5 GB).\n"
        << "Exit codes: 0 ok, 2 bad input, 3 integrator failure, non-finite state or metric, or a continuous\n"
        << "run over sim.max_steps (trajectory.partial.csv kept).\n";
    return kExitOk;
  }
  inv.Load({&model});
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  const std::string dir = inv.Flag("out");
  inv.Check([&] { params.Validate(); });
  if (inv.Switch("plot")) plot::CheckGnuplot(inv.Flag("gnuplot"));  // before the run, not after
  SimResult result;
  std::optional<plot::TrajectoryFigureRows> figure;
  if (inv.Switch("plot")) figure.emplace(params.GridIntervals() + 1);
  const int code = RunAndWrite(params, dir, err, result, figure ? &*figure : nullptr);
  if (code != kExitOk) return code;
  out << MetricsText(result) << "wrote " << dir << "/trajectory.csv" << (params.sim.sensitivity.empty() ? "" : ", " + dir + "/sensitivity.csv")
      << " and " << dir << "/summary.json\n";
  if (figure) {
    const std::string title = std::string("tra simulate: ") + ControllerLabel(params.controller.type) + ", " +
                              (params.reference.type == ReferenceType::kConstant ? "constant" : "cosine") +
                              " reference, RMSE " + Significant(result.metrics.rmse_deg, 4) + " deg";
    plot::DrawFigure(plot::TrajectoryFigure(params, *figure, title), dir, inv.Flag("gnuplot"));
    out << "wrote " << dir << "/trajectory.png and " << dir << "/trajectory.svg\n";
  }
  return kExitOk;
}

}  // namespace tra::cli
