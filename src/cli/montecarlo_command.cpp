// `tra montecarlo`: the command line of a study, its resume, its replay of
// one run and its report, read into one montecarlo::RunCommand call.
#include <iostream>

#include "base/errors.hpp"
#include "base/number.hpp"
#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/help.hpp"
#include "cli/ranks.hpp"
#include "model/options.hpp"
#include "montecarlo/command.hpp"
#include "montecarlo/merge.hpp"

namespace po = boost::program_options;
namespace mc = tra::montecarlo;

namespace tra::cli {
namespace {

using Mode = mc::CommandRequest::Mode;

const char* kMontecarloUsage =
    "usage: tra montecarlo [STUDY.ini] [--section.key=value ...] [--uncertain.OPTION=DIST ...]\n"
    "                      [--mc.key=value ...] --out DIR\n"
    "       tra montecarlo --resume DIR [--mc.threads=N]\n"
    "       tra montecarlo --replay DIR --run I --out DIR2\n"
    "       tra montecarlo --report DIR\n"
    "       tra montecarlo STUDY.ini --mc.shard=K/N ... --out DIR_K   (shard K of N)\n"
    "       tra montecarlo --merge DIR_1 ... DIR_N --out DIR\n"
    "       mpirun -np K tra montecarlo ...   (the runs split over K ranks, gathered on rank 0)\n"
    "\n"
    "Runs mc.runs samples of the uncertain inputs, each with every controller of\n"
    "mc.controllers on the same parameters and the same sensor noise (paired), and\n"
    "writes into DIR: runs.csv (one row per run and controller: run, seed, sampled\n"
    "values, status, failed, lost_control, every metric, message), summary.json (per\n"
    "controller: the probability of losing control, a sustained departure: |phi - phi_d|\n"
    "above mc.loss_band_deg throughout the last mc.loss_window seconds, with its Wilson\n"
    "interval; per metric, over every completed run and over those that kept control:\n"
    "mean, std, 95 % bootstrap interval of the mean, p5/p50/p95/p99, min and max with\n"
    "their run; failure probabilities with Wilson 95 % intervals; paired differences\n"
    "with the fraction of samples where the other controller is better; Spearman's rho\n"
    "of every input with every metric; throughput and wall time), envelope.csv (the\n"
    "phi(t) percentile band), study.ini (the resolved study), report.md, report.html\n"
    "and figures/.\n"
    "\n"
    "[uncertain] OPTION = DIST gives any simulate option a distribution:\n"
    "  uniform(a, b)  normal(mu, sigma)  truncnormal(mu, sigma, a, b)\n"
    "  lognormal(mu, sigma) (of ln X)  choice(v1, v2, ...) (also for words)\n"
    "Run i's inputs and noise seed depend on (mc.seed, i) only (lhs: and mc.runs), so\n"
    "the results do not depend on threads, ranks or interruptions. SIGINT or SIGTERM\n"
    "saves the finished runs (runs.partial.csv, checkpoint.json); --resume DIR goes on\n"
    "to exactly the result of an uninterrupted study.\n"
    "\n"
    "--mc.estimator=subset --mc.subset.requirement=NAME estimates a rare P(rho_NAME < 0)\n"
    "by subset simulation instead, per controller: its c.o.v., runs and levels, and the\n"
    "runs crude Monte Carlo would need (runs.csv: every run with its level; summary.json;\n"
    "report.md). docs/model.md section 12.\n"
    "\n"
    "--mc.shard=K/N runs only the K-th (1-based) of N contiguous ranges of the runs\n"
    "(in a Sobol study, mc.sensitivity=sobol, whole base rows of k + 2 runs) into\n"
    "DIR_K: study.ini, runs.csv of its rows and shard.json (the study hash, the\n"
    "design, K, N, the run range, finished or not); no statistics or report. Each\n"
    "shard is its own process (a Slurm or HTCondor job array) and resumes like any\n"
    "study (--resume DIR_K). --merge DIR_1 ... DIR_N --out DIR joins the N finished\n"
    "shards into the study: runs.csv byte for byte that of one unsharded run,\n"
    "summary.json and the report the same apart from \"performance\" (there the\n"
    "shards' times summed). It refuses, writing nothing, shards of another study or\n"
    "design, unfinished, overlapping or missing shards, a folder that is no shard,\n"
    "and --out equal to a shard folder or holding an interrupted study.\n";

const char* kMontecarloNotes =
    "\nIn a Monte Carlo study sim.method defaults to dopri5 (tra simulate and reproduce: adams):\n"
    "it meets the accuracy contract with a larger margin at a fraction of CVODE's cost per\n"
    "sampled simulation; mc.crosscheck samples are checked against CVODE.\n"
    "\nExit codes: 0 ok, 1 I/O or gnuplot failure (or a replay that differs from its row),\n"
    "2 bad input, 128+N interrupted by signal N (130 SIGINT, 143 SIGTERM), the finished runs saved.\n";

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
      "merge", po::value<std::vector<std::string>>()->multitoken()->value_name("DIR..."),
      "join the finished shards (--mc.shard=K/N) in DIR_1 ... DIR_N into the study in --out DIR")(
      "no-report", po::bool_switch(), "write no report.md/report.html (statistics only)")(
      "no-figures", po::bool_switch(), "write the report without figures (gnuplot not needed)")(
      "no-progress", po::bool_switch(), "no progress on stderr (a bar on a terminal, else a line every 5 s)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH")(
      "interrupt-after", po::value<std::string>(), "testing: stop as if interrupted once runs 0..N-1 are handed out");
  return flags;
}

// A count of a flag: an integer >= `least`.
std::uint64_t CountFlag(const Invocation& inv, const std::string& flag, long least) {
  const long v = AsUsage("", [&] { return ParseLong("--" + flag, inv.Flag(flag)); });
  if (v < least) throw UsageError("--" + flag + " must be >= " + std::to_string(least) + ", is " + std::to_string(v));
  return static_cast<std::uint64_t>(v);
}

// The request of the command line (its study, for --resume/--replay/--report, that of the folder).
mc::CommandRequest Request(Invocation& inv, std::ostream& err) {
  mc::CommandRequest r;
  int modes = 0;
  for (const auto& [flag, mode] : {std::pair{"resume", Mode::kResume}, {"replay", Mode::kReplay}, {"report", Mode::kReport}})
    if (inv.Has(flag)) r.mode = mode, r.dir = inv.Flag(flag), ++modes;
  if (inv.Has("merge")) {
    r.mode = Mode::kMerge, ++modes;
    r.merge = inv.flags["merge"].as<std::vector<std::string>>();
    if (!inv.Has("out")) throw UsageError("--merge needs --out DIR for the merged study");
    mc::ShardStudyFile(r.merge);  // the first folder is a shard's, before its study.ini is read
    r.dir = r.merge.front();
  }
  if (modes > 1) throw UsageError("--resume, --replay, --report and --merge exclude each other");
  if (r.mode != Mode::kStudy) inv.study_file = mc::FolderStudyFile(r, inv.study_file, inv.command_line);
  if (r.mode == Mode::kReplay && !inv.Has("run")) throw UsageError("--replay needs --run I");
  if (r.mode == Mode::kReplay && !inv.Has("out")) throw UsageError("--replay needs --out DIR2 for the trajectories");
  if (r.mode == Mode::kStudy && !inv.Has("out")) throw UsageError("--out DIR is required");
  if (r.mode == Mode::kReplay) r.replay_run = CountFlag(inv, "run", 0), r.replay_out = inv.Flag("out");
  if (r.mode == Mode::kStudy || r.mode == Mode::kMerge) r.dir = inv.Flag("out");
  if (inv.Has("interrupt-after")) r.interrupt_after = CountFlag(inv, "interrupt-after", 1);
  r.report = !inv.Switch("no-report");
  r.figures = !inv.Switch("no-figures");
  r.progress = inv.Switch("no-progress") ? Progress::Mode::kOff : Progress::Auto(err);
  r.progress_stream = &err;
  r.gnuplot = inv.Flag("gnuplot");
  return r;
}

int Body(const std::vector<std::string>& args, parallel::Comm& comm, std::ostream& out, std::ostream& err) {
  const po::options_description flags = Flags();
  mc::StudyInput input;
  Invocation inv = ParseArgs(args, flags, input.groups());
  if (inv.Has("help")) {
    out << kMontecarloUsage << "\n" << Visible("montecarlo options", flags) << "\n" << Describe("Study settings (also INI keys of [mc])", mc::McTable())
        << "\n" << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << kRequirementsHelp
        << "Each requirement adds a column rho_NAME to runs.csv and, per controller, requirements.NAME to\n"
        << "summary.json: P(rho < 0) over every run (a run that did not complete violates it) with its\n"
        << "Wilson interval, quantiles of rho and the curve P(rho < x); the report a section Requirements.\n"
        << "A study with requirements also has kept_control = not always[T,] abs(e_deg) > mc.loss_band_deg\n"
        << "(T = max(0, t_end - mc.loss_window)), the loss-of-control rule as a formula: violated exactly\n"
        << "where lost_control is 1; the name is reserved. mc.fail_if stays a rule on the summary metrics\n"
        << "(rmse, final error: numbers of a whole run, not signal formulas). With mc.sensitivity=sobol\n"
        << "every rho_NAME has Sobol indices like a metric.\n"
        << kMontecarloNotes;
    return kExitOk;
  }
  const mc::CommandRequest request = Request(inv, err);
  inv.Load(input.groups());
  const mc::Study study = mc::MakeStudy(inv, input, /*origin_from_study_file=*/request.mode == Mode::kStudy);
  for (const std::string& w : study.warnings) err << "tra montecarlo: warning: " << w << "\n";
  const mc::CommandResult result = mc::RunCommand(study, request, comm);
  out << result.out;
  err << result.err;
  switch (result.verdict) {
    case mc::CommandResult::Verdict::kDone: return kExitOk;
    case mc::CommandResult::Verdict::kInterrupted: return 128 + result.signal;  // 130 SIGINT, 143 SIGTERM
    default: return kExitFailure;  // a replay that differs, a cross-check beyond the contract
  }
}

}  // namespace

int Montecarlo(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return RunOnRanks("montecarlo", out, err,
                    [&](parallel::Comm& comm, std::ostream& o, std::ostream& e) { return Body(args, comm, o, e); });
}

}  // namespace tra::cli
