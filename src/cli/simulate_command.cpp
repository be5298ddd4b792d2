// `tra simulate`: one simulation, its trajectory.csv and summary.json.
#include <cmath>
#include <optional>
#include <ostream>

#include "base/files.hpp"
#include "base/format.hpp"
#include "base/text.hpp"
#include "cli/commands.hpp"
#include "cli/command_line.hpp"
#include "cli/help.hpp"
#include "io/noise_file.hpp"
#include "io/run_files.hpp"
#include "model/options.hpp"
#include "plot/figure.hpp"
#include "plot/gnuplot.hpp"
#include "plot/trajectory_figure.hpp"
#include "io/study_requirements.hpp"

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
    "applied input, and the sliding mass.\n\n"
    "Each requirement of the study ([requirements], below) is printed with its\n"
    "robustness rho and written to summary.json as requirements.NAME.robustness\n"
    "(\"inf\"/\"-inf\" when it rests on empty windows).\n\n";

// Rows of trajectory.csv above which the command warns before it starts
// (about 250 bytes a row); sim.t_end allows at most 1e8 grid intervals.
constexpr long kLargeTrajectoryRows = 10000000;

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
  requirements::RequirementsGroup section;
  Invocation inv = ParseArgs(args, flags, {&model, &section});
  if (inv.Has("help")) {
    out << kUsage << Visible("simulate options", flags) << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << kRequirementsHelp << "trajectory.csv has one row per sample (at most 1e8; a warning above 1e7 rows, about 2.5 GB).\n"
        << "Exit codes: 0 ok, 2 bad input, 3 integrator failure, non-finite state or metric, or a continuous\n"
        << "run over sim.max_steps (trajectory.partial.csv kept).\n";
    return kExitOk;
  }
  inv.Load({&model, &section});
  const requirements::StudyRequirements& reqs = section.requirements();
  requirements::SignalRecorder recorder(reqs);
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  const std::string dir = inv.Flag("out");
  inv.Check([&] { params.Validate(); });
  if (inv.Switch("plot")) plot::CheckGnuplot(inv.Flag("gnuplot"));  // before the run, not after
  std::optional<plot::TrajectoryFigureRows> figure;
  if (inv.Switch("plot")) figure.emplace(params.GridIntervals() + 1);
  const auto noise = AsUsage("", [&] { return ReadRunNoise(params); });
  EnsureWritableDir(dir);
  if (params.GridIntervals() + 1 > kLargeTrajectoryRows)
    err << "tra simulate: warning: trajectory.csv will have " << params.GridIntervals() + 1 << " rows (about "
        << Significant(static_cast<double>(params.GridIntervals() + 1) * 250e-9, 2) << " GB)\n";
  std::vector<double> rho;
  const SimResult result = WriteRunFiles(
      params, dir,
      [&](const TrajectoryRow& row) {
        if (figure) figure->Add(row);
        if (!reqs.empty()) recorder.Add(row);
      },
      noise ? &*noise : nullptr,
      [&](nlohmann::json& summary, const SimResult& run) {
        if (reqs.empty()) return;
        rho = recorder.Robustness(run);
        summary["requirements"] = requirements::RequirementsJson(reqs, rho);
      });
  if (!result.ok()) {
    err << "tra simulate: " << StatusName(result.status) << ": " << result.message << "\n"
        << "tra simulate: the " << result.rows << " rows computed are in " << dir
        << "/trajectory.partial.csv; earlier results in " << dir << " are untouched\n";
    return kExitSolver;
  }
  out << MetricsLine(result);
  for (size_t r = 0; r < reqs.size(); ++r)
    out << "requirement " << reqs[r].name() << " (" << reqs[r].text << "): rho = " << requirements::RobustnessText(rho[r]) << ", "
        << requirements::Verdict(rho[r]) << "\n";
  out << "wrote " << dir << "/trajectory.csv"
      << (params.sim.sensitivity.empty() ? "" : ", " + dir + "/sensitivity.csv") << " and " << dir << "/summary.json\n";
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
