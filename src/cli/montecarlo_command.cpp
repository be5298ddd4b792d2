// `tra montecarlo`: a robustness Monte Carlo study on threads and MPI ranks,
// its replay of one run, its resume after an interruption, and its report.
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "io/options.hpp"
#include "io/output.hpp"
#include "io/study.hpp"
#include "io/text.hpp"
#include "montecarlo/comm.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/replay.hpp"
#include "montecarlo/report.hpp"
#include "report/gnuplot.hpp"
#include "sim/parallel.hpp"

namespace po = boost::program_options;
namespace mc = tra::montecarlo;

namespace tra::cli {
namespace {

const char* kMontecarloUsage =
    "usage: tra montecarlo [STUDY.ini] [--section.key=value ...] [--uncertain.OPTION=DIST ...]\n"
    "                      [--mc.key=value ...] --out DIR\n"
    "       tra montecarlo --resume DIR [--mc.threads=N]\n"
    "       tra montecarlo --replay DIR --run I --out DIR2\n"
    "       tra montecarlo --report DIR\n"
    "       mpirun -np K tra montecarlo ...   (the runs split over K ranks, gathered on rank 0)\n"
    "\n"
    "Runs mc.runs samples of the uncertain inputs, each with every controller of\n"
    "mc.controllers on the same parameters and the same sensor noise (paired), and\n"
    "writes into DIR: runs.csv (one row per run and controller: run, seed, sampled\n"
    "values, status, failed, every metric, message), summary.json (per controller and\n"
    "metric: mean, std, 95 % CI of the mean, p5/p50/p95/p99, min and max with their\n"
    "run; failure probabilities with Wilson 95 % intervals; paired differences with\n"
    "the fraction of samples where the other controller is better; Spearman's rho of\n"
    "every input with every metric; throughput and wall time), envelope.csv (the\n"
    "phi(t) percentile band), study.ini (the resolved study), report.md, report.html\n"
    "and figures/.\n"
    "\n"
    "[uncertain] OPTION = DIST gives any simulate option a distribution:\n"
    "  uniform(a, b)  normal(mu, sigma)  truncnormal(mu, sigma, a, b)\n"
    "  lognormal(mu, sigma) (of ln X)  choice(v1, v2, ...) (also for words)\n"
    "Run i's inputs and noise seed depend on (mc.seed, i) only (lhs: and mc.runs), so\n"
    "the results do not depend on threads, ranks or interruptions. SIGINT or SIGTERM\n"
    "saves the finished runs (runs.partial.csv, checkpoint.json); --resume DIR goes on\n"
    "to exactly the result of an uninterrupted study.\n";

std::string Num(double v, int digits = 4) { return Significant(v, digits); }

// A summary.json number, NaN where it holds null.
double JsonNumber(const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; }

// Takes `--NAME DIR` or `--NAME=DIR` out of args; returns DIR or "".
std::string TakeModeFlag(std::vector<std::string>& args, const std::string& name) {
  std::string value;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string flag = "--" + name;
    if (args[i] == flag) {
      if (i + 1 >= args.size()) throw UsageError(flag + " needs a folder");
      value = args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      --i;
    } else if (args[i].rfind(flag + "=", 0) == 0) {
      value = args[i].substr(flag.size() + 1);
      args.erase(args.begin() + static_cast<long>(i));
      --i;
    } else {
      continue;
    }
    if (value.empty()) throw UsageError(flag + " needs a folder");
  }
  return value;
}

// In --resume/--replay/--report the study is DIR/study.ini as it was: only
// settings that do not change the result may be given.
void RejectStudyChanges(const std::vector<std::string>& args, const std::string& mode) {
  for (const std::string& a : args) {
    if (a.rfind("--", 0) != 0) continue;
    const std::string name = a.substr(2, a.find('=') == std::string::npos ? std::string::npos : a.find('=') - 2);
    const bool model = FindOption(name) != nullptr || name.rfind("uncertain.", 0) == 0;
    const bool mc_key = name.rfind("mc.", 0) == 0 && name != "mc.threads";
    if (model || mc_key)
      throw UsageError("--" + mode + " uses DIR/study.ini as it is: --" + name +
                       " cannot be changed (only --mc.threads and the output switches)");
  }
}

void PrintSummary(const mc::Study& study, const nlohmann::json& summary, std::ostream& out) {
  out << std::left << std::setw(8) << "control" << std::right << std::setw(7) << "ok" << std::setw(8) << "faults"
      << std::setw(8) << "failed" << std::setw(26) << "P(fail) [95% Wilson]" << std::setw(30)
      << "rmse_deg mean [95% CI]" << std::setw(10) << "p95" << std::setw(10) << "max" << "\n";
  for (ControllerType c : study.mc.controllers) {
    const auto& s = summary["controllers"][mc::ControllerName(c)];
    const auto& f = s["failure"];
    const auto& r = s["metrics"]["rmse_deg"];
    const auto g = JsonNumber;
    const std::string p = Num(g(f["probability"]), 3) + " [" + Num(g(f["wilson95"][0]), 3) + ", " +
                          Num(g(f["wilson95"][1]), 3) + "]";
    const std::string m =
        Num(g(r["mean"])) + " [" + Num(g(r["ci95_mean"][0])) + ", " + Num(g(r["ci95_mean"][1])) + "]";
    out << std::left << std::setw(8) << mc::ControllerName(c) << std::right << std::setw(7) << s["ok"].get<std::uint64_t>()
        << std::setw(8) << s["faults"]["count"].get<std::uint64_t>() << std::setw(8)
        << f["failed"].get<std::uint64_t>() << std::setw(26) << p << std::setw(30) << m << std::setw(10)
        << Num(g(r["p95"])) << std::setw(10) << (r["max"].is_null() ? std::string("-") : Num(g(r["max"]["value"])))
        << "\n";
  }
  for (const auto& pair : summary["paired"]) {
    const auto& d = pair["metrics"]["rmse_deg"];
    const auto g = JsonNumber;
    const std::string other = pair["other"];
    out << "paired " << pair["difference"].get<std::string>() << " rmse_deg: mean " << Num(g(d["mean"])) << " ["
        << Num(g(d["ci95_mean"][0])) << ", " << Num(g(d["ci95_mean"][1])) << "], " << other << " better in "
        << Num(100 * g(d["fraction_" + other + "_better"]), 4) << " % of " << d["n"].get<std::uint64_t>()
        << " samples\n";
  }
  if (!summary["most_influential"].is_null())
    out << "most influential input on rmse_deg: " << summary["most_influential"]["input"].get<std::string>()
        << " (Spearman rho " << Num(summary["most_influential"]["rho"].get<double>(), 3) << ", "
        << summary["most_influential"]["controller"].get<std::string>() << ")\n";
}

}  // namespace

int Montecarlo(const std::vector<std::string>& raw_args, std::ostream& out, std::ostream& err) {
  po::options_description command("montecarlo options");
  command.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "study folder (created if needed)")(
      "resume", po::value<std::string>()->value_name("DIR"),
      "continue the interrupted study in DIR (its study.ini); only --mc.threads may change")(
      "replay", po::value<std::string>()->value_name("DIR"),
      "re-simulate run --run of the study in DIR with full trajectories into --out")(
      "run", po::value<std::string>()->value_name("I"), "the run to replay (0-based, as in runs.csv)")(
      "report", po::value<std::string>()->value_name("DIR"), "draw the report of the finished study in DIR again")(
      "no-report", po::bool_switch(), "write no report.md/report.html (statistics only)")(
      "no-figures", po::bool_switch(), "write the report without figures (gnuplot not needed)")(
      "no-progress", po::bool_switch(), "no progress bar (it is drawn only when stderr is a terminal)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  po::options_description study_keys("Study settings (also INI keys of [mc])");
  mc::AddMcOptions(study_keys);
  po::options_description hidden;
  hidden.add_options()("interrupt-after", po::value<std::string>(),
                       "testing: stop as if interrupted once runs 0..N-1 are handed out");
  po::options_description all;
  all.add(command).add(study_keys).add(hidden);

  mc::Comm* comm = nullptr;
  auto say = [&](std::ostream& stream) -> std::ostream& {
    static std::ostringstream sink;
    sink.str("");
    return comm == nullptr || comm->root() ? stream : sink;
  };
  try {
    try {
      comm = &mc::Comm::World();
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());
    }
    std::vector<std::string> args = raw_args;
    const std::string resume_dir = TakeModeFlag(args, "resume");
    const std::string replay_dir = TakeModeFlag(args, "replay");
    const std::string report_dir = TakeModeFlag(args, "report");
    const int modes = !resume_dir.empty() + !replay_dir.empty() + !report_dir.empty();
    if (modes > 1) throw UsageError("--resume, --replay and --report exclude each other");
    const std::string mode_dir = !resume_dir.empty() ? resume_dir : (!replay_dir.empty() ? replay_dir : report_dir);
    const std::string mode = !resume_dir.empty() ? "resume" : (!replay_dir.empty() ? "replay" : "report");
    for (const auto& a : args) {
      if (a == "--help" || a == "-h") {
        say(out) << kMontecarloUsage << "\n" << command << "\n" << study_keys << "\n" << ModelOptionsDescription()
                 << "\nExit codes: 0 ok, 1 I/O or gnuplot failure (or a replay that differs from its row),\n"
                 << "2 bad input, 128+N interrupted by signal N (130 SIGINT, 143 SIGTERM), the finished runs saved.\n";
        return kExitOk;
      }
    }
    if (modes == 1) {
      RejectStudyChanges(args, mode);
      args.insert(args.begin(), mode_dir + "/" + mc::kStudyIni);
      if (!std::filesystem::exists(args.front()))
        throw UsageError("--" + mode + " " + mode_dir + ": no " + mc::kStudyIni + " there (not a study folder)");
    }
    po::variables_map vm;
    mc::Study study = mc::ParseStudy(args, all, vm);
    for (const std::string& w : study.warnings) say(err) << "tra montecarlo: warning: " << w << "\n";
    const bool figures = !vm["no-figures"].as<bool>();
    const bool report = !vm["no-report"].as<bool>();
    mc::ReportOptions report_options;
    report_options.figures = figures;
    report_options.gnuplot = vm["gnuplot"].as<std::string>();

    if (!replay_dir.empty()) {
      if (!vm.count("run")) throw UsageError("--replay needs --run I");
      if (!vm.count("out")) throw UsageError("--replay needs --out DIR2 for the trajectories");
      std::uint64_t run = 0;
      try {
        const long v = ParseLong("--run", vm["run"].as<std::string>());
        if (v < 0) throw std::invalid_argument("--run must be >= 0, is " + std::to_string(v));
        run = static_cast<std::uint64_t>(v);
      } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
      }
      if (!comm->root()) return kExitOk;
      const std::string dir = vm["out"].as<std::string>();
      const mc::ReplayResult r = mc::Replay(study, replay_dir, run, dir);
      out << r.rows;
      for (size_t c = 0; c < r.controller_dirs.size(); ++c)
        out << "wrote " << r.controller_dirs[c] << "/trajectory.csv, summary.json and study.ini (tra simulate "
            << r.controller_dirs[c] << "/study.ini reproduces it)\n";
      if (r.recorded_rows.empty()) {
        out << "run " << run << " has no row in " << (r.recorded_file.empty() ? replay_dir + "/runs.csv" : r.recorded_file)
            << " to compare with\n";
        return kExitOk;
      }
      if (!r.matches) {
        err << "tra montecarlo: the replay of run " << run << " differs from its rows in " << r.recorded_file << ":\n"
            << "recorded:\n" << r.recorded_rows << "replayed:\n" << r.rows;
        return kExitFailure;
      }
      out << "run " << run << ": the replay equals its rows in " << r.recorded_file << "\n";
      return kExitOk;
    }

    if (!report_dir.empty()) {
      if (!comm->root()) return kExitOk;
      mc::WriteReport(study, report_dir, report_options, out);
      return kExitOk;
    }

    mc::EngineOptions options;
    if (!resume_dir.empty()) {
      options.out_dir = resume_dir;
      options.resume = true;
    } else {
      if (!vm.count("out")) throw UsageError("--out DIR is required");
      options.out_dir = vm["out"].as<std::string>();
    }
    if (vm.count("interrupt-after")) {
      const long v = ParseLong("--interrupt-after", vm["interrupt-after"].as<std::string>());
      if (v < 1) throw UsageError("--interrupt-after must be >= 1");
      options.interrupt_after = static_cast<std::uint64_t>(v);
    }
    if (comm->root()) EnsureWritableDir(options.out_dir);
    options.threads = ResolveThreads(study.mc.threads);
    options.progress = comm->root() && !vm["no-progress"].as<bool>() && ::isatty(STDERR_FILENO);
    if (report && figures && comm->root()) report::CheckGnuplot(report_options.gnuplot);  // before the work, not after

    const mc::EngineResult result = mc::RunStudy(study, options, *comm);
    // 128 + N for an interruption by signal N (interrupt-after counts as SIGINT).
    const auto interrupted_code = [&result] { return 128 + (result.signal ? result.signal : SIGINT); };
    if (!comm->root()) return result.interrupted ? interrupted_code() : kExitOk;
    if (result.interrupted) {
      err << "tra montecarlo: interrupted" << (result.signal ? std::string(" by signal ") + std::to_string(result.signal) : std::string())
          << ": runs 0.." << (result.runs_done == 0 ? std::string("(none)") : std::to_string(result.runs_done - 1))
          << " of " << study.mc.runs << " saved in " << options.out_dir << "/" << mc::kRunsPartialCsv;
      if (result.dropped) err << " (" << result.dropped << " finished later runs will be redone)";
      err << "; continue with: tra montecarlo --resume " << options.out_dir << "\n";
      return interrupted_code();
    }
    const nlohmann::json summary =
        nlohmann::json::parse(std::ifstream(options.out_dir + "/" + mc::kSummaryJson));
    const auto& perf = summary["performance"];
    out << "tra montecarlo: " << study.mc.runs << " runs x " << study.mc.controllers.size() << " controllers, "
        << Num(perf["wall_s"].get<double>(), 4) << " s wall (this session " << Num(perf["runs_per_s"].get<double>(), 4)
        << " runs/s, " << Num(perf["simulations_per_s"].get<double>(), 4) << " simulations/s on "
        << perf["threads_per_rank"].get<int>() << " thread(s) x " << perf["ranks"].get<int>() << " rank(s))\n";
    PrintSummary(study, summary, out);
    out << "wrote " << options.out_dir << "/runs.csv, summary.json, envelope.csv, study.ini\n";
    if (report) mc::WriteReport(study, options.out_dir, report_options, out);
    return kExitOk;
  } catch (const std::invalid_argument& e) {
    say(err) << "tra montecarlo: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const report::GnuplotError& e) {
    say(err) << "tra montecarlo: " << e.what() << " (or pass --no-figures)\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    say(err) << "tra montecarlo: " << e.what() << "\n";
    if (comm && comm->distributed()) comm->Abort(kExitFailure);
    return kExitFailure;
  }
}

}  // namespace tra::cli
