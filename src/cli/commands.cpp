#include "cli/commands.hpp"

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "io/options.hpp"
#include "io/output.hpp"
#include "io/study.hpp"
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
    "\n"
    "'tra COMMAND --help' lists the command's options.\n";

std::string Fmt(double v, int precision = 6) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  os << std::setprecision(precision) << v;
  return os.str();
}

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
  po::options_description command("reproduce options");
  command.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->default_value("reports/paper")->value_name("DIR"), "output folder")(
      "studies", po::value<std::string>()->default_value(TRA_SOURCE_DIR "/studies")->value_name("DIR"),
      "folder holding case1.ini and case2.ini");
  try {
    po::variables_map vm;
    try {
      po::store(po::command_line_parser(args).options(command).run(), vm);
      po::notify(vm);
    } catch (const po::error& e) {
      throw UsageError(e.what());
    }
    if (vm.count("help")) {
      out << "usage: tra reproduce [--out DIR] [--studies DIR]\n\n"
          << "Runs the paper's Case 1 and Case 2 with the PID and the AISMC (sampled at\n"
          << "1 kHz with the paper's sensor noise) and prints the metrics table; each\n"
          << "run's trajectory.csv and summary.json go to DIR/caseN_CONTROLLER/.\n\n"
          << command << "\n";
      return kExitOk;
    }
    const std::string dir = vm["out"].as<std::string>();
    const std::string studies = vm["studies"].as<std::string>();
    EnsureWritableDir(dir);
    std::ostringstream table;
    table << "case,controller,rmse_deg,rmse_rad,effort,tv_u,max_abs_u,saturated_fraction,overshoot_pct,"
             "settling_time,events\n";
    out << std::left << std::setw(7) << "case" << std::setw(12) << "controller" << std::right << std::setw(12)
        << "rmse_deg" << std::setw(12) << "rmse_rad" << std::setw(12) << "effort" << std::setw(12) << "tv_u"
        << std::setw(11) << "max|u|" << std::setw(9) << "sat_frac" << std::setw(11) << "overshoot%" << std::setw(10)
        << "settle_s" << "\n";
    for (const char* name : {"case1", "case2"}) {
      const Params base = LoadStudyFile(studies + "/" + name + ".ini");
      for (const char* controller : {"pid", "aismc"}) {
        Params p = base;
        SetOption(p, "controller.type", controller);
        p.Validate();
        SimResult result;
        const std::string run_dir = dir + "/" + name + "_" + controller;
        const int code = RunAndWrite(p, run_dir, "reproduce", err, result);
        if (code != kExitOk) return code;
        const Metrics& m = result.metrics;
        auto opt = [](const std::optional<double>& v) { return v ? FormatDouble(*v) : std::string(); };
        table << name << "," << controller << "," << FormatDouble(m.rmse_deg) << "," << FormatDouble(m.rmse_rad)
              << "," << FormatDouble(m.effort) << "," << FormatDouble(m.tv_u) << "," << FormatDouble(m.max_abs_u)
              << "," << FormatDouble(m.saturated_fraction) << "," << opt(m.overshoot_pct) << ","
              << opt(m.settling_time) << "," << result.events.size() << "\n";
        out << std::left << std::setw(7) << name << std::setw(12) << controller << std::right << std::setw(12)
            << Fmt(m.rmse_deg, 5) << std::setw(12) << Fmt(m.rmse_rad, 5) << std::setw(12) << Fmt(m.effort, 5)
            << std::setw(12) << Fmt(m.tv_u, 5) << std::setw(11) << Fmt(m.max_abs_u, 4) << std::setw(9)
            << Fmt(m.saturated_fraction, 3) << std::setw(11)
            << (m.overshoot_pct ? Fmt(*m.overshoot_pct, 4) : std::string("-")) << std::setw(10)
            << (m.settling_time ? Fmt(*m.settling_time, 4) : std::string("-")) << "\n";
      }
    }
    WriteFileAtomically(dir + "/metrics.csv", table.str());
    out << "wrote " << dir << "/metrics.csv and " << dir << "/case{1,2}_{pid,aismc}/\n";
    return kExitOk;
  } catch (const std::invalid_argument& e) {
    err << "tra reproduce: error: " << e.what() << "\n";
    return kExitUsage;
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
  err << "tra: unknown command '" << args[0] << "' (commands: simulate, reproduce)\n";
  return kExitUsage;
}

}  // namespace tra::cli
