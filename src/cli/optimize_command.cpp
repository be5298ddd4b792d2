// `tra optimize`: gain optimisation with NLopt over a scenario set with
// common random numbers; --evaluate prints J of a gain set.
#include <ostream>

#include "base/stop_signal.hpp"
#include "cli/command_line.hpp"
#include "cli/commands.hpp"
#include "cli/help.hpp"
#include "cli/optimiser_run.hpp"
#include "cli/ranks.hpp"
#include "model/options.hpp"
#include "optimize/commands.hpp"
#include "io/study_requirements.hpp"

namespace po = boost::program_options;

namespace tra::cli {
namespace {

using namespace tra::optimize;

const char* kUsage =
    "usage: tra optimize [STUDY.ini] [--optimize.key=value ...] [--section.key=value ...] --out DIR\n"
    "       tra optimize [STUDY.ini] [--optimize.key=value ...] --evaluate GAINS.ini [--out DIR]\n"
    "\n"
    "Tunes the gains of one controller with NLopt. Every candidate is simulated on the same\n"
    "scenarios x seeds (common random numbers), so J is a deterministic function of the gains:\n"
    "\n"
    "  J = statistic over the samples of  w_rmse RMSE/RMSE0 + w_effort E/E0 + w_tv TV/TV0\n"
    "\n"
    "each term divided by the start gains' mean value (optimize.normalize), so the weights are\n"
    "dimensionless and J(start) = w_rmse + w_effort + w_tv with statistic = mean. A sample whose\n"
    "simulation fails costs optimize.penalty and is recorded with its status.\n"
    "\n"
    "The start is the study's [controller] (default: the paper's gains); the study's other sections\n"
    "are not used: each scenario file (optimize.scenarios, default studies/case1.ini and case2.ini)\n"
    "gives its plant, reference, sensor and integrator, then the command-line model options\n"
    "(--sim.t_end=2, ...) apply to every scenario, and the tuned controller replaces its [controller].\n"
    "Constraints (max overshoot, saturated fraction, |u|, mean effort) go to NLopt as inequality\n"
    "constraints; algorithms that cannot take them are refused. A global algorithm (GN_*, G_MLSL*)\n"
    "is followed by a local polish (optimize.polish).\n"
    "\n"
    "Requirement constraints (NAME: a requirement of the study's [requirements]; each sample's rho comes from\n"
    "the run that gives its J terms): optimize.max_violation.NAME = P (P in [0, 1]) lets at most the fraction\n"
    "P of the samples violate NAME (rho < 0, or the run did not complete; to NLopt: fraction - P <= 0), and\n"
    "optimize.min_robustness.NAME = r asks rho >= r of every sample (a run that did not complete breaks it).\n"
    "The fraction is a step function of the gains and rho is not differentiated: both need a derivative-free\n"
    "algorithm that takes constraints (LN_COBYLA); a gradient algorithm (LD_SLSQP, LD_MMA, LD_CCSAQ) is refused.\n"
    "result.json (requirement_constraints) and the terminal state each at the best gains on the training and\n"
    "the held-out samples (met on the training samples need not mean met on others); a best point that\n"
    "breaks one is reported infeasible.\n"
    "\n"
    "Writes into DIR: result.json (best gains, J, every metric per scenario and seed, the start for\n"
    "comparison, NLopt's stop reason, wall time, evaluations per second), history.csv (every\n"
    "evaluation), best.ini (scenario 1 with the best gains: `tra simulate best.ini` reproduces its\n"
    "first-seed run), best_<name>.ini for every scenario, optimize.ini and scenarios/ (the\n"
    "resolved set-up: `tra optimize DIR/optimize.ini --evaluate DIR/best.ini` prints J bit for bit),\n"
    "convergence.png/.svg and trajectories_<name>.png/.svg (start against optimised).\n";

po::options_description Flags() {
  po::options_description flags("optimize options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "evaluate", po::value<std::string>()->value_name("STUDY.ini"),
      "do not optimise: evaluate J at the gains of STUDY.ini's [controller] (e.g. DIR/best.ini, with "
      "DIR/optimize.ini as the study) and print it; with --out also write evaluation.json")(
      "check-gradient", po::bool_switch(),
      "do not optimise: print the exact gradient of J and of each constraint at the study's gains beside central differences "
      "(exit 1 when one disagrees by more than 1e-5 of its largest component, or J has no exact gradient)")(
      "resume", po::bool_switch(),
      "continue the optimisation interrupted in --out DIR (its checkpoint.json; the same study and options, only "
      "optimize.threads may change): to the result of an uninterrupted run")(
      "discard-checkpoint", po::bool_switch(),
      "remove the checkpoint.json of an interrupted optimisation in --out DIR and start afresh (without it, or "
      "--resume, a run into a folder with a checkpoint is refused)")(
      "interrupt-after", po::value<std::string>()->value_name("N"),
      "testing: stop as if interrupted once N evaluations are done")(
      "no-figures", po::bool_switch(), "skip the figures (gnuplot is then not needed)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  return flags;
}

int OptimizeBody(const std::vector<std::string>& args, parallel::Comm& comm, std::ostream& out,
                 std::ostream& err) {
  const po::options_description flags = Flags();
  Params params;
  OptimizeOptions options;
  config::TableGroup<Params> model(ModelOptions(), params);
  config::TableGroup<OptimizeOptions> optimize(OptimizeTable(), options);
  // A study's [requirements]: J does not use them; optimize.max_violation.NAME and min_robustness.NAME
  // constrain the design by them.
  requirements::RequirementsGroup requirements_section;
  RequirementLimitsGroup limits(options);
  Invocation inv = ParseArgs(args, flags, {&model, &optimize, &limits, &requirements_section});
  if (inv.Has("help")) {
    out << kUsage << RunHelp() << "\n" << Visible("optimize options", flags) << "\n"
        << Describe("Optimisation options (also INI keys: [optimize] key = value)", OptimizeTable()) << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input, 3 the start gains fail.\n";
    return kExitOk;
  }
  inv.Load({&model, &optimize, &limits, &requirements_section});
  const Study study = PrepareStudy(inv, options, params, {StudiesDir() + "/case1.ini", StudiesDir() + "/case2.ini"},
                                   requirements_section.requirements());
  for (const auto& n : study.notes) err << "tra optimize: note: " << n << "\n";
  CheckRanks(study.setup.options, comm.size());
  if (inv.Switch("check-gradient")) {
    const GradientCheck g = CheckGradientCommand(study);
    if (comm.root()) out << g.FullReport();
    return g.agree ? kExitOk : kExitFailure;
  }
  if (inv.Has("evaluate")) {
    out << EvaluateGainsCommand(study, inv.Flag("evaluate"), inv.Has("out") ? inv.Flag("out") : "", comm.root())
               .FullReport();
    return kExitOk;
  }
  const CommandRun run = OptimiserRun(inv, comm, err);
  StopSignals signals;
  return ExitOf(RunOptimizeCommand(study, run), comm, out, err);
}

}  // namespace

int Optimize(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return RunOnRanks("optimize", out, err, [&](parallel::Comm& comm, std::ostream& o, std::ostream& e) {
    return OptimizeBody(args, comm, o, e);
  });
}

}  // namespace tra::cli
