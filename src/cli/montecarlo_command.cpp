// `tra montecarlo`: a robustness Monte Carlo study on threads and MPI ranks,
// its replay of one run, its resume after an interruption, and its report.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/progress.hpp"
#include "base/text.hpp"
#include "cli/commands.hpp"
#include "cli/help.hpp"
#include "cli/ranks.hpp"
#include "cli/command_line.hpp"
#include "io/output.hpp"
#include "model/options.hpp"
#include "parallel/comm.hpp"
#include "montecarlo/crosscheck.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/replay.hpp"
#include "montecarlo/report.hpp"
#include "plot/gnuplot.hpp"
#include "base/parallel.hpp"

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
    "values, status, failed, lost_control, every metric, message), summary.json (per\n"
    "controller: the probability of losing control (max |phi - phi_d| above\n"
    "mc.lost_control_deg) with its Wilson interval; per metric, over every completed run\n"
    "and over those that kept control: mean, std, 95 % bootstrap interval of the mean,\n"
    "p5/p50/p95/p99, min and max with their run; failure probabilities with Wilson 95 %\n"
    "intervals; paired differences with\n"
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

// A summary.json number, NaN where it holds null.
double JsonNumber(const nlohmann::ordered_json& v) { return v.is_number() ? v.get<double>() : NAN; }

void PrintSummary(const mc::Study& study, const nlohmann::ordered_json& summary, std::ostream& out) {
  out << std::left << std::setw(8) << "control" << std::right << std::setw(7) << "ok" << std::setw(8) << "faults"
      << std::setw(8) << "failed" << std::setw(26) << "P(fail) [95% Wilson]" << std::setw(30)
      << "rmse_deg mean [95% CI]" << std::setw(10) << "p95" << std::setw(10) << "max" << "\n";
  for (ControllerType c : study.mc.controllers) {
    const auto& s = summary["controllers"][ControllerName(c)];
    const auto& f = s["failure"];
    const auto& r = s["metrics"]["rmse_deg"];
    const auto g = JsonNumber;
    const std::string p = Significant(g(f["probability"]), 3) + " [" + Significant(g(f["wilson95"][0]), 3) + ", " +
                          Significant(g(f["wilson95"][1]), 3) + "]";
    const std::string m =
        Significant(g(r["mean"]), 4) + " [" + Significant(g(r["ci95_mean"][0]), 4) + ", " +
        Significant(g(r["ci95_mean"][1]), 4) + "]";
    out << std::left << std::setw(8) << ControllerName(c) << std::right << std::setw(7) << s["ok"].get<std::uint64_t>()
        << std::setw(8) << s["faults"]["count"].get<std::uint64_t>() << std::setw(8)
        << f["failed"].get<std::uint64_t>() << std::setw(26) << p << std::setw(30) << m << std::setw(10)
        << Significant(g(r["p95"]), 4) << std::setw(10)
        << (r["max"].is_null() ? std::string("-") : Significant(g(r["max"]["value"]), 4))
        << "\n";
  }
  for (ControllerType c : study.mc.controllers) {
    const auto& l = summary["controllers"][ControllerName(c)]["lost_control"];
    out << "lost control " << ControllerName(c) << ": " << l["count"].get<std::uint64_t>() << " of "
        << l["of_completed"].get<std::uint64_t>() << " completed runs, P "
        << Significant(JsonNumber(l["probability"]), 3) << " [" << Significant(JsonNumber(l["wilson95"][0]), 3)
        << ", " << Significant(JsonNumber(l["wilson95"][1]), 3) << "]\n";
  }
  for (const auto& pair : summary["paired"]) {
    const auto& d = pair["metrics"]["rmse_deg"];
    const auto g = JsonNumber;
    const std::string other = pair["other"];
    out << "paired " << pair["difference"].get<std::string>() << " rmse_deg: mean " << Significant(g(d["mean"]), 4)
        << " [" << Significant(g(d["ci95_mean"][0]), 4) << ", " << Significant(g(d["ci95_mean"][1]), 4) << "], "
        << other << " better in "
        << Significant(100 * g(d["fraction_" + other + "_better"]), 4) << " % of " << d["n"].get<std::uint64_t>()
        << " samples\n";
  }
  if (!summary["most_influential"].is_null())
    out << "most influential input on rmse_deg: " << summary["most_influential"]["input"].get<std::string>()
        << " (Spearman rho " << Significant(summary["most_influential"]["rho"].get<double>(), 3) << ", "
        << summary["most_influential"]["controller"].get<std::string>() << ")\n";
}

po::options_description Flags() {
  po::options_description flags("montecarlo options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "study folder (created if needed)")(
      "resume", po::value<std::string>()->value_name("DIR"),
      "continue the interrupted study in DIR (its study.ini); only --mc.threads may change")(
      "replay", po::value<std::string>()->value_name("DIR"),
      "re-simulate run --run of the study in DIR with full trajectories into --out")(
      "run", po::value<std::string>()->value_name("I"), "the run to replay (0-based, as in runs.csv)")(
      "report", po::value<std::string>()->value_name("DIR"), "draw the report of the finished study in DIR again")(
      "no-report", po::bool_switch(), "write no report.md/report.html (statistics only)")(
      "no-figures", po::bool_switch(), "write the report without figures (gnuplot not needed)")(
      "no-progress", po::bool_switch(), "no progress on stderr (a bar on a terminal, else a line every 5 s)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH")(
      "interrupt-after", po::value<std::string>(), "testing: stop as if interrupted once runs 0..N-1 are handed out");
  return flags;
}

// --resume, --replay or --report DIR (at most one), or "" for a new study.
std::string ModeOf(const Invocation& inv, std::string& dir) {
  std::string mode;
  for (const char* m : {"resume", "replay", "report"}) {
    if (!inv.Has(m)) continue;
    if (!mode.empty()) throw UsageError("--resume, --replay and --report exclude each other");
    mode = m;
    dir = inv.Flag(m);
    if (dir.empty()) throw UsageError("--" + mode + " needs a folder");
  }
  return mode;
}

// In --resume/--replay/--report the study is DIR/study.ini as it was: only
// settings that do not change the result may be given.
void UseFolderStudy(Invocation& inv, const std::string& mode, const std::string& dir) {
  if (!inv.study_file.empty())
    throw UsageError("--" + mode + " uses " + dir + "/" + mc::kStudyIni + ": no study file may be given");
  for (const config::Setting& s : inv.command_line)
    if (s.key != "mc.threads" && s.key != "mc.checkpoint_runs" && s.key != "mc.checkpoint_s")
      throw UsageError("--" + mode + " uses DIR/study.ini as it is: --" + s.key +
                       " cannot be changed (only --mc.threads, --mc.checkpoint_runs, --mc.checkpoint_s and the "
                       "output switches)");
  inv.study_file = dir + "/" + mc::kStudyIni;
  if (!std::filesystem::exists(inv.study_file))
    throw UsageError("--" + mode + " " + dir + ": no " + mc::kStudyIni + " there (not a study folder)");
}

int ReplayMode(const mc::Study& study, const Invocation& inv, const std::string& replay_dir,
               std::ostream& out, std::ostream& err) {
  if (!inv.Has("run")) throw UsageError("--replay needs --run I");
  if (!inv.Has("out")) throw UsageError("--replay needs --out DIR2 for the trajectories");
  const long v = AsUsage("", [&] { return ParseLong("--run", inv.Flag("run")); });
  if (v < 0) throw UsageError("--run must be >= 0, is " + std::to_string(v));
  const auto run = static_cast<std::uint64_t>(v);
  const mc::ReplayResult r = mc::Replay(study, replay_dir, run, inv.Flag("out"));
  out << r.rows;
  for (const auto& dir : r.controller_dirs)
    out << "wrote " << dir << "/trajectory.csv, summary.json and study.ini (tra simulate " << dir
        << "/study.ini reproduces it)\n";
  if (r.recorded_rows.empty()) {
    out << "run " << run << " has no row in "
        << (r.recorded_file.empty() ? replay_dir + "/runs.csv" : r.recorded_file) << " to compare with\n";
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

void PrintInterruption(const mc::Study& study, const mc::EngineResult& result, const std::string& dir,
                       std::ostream& err) {
  err << "tra montecarlo: interrupted"
      << (result.signal ? std::string(" by signal ") + std::to_string(result.signal) : std::string()) << ": runs 0.."
      << (result.runs_done == 0 ? std::string("(none)") : std::to_string(result.runs_done - 1)) << " of "
      << study.mc.runs << " saved in " << dir << "/" << mc::kRunsPartialCsv;
  if (result.dropped) err << " (" << result.dropped << " finished later runs will be redone)";
  err << "; continue with: tra montecarlo --resume " << dir << "\n";
}

// mc.crosscheck samples of a study not integrated by CVODE, simulated again
// with CVODE; the result goes into summary.json. Returns false when the two
// differ beyond the contract.
bool CrosscheckStudy(const mc::Study& study, const nlohmann::ordered_json& summary, const mc::EngineOptions& options,
                     std::ostream& out) {
  const Method method = study.base.sim.method;
  if (study.mc.crosscheck == 0 || method == Method::kAdams || method == Method::kBdf) return true;
  const mc::CrosscheckResult check = mc::Crosscheck(study, options.threads);
  nlohmann::ordered_json with = summary;
  with["crosscheck"] = mc::CrosscheckJson(check);
  WriteFileAtomically(options.out_dir + "/" + mc::kSummaryJson, with.dump(2) + "\n");
  out << mc::CrosscheckText(check) << "\n";
  return check.passed();
}

int StudyMode(const mc::Study& study, const Invocation& inv, const std::string& resume_dir, parallel::Comm& comm,
              std::ostream& out, std::ostream& err) {
  mc::EngineOptions options;
  options.resume = !resume_dir.empty();
  if (!options.resume && !inv.Has("out")) throw UsageError("--out DIR is required");
  options.out_dir = options.resume ? resume_dir : inv.Flag("out");
  if (inv.Has("interrupt-after")) {
    const long v = AsUsage("", [&] { return ParseLong("--interrupt-after", inv.Flag("interrupt-after")); });
    if (v < 1) throw UsageError("--interrupt-after must be >= 1");
    options.interrupt_after = static_cast<std::uint64_t>(v);
  }
  if (comm.root()) EnsureWritableDir(options.out_dir);
  options.threads = ResolveThreads(study.mc.threads);
  options.progress = inv.Switch("no-progress") ? Progress::Mode::kOff : Progress::Auto(err);
  options.progress_stream = &err;
  bool report = !inv.Switch("no-report"), figures = !inv.Switch("no-figures");
  if (options.resume && comm.root()) {  // as the study was started, unless switched off now
    const nlohmann::json cp = mc::ReadCheckpoint(options.out_dir);
    report = report && cp.value("report", true);
    figures = figures && cp.value("figures", true);
  }
  options.report = report;
  options.figures = figures;
  if (report && figures && comm.root()) plot::CheckGnuplot(inv.Flag("gnuplot"));  // before the work, not after

  const mc::EngineResult result = mc::RunStudy(study, options, comm);
  // 128 + N for an interruption by signal N (interrupt-after counts as SIGINT).
  const int interrupted_code = 128 + (result.signal ? result.signal : SIGINT);
  if (!comm.root()) return result.interrupted ? interrupted_code : kExitOk;
  if (result.interrupted) {
    PrintInterruption(study, result, options.out_dir, err);
    return interrupted_code;
  }
  const auto& perf = result.summary["performance"];
  out << "tra montecarlo: " << study.mc.runs << " runs x " << study.mc.controllers.size() << " controllers, "
      << Significant(perf["wall_s"].get<double>(), 4) << " s wall (this session "
      << Significant(perf["runs_per_s"].get<double>(), 4) << " runs/s, "
      << Significant(perf["simulations_per_s"].get<double>(), 4) << " simulations/s on "
      << perf["threads_per_rank"].get<int>() << " thread(s) x " << perf["ranks"].get<int>() << " rank(s))\n";
  PrintSummary(study, result.summary, out);
  const bool checked = CrosscheckStudy(study, result.summary, options, out);
  out << "wrote " << options.out_dir << "/runs.csv, summary.json, envelope.csv, study.ini\n";
  if (report) mc::WriteReport(study, options.out_dir, {figures, inv.Flag("gnuplot")}, out);
  if (!checked) {
    err << "tra montecarlo: the cross-check with CVODE differs beyond the accuracy contract (summary.json: "
           "crosscheck)\n";
    return kExitFailure;
  }
  return kExitOk;
}

int Body(const std::vector<std::string>& args, parallel::Comm& comm, std::ostream& out, std::ostream& err) {
  const po::options_description flags = Flags();
  mc::StudyInput input;
  Invocation inv = ParseArgs(args, flags, input.groups());
  if (inv.Has("help")) {
    out << kMontecarloUsage << "\n" << flags << "\n"
        << Describe("Study settings (also INI keys of [mc])", mc::McTable()) << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions())
        << "\nIn a Monte Carlo study sim.method defaults to dopri5 (tra simulate and reproduce: adams):\n"
        << "it meets the accuracy contract with a larger margin at a fraction of CVODE's cost per\n"
        << "sampled simulation; mc.crosscheck samples are checked against CVODE.\n"
        << "\nExit codes: 0 ok, 1 I/O or gnuplot failure (or a replay that differs from its row),\n"
        << "2 bad input, 128+N interrupted by signal N (130 SIGINT, 143 SIGTERM), the finished runs saved.\n";
    return kExitOk;
  }
  std::string mode_dir;
  const std::string mode = ModeOf(inv, mode_dir);
  if (!mode.empty()) UseFolderStudy(inv, mode, mode_dir);
  inv.Load(input.groups());
  const mc::Study study = mc::MakeStudy(inv, input, /*origin_from_study_file=*/mode.empty());
  for (const std::string& w : study.warnings) err << "tra montecarlo: warning: " << w << "\n";
  if (mode == "replay") return comm.root() ? ReplayMode(study, inv, mode_dir, out, err) : kExitOk;
  if (mode == "report") {
    if (comm.root())
      mc::WriteReport(study, mode_dir, {!inv.Switch("no-figures"), inv.Flag("gnuplot")}, out);
    return kExitOk;
  }
  return StudyMode(study, inv, mode == "resume" ? mode_dir : "", comm, out, err);
}

}  // namespace

int Montecarlo(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return RunOnRanks("montecarlo", out, err,
                    [&](parallel::Comm& comm, std::ostream& o, std::ostream& e) { return Body(args, comm, o, e); });
}

}  // namespace tra::cli
