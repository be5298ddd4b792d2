#include "cli/commands.hpp"

#include <ostream>

#ifndef TRA_SOURCE_DIR
#define TRA_SOURCE_DIR "."
#endif

namespace tra::cli {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"simulate", "one simulation: trajectory.csv and summary.json in --out DIR", Simulate},
      {"reproduce", "the paper's two cases with both controllers, metrics table", Reproduce},
      {"optimize", "gain optimisation with NLopt over scenarios x seeds: result.json, best.ini", Optimize},
      {"pareto", "the RMSE-effort front of the PID and the AISMC, warm-started sweep", Pareto},
      {"montecarlo", "robustness Monte Carlo: runs.csv, summary.json, report (threads, MPI)", Montecarlo},
      {"fit", "fit model parameters to data or metric targets: fit.json, fitted.ini, intervals", Fit},
  };
  return commands;
}

std::string StudiesDir() { return TRA_SOURCE_DIR "/studies"; }

namespace {

std::string TopUsage() {
  std::string text =
      "usage: tra COMMAND [ARGS...]\n"
      "\n"
      "Roll axis of a tilt-rotor aircraft during landing, disturbed by a mass sliding\n"
      "along the wing, under PID and adaptive integral sliding-mode control.\n"
      "\n"
      "commands:\n";
  for (const Command& c : Commands()) {
    std::string name = c.name;
    name.resize(11, ' ');
    text += "  " + name + c.summary + "\n";
  }
  return text + "\n'tra COMMAND --help' lists the command's options.\n";
}

}  // namespace

int Run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    (args.empty() ? err : out) << TopUsage();
    return args.empty() ? kExitUsage : kExitOk;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  std::string names;
  for (const Command& c : Commands()) {
    names += std::string(names.empty() ? "" : ", ") + c.name;
    if (args[0] != c.name) continue;
    try {
      return c.run(rest, out, err);
    } catch (...) {
      return ReportFailure(c.name, err);
    }
  }
  err << "tra: unknown command '" << args[0] << "' (commands: " << names << ")\n";
  return kExitUsage;
}

}  // namespace tra::cli
