#include "cli/commands.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "io/noise_file.hpp"
#include "io/options.hpp"
#include "io/output.hpp"
#include "io/study.hpp"
#include "io/text.hpp"
#include "report/gnuplot.hpp"
#include "report/reproduce.hpp"
#include "sim/simulator.hpp"

#ifndef TRA_SOURCE_DIR
#define TRA_SOURCE_DIR "."
#endif

namespace po = boost::program_options;

namespace tra::cli {
namespace {

const char* kTopUsage =
    "usage: tra COMMAND [ARGS...]\n"
    "\n"
    "Roll axis of a tilt-rotor aircraft during landing, disturbed by a mass sliding\n"
    "along the wing, under PID and adaptive integral sliding-mode control.\n"
    "\n"
    "commands:\n"
    "  simulate   one simulation: trajectory.csv and summary.json in --out DIR\n"
    "  reproduce  the paper's two cases with both controllers, metrics table\n"
    "  optimize   gain optimisation with NLopt over scenarios x seeds: result.json, best.ini\n"
    "  pareto     the RMSE-effort front of the PID and the AISMC, warm-started sweep\n"
    "  montecarlo robustness Monte Carlo: runs.csv, summary.json, report (threads, MPI)\n"
    "\n"
    "'tra COMMAND --help' lists the command's options.\n";

std::string Fmt(double v, int precision = 6) { return Significant(v, precision); }

// Runs one simulation and writes its files into `dir`. Returns the exit code.
int RunAndWrite(const Params& params, const std::string& dir, const char* command, std::ostream& err,
                SimResult& result) {
  std::vector<NoiseSample> noise;
  const std::vector<NoiseSample>* noise_ptr = nullptr;
  if (!params.continuous() && !params.sensor.noise_file.empty()) {
    noise = ReadNoiseFile(params.sensor.noise_file, params.GridIntervals() + 1);
    noise_ptr = &noise;
  }
  EnsureWritableDir(dir);
  TrajectoryWriter writer(dir);
  Simulator simulator;
  result = simulator.Run(params, [&writer](const TrajectoryRow& row) { writer.Write(row); }, noise_ptr);
  const std::string summary = SummaryJson(params, result).dump(2) + "\n";
  if (!result.ok()) {
    writer.CommitPartial();
    WriteFileAtomically(dir + "/summary.partial.json", summary);
    err << "tra " << command << ": " << StatusName(result.status) << ": " << result.message << "\n"
        << "tra " << command << ": the " << result.rows << " rows computed are in " << dir
        << "/trajectory.partial.csv; earlier results in " << dir << " are untouched\n";
    return kExitSolver;
  }
  WriteFileAtomically(dir + "/summary.json", summary);
  writer.Commit();
  // A complete run supersedes the leftovers of an earlier failed one.
  std::remove((dir + "/trajectory.partial.csv").c_str());
  std::remove((dir + "/summary.partial.json").c_str());
  return kExitOk;
}

}  // namespace

int Simulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  po::options_description command("simulate options");
  command.add_options()("help,h", "print this help")("out,o", po::value<std::string>()->value_name("DIR"),
                                                      "output folder (created if needed)");
  try {
    StudyArgs study = ParseStudyArgs(args, command);
    if (study.command.count("help")) {
      out << "usage: tra simulate [STUDY.ini] [--section.key=value ...] --out DIR\n\n"
          << "Simulates one run: trajectory.csv (one row per sample) and summary.json\n"
          << "(metrics, resolved parameters, mass events, solver statistics) in DIR.\n"
          << "Defaults are the paper's Case 1 (MODEL.md section 5); a study file's\n"
          << "values override them and command-line values override the file.\n\n"
          << command << "\n"
          << ModelOptionsDescription() << "\n"
          << "Exit codes: 0 ok, 2 bad input, 3 integrator failure (trajectory.partial.csv kept).\n";
      return kExitOk;
    }
    if (!study.command.count("out")) throw UsageError("--out DIR is required");
    const std::string dir = study.command["out"].as<std::string>();
    study.params.Validate();
    SimResult result;
    const int code = RunAndWrite(study.params, dir, "simulate", err, result);
    if (code != kExitOk) return code;
    const Metrics& m = result.metrics;
    out << "rmse_deg " << Fmt(m.rmse_deg) << "  rmse_rad " << Fmt(m.rmse_rad) << "  effort " << Fmt(m.effort)
        << "  tv_u " << Fmt(m.tv_u) << "  max_abs_u " << Fmt(m.max_abs_u) << "  saturated_fraction "
        << Fmt(m.saturated_fraction) << "  events " << result.events.size() << "\n"
        << "wrote " << dir << "/trajectory.csv and " << dir << "/summary.json\n";
    return kExitOk;
  } catch (const std::invalid_argument& e) {
    err << "tra simulate: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "tra simulate: " << e.what() << "\n";
    return kExitFailure;
  }
}

int Reproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  report::ReproduceOptions options;
  po::options_description command("reproduce options");
  command.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>(&options.out_dir)->default_value(options.out_dir)->value_name("DIR"),
      "report folder (created if needed)")(
      "studies", po::value<std::string>(&options.studies_dir)->default_value(TRA_SOURCE_DIR "/studies")->value_name("DIR"),
      "folder holding case1.ini and case2.ini")(
      "no-figures", po::bool_switch(), "skip the figures (gnuplot is then not needed)")(
      "full-trajectories", po::bool_switch(&options.full_trajectories),
      "also write each run's full trajectory.csv and summary.json under DIR/full/ (git-ignored)")(
      "gnuplot", po::value<std::string>(&options.gnuplot)->default_value(options.gnuplot)->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH")(
      "jobs,j", po::value<int>(&options.jobs)->default_value(0)->value_name("N"),
      "simulations run at a time (0: one per hardware thread); the results do not depend on it");
  try {
    po::variables_map vm;
    try {
      po::store(po::command_line_parser(args).options(command).run(), vm);
      po::notify(vm);
    } catch (const po::error& e) {
      throw UsageError(e.what());
    }
    if (vm.count("help")) {
      out << "usage: tra reproduce [--out DIR] [--studies DIR] [--no-figures] [--full-trajectories]\n\n"
          << "Runs the paper's Case 1 and Case 2 (STUDIES/case1.ini, case2.ini) with the PID and\n"
          << "the AISMC, and the same four runs under each alternative reading of the model;\n"
          << "prints the metrics table and writes the report into DIR: README.md (Table I beside\n"
          << "the paper's, metrics, the differences from the paper and why, robustness of the\n"
          << "conclusions), metrics.csv, robustness.csv, events.csv, data/ (each run's plot data,\n"
          << "decimated to 10 ms, and summary.json) and figures/ (PNG and SVG, drawn by gnuplot).\n"
          << "The same build gives byte-identical Markdown and CSV on every run.\n\n"
          << command << "\n"
          << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input,\n"
          << "3 a simulation failed (nothing is written then).\n";
      return kExitOk;
    }
    options.figures = !vm["no-figures"].as<bool>();
    report::Reproduce(options, out);
    return kExitOk;
  } catch (const std::invalid_argument& e) {
    err << "tra reproduce: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const report::RunFailure& e) {
    err << "tra reproduce: a simulation failed: " << e.what() << "\n";
    return kExitSolver;
  } catch (const report::GnuplotError& e) {
    err << "tra reproduce: " << e.what() << " (or pass --no-figures)\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    err << "tra reproduce: " << e.what() << "\n";
    return kExitFailure;
  }
}

int Run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    (args.empty() ? err : out) << kTopUsage;
    return args.empty() ? kExitUsage : kExitOk;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "simulate") return Simulate(rest, out, err);
  if (args[0] == "reproduce") return Reproduce(rest, out, err);
  if (args[0] == "optimize") return Optimize(rest, out, err);
  if (args[0] == "pareto") return Pareto(rest, out, err);
  if (args[0] == "montecarlo") return Montecarlo(rest, out, err);
  err << "tra: unknown command '" << args[0] << "' (commands: simulate, reproduce, optimize, pareto, montecarlo)\n";
  return kExitUsage;
}

}  // namespace tra::cli
