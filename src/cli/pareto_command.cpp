// `tra pareto`: the RMSE-effort fronts of the PID and the AISMC.
#include <ostream>

#include "base/stop_signal.hpp"
#include "base/text.hpp"
#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/help.hpp"
#include "cli/optimiser_run.hpp"
#include "cli/ranks.hpp"
#include "io/study_requirements.hpp"
#include "model/options.hpp"
#include "optimize/commands.hpp"

namespace po = boost::program_options;

namespace tra::cli {
namespace {

using namespace tra::optimize;

const char* kUsage =
    "usage: tra pareto [STUDY.ini] [--optimize.key=value ...] [--pareto.key=value ...] --out DIR\n"
    "\n"
    "Traces the RMSE-effort trade-off of the PID and the AISMC by an epsilon-constraint sweep: for\n"
    "each controller the gains of least mean RMSE over the scenario set (point 0), the knee (point 1,\n"
    "the least mean effort with the RMSE within pareto.rmse_slack of point 0), the gains of least\n"
    "mean effort (point N = pareto.points), and between them N - 2 points minimising the mean RMSE\n"
    "subject to mean effort <= epsilon, epsilon stepping down evenly, each point warm-started from\n"
    "its neighbour. pareto.points counts points 1 to N; each front lists N + 1 points. A point\n"
    "another has less of both is marked dominated, with the point that dominates it (dominated_by).\n"
    "The scenario set, seeds, bounds, threads and any constraints (optimize.max_*) are those of\n"
    "[optimize] (see tra optimize --help); optimize.params lists the gains to vary (each gain\n"
    "goes to its own controller; a controller with none listed varies all its active gains).\n"
    "\n"
    "Writes into DIR: front.csv (every point), pareto.json (the points, the study's gains, the\n"
    "comparison at equal effort), pareto.png/.svg (both fronts, the study's gains marked) and\n"
    "README.md (the report: with --optimized, also the results of earlier tra optimize runs).\n";

po::options_description Flags() {
  po::options_description flags("pareto options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "optimized", po::value<std::string>()->value_name("DIR,..."),
      "result folders of tra optimize runs (comma-separated) whose results README.md includes")(
      "heldout", po::value<std::string>()->value_name("DIR,..."),
      "the selection set: tra montecarlo folders (comma-separated) of gain sets on the same held-out "
      "samples, one folder per case (a gain set's folders share its mc.title, in the same order of cases); "
      "the first gain set is the baseline the others are compared with run by run (runs.csv: the same "
      "samples, checked); README.md picks the gains to take on it")(
      "confirm", po::value<std::string>()->value_name("DIR,..."),
      "the confirmation set: the same gain sets and cases as --heldout, run with another mc.seed; README.md "
      "states the improvement of the gains picked on these runs only")(
      "regenerate", po::value<std::string>()->value_name("COMMAND"),
      "the command README.md names as the one that regenerates it")(
      "resume", po::bool_switch(),
      "continue the sweep interrupted in --out DIR (its checkpoint.json; the same study and options, only "
      "optimize.threads may change): to the result of an uninterrupted run")(
      "discard-checkpoint", po::bool_switch(),
      "remove the checkpoint.json of an interrupted sweep in --out DIR and start afresh (without it, or "
      "--resume, a run into a folder with a checkpoint is refused)")(
      "interrupt-after", po::value<std::string>()->value_name("N"),
      "testing: stop as if interrupted once N evaluations of the sweep (all its fronts) are done")(
      "no-figures", po::bool_switch(), "skip the figure (gnuplot is then not needed)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  return flags;
}

int ParetoBody(const std::vector<std::string>& args, parallel::Comm& comm, std::ostream& out, std::ostream& err) {
  const po::options_description flags = Flags();
  Params params;
  OptimizeOptions options;
  ParetoOptions pareto;
  config::TableGroup<Params> model(ModelOptions(), params);
  config::TableGroup<OptimizeOptions> optimize(OptimizeTable(), options);
  config::TableGroup<ParetoOptions> pareto_group(ParetoTable(), pareto);
  // A study's [requirements] are read and their formulas checked; the sweep does not use them.
  requirements::RequirementsGroup requirements_section;
  Invocation inv = ParseArgs(args, flags, {&model, &optimize, &pareto_group, &requirements_section});
  if (inv.Has("help")) {
    out << kUsage << RunHelp() << "\n" << Visible("pareto options", flags) << "\n"
        << Describe("Pareto options (also INI keys: [pareto] key = value)", ParetoTable()) << "\n"
        << Describe("Optimisation options (also INI keys: [optimize] key = value)", OptimizeTable()) << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input, 3 the start gains fail.\n";
    return kExitOk;
  }
  inv.Load({&model, &optimize, &pareto_group, &requirements_section});
  ParetoStudy study = PrepareParetoStudy(inv, options, pareto, params,
                                         {StudiesDir() + "/case1.ini", StudiesDir() + "/case2.ini"});
  CheckRanks(study.setup.options, comm.size());
  const CommandRun run = OptimiserRun(inv, comm, err);
  ReportRequest report;
  if (inv.Has("optimized")) report.optimized = SplitList(inv.Flag("optimized"));
  if (inv.Has("heldout")) report.heldout = SplitList(inv.Flag("heldout"));
  if (inv.Has("confirm")) report.confirm = SplitList(inv.Flag("confirm"));
  report.command = "tra pareto";
  for (const auto& a : args) report.command += " " + (a.find(' ') == std::string::npos ? a : "'" + a + "'");
  report.regenerate = inv.Flag("regenerate");
  StopSignals signals;
  return ExitOf(RunParetoCommand(study, run, report), comm, out, err);
}

}  // namespace

int Pareto(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return RunOnRanks("pareto", out, err, [&](parallel::Comm& comm, std::ostream& o, std::ostream& e) {
    return ParetoBody(args, comm, o, e);
  });
}

}  // namespace tra::cli
