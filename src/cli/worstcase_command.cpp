// `tra worstcase`: the largest value of a metric over the box of a Monte Carlo
// study's uncertainty set, found by a design, DIRECT-L, BOBYQA polishes and a
// space-filling check, compared with the worst Monte Carlo sample.
#include <iostream>

#include "base/progress.hpp"
#include "cli/commands.hpp"
#include "cli/command_line.hpp"
#include "cli/help.hpp"
#include "model/options.hpp"
#include "montecarlo/study.hpp"
#include "worstcase/command.hpp"

namespace po = boost::program_options;
namespace mc = tra::montecarlo;
namespace wc = tra::worstcase;

namespace tra::cli {
namespace {

const char* kWorstcaseUsage =
    "usage: tra worstcase STUDY.ini [--worstcase.key=value ...] [--section.key=value ...]\n"
    "                     [--uncertain.OPTION=DIST ...] [--compare DIR|runs.csv] [--no-progress] --out DIR\n"
    "\n"
    "Searches the box of a Monte Carlo study's [uncertain] inputs for the largest value of\n"
    "worstcase.metric, for every controller of mc.controllers: uniform and truncnormal inputs\n"
    "over their support, normal and lognormal ones within worstcase.sigma_bound sigma (choice\n"
    "inputs are refused). The search, per controller: a design (the box's centre, every vertex\n"
    "when 2^d <= worstcase.max_vertices, worstcase.design_points digitally shifted Sobol\n"
    "points), NLopt's GN_DIRECT_L (worstcase.global_evals), worstcase.polishes LN_BOBYQA\n"
    "polishes (worstcase.local_evals each) from the best points at least\n"
    "worstcase.distinct_distance apart, whose end points are clustered into distinct local\n"
    "maxima, then a check: worstcase.check_points Latin hypercube points drawn independently;\n"
    "if one is worse than the case found, a polish from it. The result is the largest value\n"
    "found, with that evidence (a search cannot prove a maximum). Every evaluation uses the\n"
    "study's sensor.seed (common random numbers), so the metric is a deterministic function\n"
    "of the inputs; worstcase.threads simulations run at a time and the result does not\n"
    "depend on their number. The case is compared with the worst sample of --compare (a\n"
    "study folder of the same study, or its runs.csv) or, without it, of worstcase.samples\n"
    "samples run here. A box in which no evaluation of the design completes is refused\n"
    "(exit 2) naming the inputs and their ranges. Ctrl-C (SIGINT) or SIGTERM stops the\n"
    "search and writes nothing (exit 128 + the signal: 130, 143).\n"
    "\n"
    "Falsification: --worstcase.requirement=NAME (a requirement of the study's [requirements])\n"
    "searches for the least robustness rho of that requirement instead of the largest metric;\n"
    "each evaluation's rho comes from the same run as its metrics, a run that does not complete\n"
    "counts as rho = -inf (a violation), and rho < 0 is a violation. The headline says what was\n"
    "shown: \"least rho found in N evaluations: R (violated)\" or \"no violation found in N\n"
    "evaluations\" with what the space-filling check covered, never that no violation exists.\n"
    "worstcase.stop_at_violation = true stops at the first evaluation with rho < 0 (in the\n"
    "order of the history, whatever worstcase.threads is). worst_<controller>.ini holds the\n"
    "study's requirements: tra simulate replays the case and prints the same rho.\n"
    "\n"
    "Writes into DIR, as one set (an earlier result stays whole until the new one is complete):\n"
    "worst_<controller>.ini (the study at the inputs found: `tra simulate DIR/worst_pid.ini\n"
    "--out X` replays it), history.csv (every evaluation with its phase), report.md and\n"
    "summary.json (per controller: the value, the inputs, the evidence and a headline).\n";

po::options_description Flags() {
  po::options_description flags("worstcase options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "compare", po::value<std::string>()->value_name("DIR"),
      "a study folder (or runs.csv) of the same study whose worst sample is compared")(
      "no-progress", po::bool_switch(), "no progress on stderr (a line redrawn on a terminal, else a line every 5 s)");
  return flags;
}

int Body(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const po::options_description flags = Flags();
  mc::StudyInput input;
  wc::WorstcaseOptions options;
  config::TableGroup<wc::WorstcaseOptions> group(wc::WorstcaseTable(), options);
  std::vector<config::Group*> groups = input.groups();
  groups.push_back(&group);
  Invocation inv = ParseArgs(args, flags, groups);
  if (inv.Has("help")) {
    out << kWorstcaseUsage << "\n" << Visible("worstcase options", flags) << "\n"
        << Describe("Search settings (also INI keys of [worstcase])", wc::WorstcaseTable()) << "\n"
        << "The study's [mc] and [uncertain] sections and model options are those of tra montecarlo --help.\n";
    return kExitOk;
  }
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  inv.Load(groups);
  const mc::Study study = mc::MakeStudy(inv, input);
  if (study.mc.shards)
    throw UsageError("mc.shard: tra worstcase is one search and has no shards (mc.shard is for tra montecarlo)");
  inv.Check([&] { options.Validate(); });
  const wc::WorstcaseRun run =
      wc::RunWorstcase(study, options, inv.Has("compare") ? inv.Flag("compare") : std::string(),
                       inv.Switch("no-progress") ? Progress::Mode::kOff : Progress::Auto(err), err, inv.Flag("out"));
  if (run.interrupted) {
    err << "tra worstcase: interrupted by signal " << run.interrupted << ": nothing written into " << inv.Flag("out")
        << "\n";
    return 128 + run.interrupted;
  }
  err << run.Warnings();
  out << run.FullReport();
  return kExitOk;
}

}  // namespace

int Worstcase(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return Body(args, out, err);
}

}  // namespace tra::cli
