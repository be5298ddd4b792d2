// `tra pareto`: the RMSE-effort fronts of the PID and the AISMC.
#include <iomanip>
#include <ostream>

#include "base/files.hpp"
#include "base/format.hpp"
#include "base/text.hpp"
#include "cli/commands.hpp"
#include "cli/help.hpp"
#include "cli/ranks.hpp"
#include "cli/command_line.hpp"
#include "model/options.hpp"
#include "optimize/checkpoint.hpp"
#include "base/stop_signal.hpp"
#include <filesystem>
#include <map>
#include "optimize/heldout.hpp"
#include "optimize/pareto_study.hpp"
#include "plot/gnuplot.hpp"

namespace po = boost::program_options;

namespace tra::cli {
namespace {

using namespace tra::optimize;

const char* kUsage =
    "usage: tra pareto [STUDY.ini] [--optimize.key=value ...] [--pareto.key=value ...] --out DIR\n"
    "\n"
    "Traces the RMSE-effort trade-off of the PID and the AISMC by an epsilon-constraint sweep: for\n"
    "each controller the gains of least mean RMSE over the scenario set, the gains of least mean\n"
    "effort, and between them pareto.points - 2 points minimising the mean RMSE subject to mean\n"
    "effort <= epsilon, epsilon stepping down evenly, each point warm-started from its neighbour.\n"
    "The scenario set, seeds, bounds, threads and any constraints (optimize.max_*) are those of\n"
    "[optimize] (see tra optimize --help); optimize.params lists the gains to vary (each gain\n"
    "goes to its own controller; a controller with none listed varies all its active gains).\n"
    "\n"
    "Writes into DIR: front.csv (every point), pareto.json (the points, the study's gains, the\n"
    "comparison at equal effort), pareto.png/.svg (both fronts, the study's gains marked) and\n"
    "README.md (the report: with --optimized, also the results of earlier tra optimize runs).\n"
    "A progress line goes to stderr when it is a terminal.\n";

po::options_description Flags() {
  po::options_description flags("pareto options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "optimized", po::value<std::string>()->value_name("DIR,..."),
      "result folders of tra optimize runs (comma-separated) whose results README.md includes")(
      "heldout", po::value<std::string>()->value_name("DIR,..."),
      "tra montecarlo folders (comma-separated), one per gain set on the same held-out samples, whose "
      "summary.json README.md compares side by side (the gain set's name: its mc.title); the first is the "
      "baseline the others are compared with run by run (runs.csv: the same samples, checked)")(
      "regenerate", po::value<std::string>()->value_name("COMMAND"),
      "the command README.md names as the one that regenerates it")(
      "resume", po::bool_switch(),
      "continue the sweep interrupted in --out DIR (its checkpoint.json; the same study and options, only "
      "optimize.threads may change): to the result of an uninterrupted run")(
      "interrupt-after", po::value<std::string>()->value_name("N"),
      "testing: stop as if interrupted once N evaluations of a front are done")(
      "no-figures", po::bool_switch(), "skip the figure (gnuplot is then not needed)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  return flags;
}

void PrintFronts(const ParetoResult& result, std::ostream& out) {
  for (const auto& f : result.fronts) {
    out << "tra pareto: " << ControllerName(f.controller) << ": " << f.points.size() << " points, " << f.evaluations
        << " evaluations in " << Significant(f.wall_s, 4) << " s; study gains: RMSE "
        << Significant(RadToDeg(f.start_set.rmse_rad), 4) << " deg, effort " << Significant(f.start_set.effort, 6)
        << ", TV(u) " << Significant(f.start_set.tv_u, 5) << "\n";
    for (const auto& p : f.points)
      out << "  " << std::setw(2) << p.index << " " << std::left << std::setw(10) << p.kind << std::right << " RMSE "
          << Significant(RadToDeg(p.set.rmse_rad), 4) << " deg  effort " << Significant(p.set.effort, 6) << "  TV(u) "
          << Significant(p.set.tv_u, 5) << (p.feasible ? "" : "  infeasible") << (p.dominated ? "  dominated" : "") << "\n";
  }
  if (result.comparison.empty()) return;
  const bool tv = result.fronts.front().tv;
  out << (tv ? "at equal TV(u) (RMSE deg):" : "at equal effort (RMSE deg):");
  for (const auto& f : result.fronts) out << " " << ControllerName(f.controller);
  out << "\n";
  for (const auto& row : result.comparison) {
    out << (tv ? "  TV(u) " : "  effort ") << Significant(row.effort, 6);
    for (double r : row.rmse_rad) out << "  " << Significant(RadToDeg(r), 4);
    out << "\n";
  }
}


int ParetoBody(const std::vector<std::string>& args, parallel::Comm& comm, std::ostream& out, std::ostream& err) {
  const po::options_description flags = Flags();
  Params params;
  OptimizeOptions options;
  ParetoOptions pareto;
  config::TableGroup<Params> model(ModelOptions(), params);
  config::TableGroup<OptimizeOptions> optimize(OptimizeTable(), options);
  config::TableGroup<ParetoOptions> pareto_group(ParetoTable(), pareto);
  Invocation inv = ParseArgs(args, flags, {&model, &optimize, &pareto_group});
  if (inv.Has("help")) {
    out << kUsage << "\n" << flags << "\n"
        << Describe("Pareto options (also INI keys: [pareto] key = value)", ParetoTable()) << "\n"
        << Describe("Optimisation options (also INI keys: [optimize] key = value)", OptimizeTable()) << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input, 3 the start gains fail.\n";
    return kExitOk;
  }
  inv.Load({&model, &optimize, &pareto_group});
  ParetoStudy study = PrepareParetoStudy(inv, options, pareto, params,
                                         {StudiesDir() + "/case1.ini", StudiesDir() + "/case2.ini"});
  CheckRanks(study.setup.options, comm.size());
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  const std::string dir = inv.Flag("out");
  ReadmeInputs readme;
  if (inv.Has("optimized")) readme.optimized = ReadOptimizeResults(SplitList(inv.Flag("optimized")), dir);
  if (inv.Has("heldout")) {
    const std::vector<std::string> dirs = SplitList(inv.Flag("heldout"));
    readme.heldout = ReadHeldOutSummaries(dirs, dir);
    std::vector<std::string> labels, titles;
    for (const auto& [label, summary] : readme.heldout) {
      labels.push_back(label);
      titles.push_back(summary.value("title", label));
    }
    readme.heldout_paired = CompareHeldOut(dirs, labels, titles);
  }
  const bool figures = !inv.Switch("no-figures");
  if (comm.root()) {  // the other ranks write nothing
    EnsureWritableDir(dir);
    if (figures) plot::CheckGnuplot(inv.Flag("gnuplot"));
  }

  StopSignals signals;
  const std::string fingerprint = ParetoFingerprint(study);
  std::map<std::string, Answers> answers;
  if (inv.Switch("resume")) answers = ReadParetoCheckpoint(dir, fingerprint);
  ParetoResult result = RunParetoStudy(study, err, StopRequest(inv, comm), &answers);
  if (result.interrupted) {
    if (!comm.root()) return 128 + result.interrupted;
    std::vector<std::pair<std::string, const std::vector<Evaluation>*>> fronts;
    long evaluations = 0;
    for (const auto& f : result.fronts) {
      fronts.emplace_back(ControllerName(f.controller), &f.history);
      evaluations += static_cast<long>(f.history.size());
    }
    WriteParetoCheckpoint(dir, fingerprint, fronts);
    err << "tra pareto: interrupted by signal " << result.interrupted << ": " << evaluations << " evaluations of "
        << fronts.size() << " front(s) saved in " << dir << "/" << kCheckpointJson
        << "; continue with the same command and --resume\n";
    return 128 + result.interrupted;
  }
  if (!comm.root()) return kExitOk;
  CrosscheckFronts(result, study.setup.options.crosscheck);
  if (!readme.heldout_paired.is_null()) result.json["heldout_paired"] = readme.heldout_paired;
  readme.command = "tra pareto";
  for (const auto& a : args) readme.command += " " + (a.find(' ') == std::string::npos ? a : "'" + a + "'");
  readme.regenerate = inv.Flag("regenerate");
  WriteParetoOutputs(result, dir, figures, inv.Flag("gnuplot"), readme);
  std::filesystem::remove(dir + "/" + kCheckpointJson);  // the results, now in place, replace it
  PrintFronts(result, out);
  for (size_t f = 0; f < result.fronts.size(); ++f)
    if (result.crosschecks[f])
      out << CrosscheckText(*result.crosschecks[f], std::string("the ") + ControllerName(result.fronts[f].controller) +
                                                        " front's points")
          << "\n";
  out << "wrote " << dir << "/front.csv, pareto.json, " << (figures ? "pareto.png/.svg, " : "") << "README.md\n";
  if (!result.crosscheck_passed()) {
    err << "tra pareto: the cross-check with CVODE differs beyond the accuracy contract (pareto.json: "
           "fronts[].crosscheck); run again with --sim.method=adams\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

int Pareto(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return RunOnRanks("pareto", out, err, [&](parallel::Comm& comm, std::ostream& o, std::ostream& e) {
    return ParetoBody(args, comm, o, e);
  });
}

}  // namespace tra::cli
