// `tra optimize`: gain optimisation with NLopt over a scenario set with
// common random numbers; --evaluate prints J of a gain set.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <iomanip>
#include <ostream>

#include "base/files.hpp"
#include "base/format.hpp"
#include "base/parallel.hpp"
#include "base/number.hpp"
#include "base/progress.hpp"
#include "base/stop_signal.hpp"
#include "base/text.hpp"
#include "cli/commands.hpp"
#include "cli/help.hpp"
#include "cli/ranks.hpp"
#include "cli/command_line.hpp"
#include "io/study.hpp"
#include "model/options.hpp"
#include "optimize/checkpoint.hpp"
#include "optimize/output.hpp"
#include "optimize/run.hpp"
#include "optimize/setup.hpp"
#include "plot/gnuplot.hpp"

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
    "Writes into DIR: result.json (best gains, J, every metric per scenario and seed, the start for\n"
    "comparison, NLopt's stop reason, wall time, evaluations per second), history.csv (every\n"
    "evaluation), best.ini (scenario 1 with the best gains: `tra simulate best.ini` reproduces its\n"
    "first-seed run), best_<name>.ini for every scenario, optimize.ini and scenarios/ (the\n"
    "resolved set-up: `tra optimize DIR/optimize.ini --evaluate DIR/best.ini` prints J bit for bit),\n"
    "convergence.png/.svg and trajectories_<name>.png/.svg (start against optimised).\n"
    "A progress line goes to stderr when it is a terminal. SIGINT or SIGTERM stops after the\n"
    "evaluation in progress and saves every evaluation in DIR/checkpoint.json; the same command\n"
    "with --resume goes on to exactly the result of an uninterrupted run.\n";

po::options_description Flags() {
  po::options_description flags("optimize options");
  flags.add_options()("help,h", "print this help")(
      "out,o", po::value<std::string>()->value_name("DIR"), "output folder (created if needed)")(
      "evaluate", po::value<std::string>()->value_name("STUDY.ini"),
      "do not optimise: evaluate J at the gains of STUDY.ini's [controller] (e.g. DIR/best.ini, with "
      "DIR/optimize.ini as the study) and print it; with --out also write evaluation.json")(
      "resume", po::bool_switch(),
      "continue the optimisation interrupted in --out DIR (its checkpoint.json; the same study and options, only "
      "optimize.threads may change): to the result of an uninterrupted run")(
      "interrupt-after", po::value<std::string>()->value_name("N"),
      "testing: stop as if interrupted once N evaluations are done")(
      "no-figures", po::bool_switch(), "skip the figures (gnuplot is then not needed)")(
      "gnuplot", po::value<std::string>()->default_value("gnuplot")->value_name("PROGRAM"),
      "the gnuplot program, looked up on PATH");
  return flags;
}

// The gains, each flagged when it is at (or within optimize.bound_tol of) a bound.
void PrintGainTable(std::ostream& out, const Problem& problem, const std::vector<double>& start,
                    const std::vector<double>& best, const std::vector<double>& lower,
                    const std::vector<double>& upper, double bound_tol) {
  const std::vector<BoundSide> at = AtBounds(lower, upper, best, bound_tol);
  out << "  " << std::left << std::setw(8) << "gain" << std::setw(14) << "start" << std::setw(22) << "optimised"
      << "bounds\n";
  for (size_t i = 0; i < problem.gains.size(); ++i) {
    const std::string flag = BoundFlagText(at[i], best[i], lower[i], upper[i]);
    out << "  " << std::setw(8) << problem.gains[i]->name << std::setw(14) << Significant(start[i], 8)
        << std::setw(22) << Significant(best[i], 10) << "[" << Significant(lower[i], 6) << ", "
        << Significant(upper[i], 6) << "] " << problem.gains[i]->unit
        << (flag.empty() ? "" : "   <- " + flag + " (within " + Significant(100 * bound_tol, 3) + " % of the range)")
        << "\n";
  }
  out << std::right;
}

void PrintScenarioTable(std::ostream& out, const Problem& problem, const Evaluation& start, const Evaluation& best) {
  const auto s0 = Summarize(problem, start), s1 = Summarize(problem, best);
  out << "  scenario (mean over " << (problem.robust ? std::to_string(problem.draws) + " uncertain samples x " : "")
      << problem.seeds << " seed" << (problem.seeds > 1 ? "s" : "")
      << ")   rmse_deg start -> optimised   effort start -> optimised   tv_u start -> optimised\n";
  for (size_t s = 0; s < s0.size(); ++s)
    out << "  " << std::left << std::setw(10) << problem.scenarios[s].name << std::right << "   "
        << Significant(RadToDeg(s0[s].rmse_rad), 5) << " -> " << Significant(RadToDeg(s1[s].rmse_rad), 5) << "   "
        << Significant(s0[s].effort, 6) << " -> " << Significant(s1[s].effort, 6) << "   "
        << Significant(s0[s].tv_u, 6) << " -> " << Significant(s1[s].tv_u, 6) << "\n";
}

int EvaluateMode(const Study& c, const Invocation& inv, const parallel::Comm& comm, std::ostream& out) {
  const std::string file = inv.Flag("evaluate");
  Params candidate;
  try {
    candidate = LoadStudyFile(file);
  } catch (const UsageError& e) {
    throw UsageError(std::string("--evaluate: ") + e.what());
  }
  std::vector<double> x;
  for (const auto* g : c.problem.gains) x.push_back(GetGain(*g, candidate.controller));
  const int threads = ResolveThreads(static_cast<int>(c.setup.options.threads));
  Objective objective(c.problem, c.spec, SimulationSamples(c.problem, threads), threads);
  const Evaluation start = objective.EvaluateStart();
  Evaluation e = objective.Evaluate(x, /*check_bounds=*/false);
  e.index = 1;
  e.phase = "evaluate";
  out << "tra optimize --evaluate " << file << ": " << ControllerName(c.problem.controller) << ", "
      << c.problem.scenarios.size() << " scenario(s) x " << c.problem.seeds << " seed(s)\n";
  PrintGainTable(out, c.problem, c.problem.start, x, c.problem.lower, c.problem.upper, c.setup.options.bound_tol);
  PrintScenarioTable(out, c.problem, start, e);
  out << "J = " << FormatDouble(e.J) << (e.feasible ? "" : "  (infeasible)") << "  (start: " << FormatDouble(start.J)
      << ")\n";
  if (inv.Has("out") && comm.root()) {
    const std::string dir = inv.Flag("out");
    EnsureWritableDir(dir);
    nlohmann::json j = EvaluationJson(c.problem, c.spec, e);
    j["file"] = file;
    j["start"] = EvaluationJson(c.problem, c.spec, start);
    WriteFileAtomically(dir + "/evaluation.json", j.dump(2) + "\n");
    out << "wrote " << dir << "/evaluation.json\n";
  }
  return kExitOk;
}

void PrintValidation(const ValidationResult& v, std::ostream& out) {
  out << "  held-out check on " << v.samples << " simulations (" << v.seeds_per_scenario
      << " new seeds per scenario): J " << Significant(v.J_start, 5) << " -> " << Significant(v.J_best, 5)
      << " (training " << Significant(v.train_J_start, 5) << " -> " << Significant(v.train_J_best, 5)
      << "); paired change " << Significant(v.mean_difference, 4) << ", 95 % interval [" << Significant(v.ci_low, 4)
      << ", " << Significant(v.ci_high, 4) << "]: "
      << (v.validated ? "validated"
                      : !v.held_out ? "NOT validated (a scenario replays a noise file: the seeds change nothing)"
                      : !v.best_feasible ? "NOT validated (the best gains break a constraint on the held-out set)"
                                         : "NOT validated (the interval does not lie below 0)")
      << "\n";
}

OptimizationOutcome Optimise(const Study& c, std::ostream& err, const DriverHooks& hooks) {
  const int threads = ResolveThreads(static_cast<int>(c.setup.options.threads));
  Progress progress(err, Progress::Auto(err), "tra optimize", 0, "evaluations");
  ProgressFn on_eval;
  if (progress.enabled())
    on_eval = [&progress](const std::vector<Evaluation>& h, long best) {
      progress.Update(h.size(), h.back().phase + ", best J " + Significant(h[static_cast<size_t>(best)].J, 7));
    };
  OptimizationOutcome outcome = RunOptimization(c.problem, c.spec, c.plan, threads, on_eval, {}, hooks);
  if (outcome.interrupted) return outcome;
  const auto t0 = std::chrono::steady_clock::now();
  if (c.setup.options.validate)
    outcome.validation = ValidateOnHeldOut(c.problem, c.spec, outcome.normalizers, outcome.start(),
                                           outcome.best_evaluation(),
                                           ValidationSamples(c.setup.options, c.problem), threads);
  outcome.validation_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return outcome;
}

// What only the writing rank needs of a finished optimisation: the margins of
// the start and the best gains, and the best gains against CVODE.
void CheckResult(const Study& c, OptimizationOutcome& outcome) {
  outcome.start_margins = AllMargins(c.problem, outcome.start().x);
  outcome.best_margins = AllMargins(c.problem, outcome.best_evaluation().x);
  if (NeedsCrosscheck(c.problem, c.setup.options.crosscheck))
    outcome.crosscheck = CrosscheckGains(c.problem, outcome.best_evaluation().x, c.setup.options.crosscheck,
                                         outcome.threads);
}

void PrintOutcome(const Study& c, const OptimizationOutcome& outcome, std::ostream& out) {
  const Evaluation& best = outcome.best_evaluation();
  out << "tra optimize: " << ControllerName(c.problem.controller) << ", " << c.problem.gains.size() << " gains over "
      << c.problem.scenarios.size() << " scenario(s) x "
      << (c.problem.robust ? std::to_string(c.problem.draws) + " uncertain sample(s) x " : "") << c.problem.seeds
      << " seed(s) = " << c.problem.samples()
      << " simulations per evaluation, " << c.plan.main.algorithm
      << (c.plan.polish ? " then " + c.plan.polish_stage.algorithm : std::string()) << "\n";
  for (const auto& s : outcome.stages)
    out << "  " << s.phase << " " << s.algorithm << ": " << s.code_name << " after " << s.evaluations
        << " evaluations (" << s.computed << " simulated) in " << Significant(s.wall_s, 4) << " s\n";
  out << "  " << outcome.history.size() << " evaluations in " << Significant(outcome.wall_s, 4) << " s on "
      << outcome.threads << " thread(s): " << Significant(outcome.computed / outcome.wall_s, 4)
      << " evaluations/s, "
      << Significant(static_cast<double>(outcome.computed * c.problem.samples()) / outcome.wall_s, 4)
      << " simulations/s\n";
  out << "  J: " << FormatDouble(outcome.start().J) << " (start) -> " << FormatDouble(best.J) << " (evaluation "
      << best.index << ", " << best.phase << ")" << (best.feasible ? "" : "  NO FEASIBLE POINT FOUND") << "\n";
  const Chattering chat = ChatteringOf(outcome.start(), best, c.setup.options.chatter_ratio);
  if (chat.warning)
    out << "  WARNING: the optimum chatters: its mean tv_u is " << Significant(chat.tv_ratio, 3)
        << " times the start's (above optimize.chatter_ratio = " << Significant(chat.limit, 3)
        << "); raise optimize.w_tv or set optimize.max_tv_u\n";
  for (const auto& w : outcome.widened)
    out << "  widened (round " << w.round << "): " << w.gain << " " << BoundSideName(w.side) << " bound "
        << Significant(w.from, 6) << " -> " << Significant(w.to, 6) << "\n";
  for (const auto& n : outcome.unwidenable) out << "  not widened: " << n << "\n";
  PrintGainTable(out, c.problem, c.problem.start, best.x, outcome.lower, outcome.upper, c.setup.options.bound_tol);
  PrintScenarioTable(out, c.problem, outcome.start(), best);
  if (!outcome.optima.empty()) {
    out << "  global phase: " << outcome.start_points.size() << " starts reached " << outcome.optima.size()
        << " distinct local optim" << (outcome.optima.size() == 1 ? "um" : "a") << ", J";
    for (size_t k = 0; k < outcome.optima.size() && k < 6; ++k)
      out << (k ? ", " : " ") << Significant(outcome.optima[k].J, 5) << " (" << outcome.optima[k].starts.size()
          << " start" << (outcome.optima[k].starts.size() == 1 ? "" : "s") << ")";
    out << (outcome.optima.size() > 6 ? ", ..." : "") << "\n";
  }
  if (outcome.validation) PrintValidation(*outcome.validation, out);
  if (outcome.crosscheck) out << "  " << CrosscheckText(*outcome.crosscheck) << "\n";
  for (size_t s = 0; s < outcome.best_margins.size(); ++s) {
    auto text = [](const DesignMargins& m) {
      if (!m.linearised) return std::string("no linearisation (") + m.reason + ")";
      if (!m.stable) return std::string("UNSTABLE");
      auto opt = [](const std::optional<double>& v, const char* unit) {
        return v ? Significant(*v, 3) + unit : std::string("none");
      };
      return "GM " + opt(m.gain_margin_db, " dB") + ", PM " + opt(m.phase_margin_deg, " deg") + ", DM " +
             opt(m.delay_margin_s, " s") + ", Ms " + Significant(m.peak_sensitivity, 3);
    };
    out << "  margins " << c.problem.scenarios[s].name << ": " << text(outcome.start_margins[s]) << " (start) -> "
        << text(outcome.best_margins[s]) << "\n";
  }
  long failed = 0;
  for (const auto& e : outcome.history) failed += e.failed > 0;
  if (failed) out << "  " << failed << " evaluation(s) had failed simulations (penalised; see history.csv)\n";
}

int OptimizeBody(const std::vector<std::string>& args, parallel::Comm& comm, std::ostream& out,
                 std::ostream& err) {
  const po::options_description flags = Flags();
  Params params;
  OptimizeOptions options;
  config::TableGroup<Params> model(ModelOptions(), params);
  config::TableGroup<OptimizeOptions> optimize(OptimizeTable(), options);
  Invocation inv = ParseArgs(args, flags, {&model, &optimize});
  if (inv.Has("help")) {
    out << kUsage << "\n" << flags << "\n"
        << Describe("Optimisation options (also INI keys: [optimize] key = value)", OptimizeTable()) << "\n"
        << Describe("Model options (also INI keys: [section] key = value)", ModelOptions()) << "\n"
        << "Exit codes: 0 ok, 1 gnuplot missing or failed, or I/O error, 2 bad input, 3 the start gains fail.\n";
    return kExitOk;
  }
  inv.Load({&model, &optimize});
  const Study study = PrepareStudy(inv, options, params, {StudiesDir() + "/case1.ini", StudiesDir() + "/case2.ini"});
  for (const auto& n : study.notes) err << "tra optimize: note: " << n << "\n";
  CheckRanks(study.setup.options, comm.size());
  if (inv.Has("evaluate")) return EvaluateMode(study, inv, comm, out);
  if (!inv.Has("out")) throw UsageError("--out DIR is required");
  const std::string dir = inv.Flag("out");
  const bool figures = !inv.Switch("no-figures");
  if (comm.root()) {  // the other ranks write nothing
    EnsureWritableDir(dir);
    if (figures) plot::CheckGnuplot(inv.Flag("gnuplot"));
  }

  StopSignals signals;
  const std::string fingerprint = StudyFingerprint(study);
  Answers answers;
  if (inv.Switch("resume")) answers = ReadCheckpoint(dir, fingerprint);
  DriverHooks hooks;
  hooks.answers = &answers;
  hooks.stop = StopRequest(inv, comm);
  OptimizationOutcome outcome = Optimise(study, err, hooks);
  outcome.ranks = comm.size();
  if (!comm.root()) return outcome.interrupted ? 128 + outcome.interrupted : kExitOk;
  if (outcome.interrupted) {
    WriteCheckpoint(dir, fingerprint, outcome.history);
    err << "tra optimize: interrupted by signal " << outcome.interrupted << ": evaluations 0.."
        << outcome.history.size() - 1 << " saved in " << dir << "/" << kCheckpointJson
        << "; continue with the same command and --resume\n";
    return 128 + outcome.interrupted;
  }
  CheckResult(study, outcome);
  std::vector<std::string> written = WriteResultSet(study, outcome, dir);
  std::filesystem::remove(dir + "/" + kCheckpointJson);  // the result, now in place, replaces it
  if (figures) {
    const std::vector<std::string> drawn = DrawOutputFigures(study, outcome, dir, inv.Flag("gnuplot"));
    written.insert(written.end(), drawn.begin(), drawn.end());
  }
  PrintOutcome(study, outcome, out);
  out << "wrote into " << dir << ": " << Join(written) << "\nJ again: tra optimize " << dir
      << "/optimize.ini --evaluate " << dir << "/best.ini\n";
  if (!outcome.best_evaluation().feasible)
    err << "tra optimize: warning: no evaluated point met every constraint; best.ini holds the least violating one\n";
  if (outcome.crosscheck && !outcome.crosscheck->passed()) {
    err << "tra optimize: the cross-check with CVODE differs beyond the accuracy contract (result.json: crosscheck); "
           "run again with --sim.method=adams\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

int Optimize(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return RunOnRanks("optimize", out, err, [&](parallel::Comm& comm, std::ostream& o, std::ostream& e) {
    return OptimizeBody(args, comm, o, e);
  });
}

}  // namespace tra::cli
