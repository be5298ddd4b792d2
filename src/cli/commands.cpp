#include "cli/commands.hpp"

#include <cstdlib>
#include <filesystem>
#include <algorithm>
#include <ostream>
#include <sstream>

#include "base/folder_lock.hpp"
#include "base/text.hpp"
#include "cli/help.hpp"
#include "cli/version.hpp"

namespace tra::cli {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"simulate", "one simulation: trajectory.csv and summary.json in --out DIR", Simulate},
      {"reproduce", "the paper's two cases with both controllers, metrics table", Reproduce},
      {"optimize", "gain optimisation with NLopt over scenarios x seeds: result.json, best.ini", Optimize},
      {"pareto", "the RMSE-effort front of the PID and the AISMC, warm-started sweep", Pareto},
      {"montecarlo", "robustness Monte Carlo: runs.csv, summary.json, report (threads, MPI)", Montecarlo},
      {"fit", "fit model parameters to data or metric targets: fit.json, fitted.ini, intervals", Fit},
      {"linearize", "poles, gain/phase/delay margins, Bode and Nyquist about an operating point", Linearize},
      {"worstcase", "worst case of a study's uncertainty set (NLopt): worst_<controller>.ini, history.csv", Worstcase},
  };
  return commands;
}

namespace {
std::string g_studies_fallback;  // SetStudiesFallback
}  // namespace

void SetStudiesFallback(const std::string& dir) { g_studies_fallback = dir; }

std::string StudiesDir() {
  namespace fs = std::filesystem;
  auto holds_studies = [](const fs::path& dir) {
    std::error_code ec;
    return fs::is_regular_file(dir / "case1.ini", ec) && fs::is_regular_file(dir / "case2.ini", ec);
  };
  if (const char* env = std::getenv("TRA_STUDIES_DIR"); env && *env) return env;
  if (holds_studies("studies")) return "studies";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // Installed: PREFIX/bin/tra and PREFIX/share/tra/studies; built: BUILD/src/tra beside the source's studies/.
    for (const fs::path& dir : {exe.parent_path().parent_path() / "share" / "tra" / "studies",
                                exe.parent_path().parent_path().parent_path() / "studies"})
      if (holds_studies(dir)) return dir.lexically_normal().string();
  }
  if (!g_studies_fallback.empty() && holds_studies(g_studies_fallback)) return g_studies_fallback;
  return "studies";
}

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
  return text + "\n'tra COMMAND --help' lists the command's options; 'tra --version' the version.\n";
}

}  // namespace

int Run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (!args.empty() && args[0] == "--version") {
    out << VersionText();
    return kExitOk;
  }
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
      const FolderLockScope locks("tra " + Join(args, " "));
      if (std::find(rest.begin(), rest.end(), "--help") == rest.end() &&
          std::find(rest.begin(), rest.end(), "-h") == rest.end())
        return c.run(rest, out, err);
      // --help: the command's text wrapped to the terminal (80 columns off one), prose and tables alike.
      std::ostringstream help;
      const int code = c.run(rest, help, err);
      out << WrapLines(help.str(), HelpWidth());
      return code;
    } catch (...) {
      return ReportFailure(c.name, err);
    }
  }
  std::vector<std::string> all;
  for (const Command& c : Commands()) all.push_back(c.name);
  const std::vector<std::string> near = Nearest(args[0], all);
  err << "tra: unknown command '" << args[0] << "'"
      << (near.empty() ? std::string() : " (did you mean '" + Join(near, "' or '") + "'?)") << "; commands: " << names
      << "\n";
  return kExitUsage;
}

}  // namespace tra::cli
