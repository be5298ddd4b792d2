#include "optimize/commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "base/progress.hpp"
#include "base/text.hpp"
#include "io/study.hpp"
#include "optimize/checkpoint.hpp"
#include "optimize/figures.hpp"
#include "optimize/heldout.hpp"
#include "optimize/output.hpp"
#include "plot/gnuplot.hpp"

namespace tra::optimize {
namespace {

// The gains, each flagged when it is at (or within optimize.bound_tol of) a bound.
void GainTable(std::ostream& out, const Problem& problem, const std::vector<double>& start,
               const std::vector<double>& best, const std::vector<double>& lower, const std::vector<double>& upper,
               double bound_tol) {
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

void ScenarioTable(std::ostream& out, const Problem& problem, const Evaluation& start, const Evaluation& best) {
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

void ValidationLine(const ValidationResult& v, std::ostream& out) {
  out << "  held-out check on " << v.samples << " simulations (" << v.seeds_per_scenario
      << (v.seeds_per_scenario == 1 ? " new seed" : " new seeds") << " per scenario): J " << Significant(v.J_start, 5) << " -> " << Significant(v.J_best, 5)
      << " (training " << Significant(v.train_J_start, 5) << " -> " << Significant(v.train_J_best, 5)
      << "); paired change " << Significant(v.mean_difference, 4) << ", 95 % interval [" << Significant(v.ci_low, 4)
      << ", " << Significant(v.ci_high, 4) << "]: "
      << (v.validated ? "validated"
                      : !v.held_out ? "NOT validated (a scenario replays a noise file: the seeds change nothing)"
                      : !v.best_feasible ? "NOT validated (the best gains break a constraint on the held-out set)"
                                         : "NOT validated (the interval does not lie below 0)")
      << "\n";
}

// The search, then (unless interrupted) the held-out check; `checkpoint`
// is offered the history after every evaluation of the search.
OptimizationOutcome Optimise(const Study& c, std::ostream& err, const DriverHooks& hooks,
                             CommandCheckpoint& checkpoint) {
  const int threads = ResolveThreads(static_cast<int>(c.setup.options.threads));
  Progress progress(err, Progress::Auto(err), "tra optimize", 0, "evaluations");
  const ProgressFn on_eval = [&progress, &checkpoint](const std::vector<Evaluation>& h, long best) {
    if (progress.enabled())
      progress.Update(h.size(), h.back().phase + ", best J " + Significant(h[static_cast<size_t>(best)].J, 7));
    checkpoint.Periodic({{"optimize", &h}});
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

// The stream of the progress line: the run's, or one that shows none.
std::ostream& ProgressStream(const CommandRun& run, std::ostringstream& sink) {
  return run.progress ? *run.progress : sink;
}

void PrepareFolder(const CommandRun& run) {
  if (!run.writes) return;  // the other ranks write nothing
  EnsureWritableDir(run.dir);
  if (run.figures) plot::CheckGnuplot(run.gnuplot);
}

}  // namespace

std::string OptimizeResult::FullReport() const {
  const Study& c = *study;
  std::ostringstream out;
  const Evaluation& best = outcome.best_evaluation();
  out << "tra optimize: " << ControllerName(c.problem.controller) << ", " << c.problem.gains.size() << " gains over "
      << c.problem.scenarios.size() << " scenario(s) x "
      << (c.problem.robust ? std::to_string(c.problem.draws) + " uncertain sample(s) x " : "") << c.problem.seeds
      << " seed(s) = " << c.problem.samples() << " simulations per evaluation, " << c.plan.main.algorithm
      << (c.plan.polish ? " then " + c.plan.polish_stage.algorithm : std::string()) << "\n";
  for (const auto& s : outcome.stages)
    out << "  " << s.phase << " " << s.algorithm << ": " << s.code_name << " after " << s.evaluations
        << " evaluations (" << s.computed << " simulated) in " << Significant(s.wall_s, 4) << " s\n";
  out << "  " << (outcome.convergence.converged ? "" : "WARNING: ") << outcome.convergence.Text()
      << (outcome.convergence.converged ? "" : "; raise optimize.max_evals") << "\n";
  out << "  " << outcome.history.size() << " evaluations in " << Significant(outcome.wall_s, 4) << " s on "
      << outcome.threads << " thread(s): " << Significant(outcome.computed / outcome.wall_s, 4)
      << " evaluations/s, "
      << Significant(static_cast<double>(outcome.simulations) / outcome.wall_s, 4) << " simulations/s\n";
  if (outcome.exact_gradients + outcome.difference_gradients > 0) {
    out << "  gradients of J: " << outcome.exact_gradients << " exact (the samples' derivatives), "
        << outcome.difference_gradients << " by central differences"
        << (outcome.why_differences.empty() ? std::string() : " (" + outcome.why_differences + ")") << "; "
        << outcome.differentiated_simulations << " of the " << outcome.simulations
        << " simulations with derivatives\n";
    if (outcome.exact_constraint_gradients + outcome.difference_constraint_gradients > 0)
      out << "  gradients of the constraints: " << outcome.exact_constraint_gradients << " exact, "
          << outcome.difference_constraint_gradients << " by central differences"
          << (outcome.why_constraint_differences.empty() ? std::string()
                                                         : " (" + outcome.why_constraint_differences + ")")
          << "\n";
  }
  out << "  J: " << Significant(outcome.start().J, 6) << " (start) -> " << Significant(best.J, 6) << " (evaluation "
      << best.index << ", " << best.phase << ")" << (best.feasible ? "" : "  NO FEASIBLE POINT FOUND") << "\n";
  const ValidationResult* held_out = outcome.validation ? &*outcome.validation : nullptr;
  for (const RequirementConstraintCheck& k : RequirementConstraintChecks(c.problem, c.spec, best, held_out))
    out << "  requirement constraint " << RequirementConstraintText(k) << "\n";
  const Chattering chat = ChatteringOf(outcome.start(), best, c.setup.options.chatter_ratio);
  if (chat.warning)
    out << "  WARNING: the optimum chatters: its mean tv_u is " << Significant(chat.tv_ratio, 3)
        << " times the start's (above optimize.chatter_ratio = " << Significant(chat.limit, 3)
        << "); raise optimize.w_tv or set optimize.max_tv_u\n";
  for (const auto& w : outcome.widened)
    out << "  widened (round " << w.round << "): " << w.gain << " " << BoundSideName(w.side) << " bound "
        << Significant(w.from, 6) << " -> " << Significant(w.to, 6) << "\n";
  for (const auto& n : outcome.unwidenable) out << "  not widened: " << n << "\n";
  GainTable(out, c.problem, c.problem.start, best.x, outcome.lower, outcome.upper, c.setup.options.bound_tol);
  ScenarioTable(out, c.problem, outcome.start(), best);
  if (!outcome.optima.empty()) {
    out << "  global phase: " << outcome.start_points.size() << " starts reached " << outcome.optima.size()
        << " distinct local optim" << (outcome.optima.size() == 1 ? "um" : "a") << ", J";
    for (size_t k = 0; k < outcome.optima.size() && k < 6; ++k)
      out << (k ? ", " : " ") << Significant(outcome.optima[k].J, 5) << " (" << outcome.optima[k].starts.size()
          << " start" << (outcome.optima[k].starts.size() == 1 ? "" : "s") << ")";
    out << (outcome.optima.size() > 6 ? ", ..." : "") << "\n";
  }
  if (outcome.validation) ValidationLine(*outcome.validation, out);
  if (outcome.crosscheck) out << "  " << CrosscheckText(*outcome.crosscheck) << "\n";
  for (size_t s = 0; s < outcome.best_margins.size(); ++s)
    out << "  margins " << c.problem.scenarios[s].name << ": " << MarginsText(outcome.start_margins[s])
        << " (start) -> " << MarginsText(outcome.best_margins[s]) << "\n";
  long failed = 0;
  for (const auto& e : outcome.history) failed += e.failed > 0;
  if (failed) out << "  " << failed << " evaluation(s) had failed simulations (penalised; see history.csv)\n";
  out << "wrote into " << dir << ": " << Join(written) << "\nJ again: tra optimize " << dir
      << "/optimize.ini --evaluate " << dir << "/best.ini\n";
  return out.str();
}

std::string OptimizeResult::Warnings() const {
  std::string text;
  if (!outcome.best_evaluation().feasible)
    text += "tra optimize: warning: no evaluated point met every constraint; best.ini holds the least violating one\n";
  if (!outcome.convergence.converged)
    text += "tra optimize: warning: " + outcome.convergence.Text() + "; raise optimize.max_evals\n";
  if (crosscheck_failed())
    text += "tra optimize: the cross-check with CVODE differs beyond the accuracy contract (result.json: crosscheck); "
            "run again with --sim.method=adams\n";
  return text;
}

OptimizeResult RunOptimizeCommand(const Study& study, const CommandRun& run) {
  PrepareFolder(run);
  CommandCheckpoint checkpoint("tra optimize", run.dir, StudyFingerprint(study), run.resume,
                                     run.discard_checkpoint, run.writes);
  DriverHooks hooks;
  hooks.answers = checkpoint.AnswersOf("optimize");
  hooks.stop = run.stop;
  OptimizeResult r;
  r.study = &study;
  r.dir = run.dir;
  std::ostringstream sink;
  r.outcome = Optimise(study, ProgressStream(run, sink), hooks, checkpoint);
  r.outcome.ranks = run.ranks;
  if (r.outcome.interrupted) {
    r.interruption = checkpoint.Interrupted(r.outcome.interrupted, {{"optimize", &r.outcome.history}});
    return r;
  }
  if (!run.writes) return r;
  CheckResult(study, r.outcome);
  r.written = WriteResultSet(study, r.outcome, run.dir);
  checkpoint.Done();  // the result, now in place, replaces it
  if (run.figures) {
    const std::vector<std::string> drawn = DrawOutputFigures(study, r.outcome, run.dir, run.gnuplot);
    r.written.insert(r.written.end(), drawn.begin(), drawn.end());
  }
  return r;
}

std::string GainEvaluation::FullReport() const {
  const Study& c = *study;
  std::ostringstream out;
  out << "tra optimize --evaluate " << file << ": " << ControllerName(c.problem.controller) << ", "
      << c.problem.scenarios.size() << " scenario(s) x " << c.problem.seeds << " seed(s)\n";
  GainTable(out, c.problem, c.problem.start, x, c.problem.lower, c.problem.upper, c.setup.options.bound_tol);
  ScenarioTable(out, c.problem, start, evaluation);
  out << "J = " << FormatDouble(evaluation.J) << (evaluation.feasible ? "" : "  (infeasible)")
      << "  (start: " << FormatDouble(start.J) << ")\n";
  for (const RequirementConstraintCheck& k : RequirementConstraintChecks(c.problem, c.spec, evaluation, nullptr))
    out << "requirement constraint " << RequirementConstraintText(k) << "\n";
  if (!written.empty()) out << "wrote " << written << "\n";
  return out.str();
}

GainEvaluation EvaluateGainsCommand(const Study& c, const std::string& file, const std::string& dir, bool writes) {
  Params candidate;
  try {
    candidate = LoadStudyFile(file);
  } catch (const UsageError& e) {
    throw UsageError(std::string("--evaluate: ") + e.what());
  }
  GainEvaluation g;
  g.study = &c;
  g.file = file;
  for (const auto* gain : c.problem.gains) g.x.push_back(GetGain(*gain, candidate.controller));
  const int threads = ResolveThreads(static_cast<int>(c.setup.options.threads));
  Objective objective(c.problem, c.spec, SimulationSamples(c.problem, threads), threads);
  g.start = objective.EvaluateStart();
  g.evaluation = objective.Evaluate(g.x, /*check_bounds=*/false);
  g.evaluation.index = 1;
  g.evaluation.phase = "evaluate";
  if (!dir.empty() && writes) {
    EnsureWritableDir(dir);
    nlohmann::json j = EvaluationJson(c.problem, c.spec, g.evaluation);
    j["file"] = file;
    j["start"] = EvaluationJson(c.problem, c.spec, g.start);
    WriteFileAtomically(dir + "/evaluation.json", j.dump(2) + "\n");
    g.written = dir + "/evaluation.json";
  }
  return g;
}

GradientCheck CheckGradientCommand(const Study& c) {
  GradientCheck g;
  const int threads = ResolveThreads(static_cast<int>(c.setup.options.threads));
  Objective objective(c.problem, c.spec, SimulationSamples(c.problem, threads), threads);
  objective.AllowExactGradient(true);
  const Evaluation start = objective.EvaluateStart();
  g.x = start.x;
  for (const auto* gain : c.problem.gains) g.gains.push_back(gain->name);
  for (long i = 0; i < c.problem.samples() && g.cvode_method.empty(); ++i) {
    const Method method = c.problem.SampleParams(i, g.x).sim.method;
    if (method != Method::kDopri5) g.cvode_method = MethodName(method);
  }
  const GradientEvaluation exact = objective.EvaluateWithGradient(g.x);
  g.exact_ok = exact.ok;
  g.why = exact.why;
  g.exact = exact.gradient;
  const size_t m = c.spec.constraints.size();
  g.constraints.resize(m);
  for (size_t k = 0; k < m; ++k) {
    g.constraints[k].name = c.spec.constraints[k].name;
    g.constraints[k].why = exact.constraint_why[k];
    g.constraints[k].exact = exact.constraint_gradients[k];
  }
  for (size_t j = 0; j < g.x.size(); ++j) {
    double h = 0;
    const std::vector<double> d = objective.CentralDifferences(g.x, j, &h);
    g.differences.push_back(d[0]);
    g.steps.push_back(h);
    for (size_t k = 0; k < m; ++k) g.constraints[k].differences.push_back(d[k + 1]);
  }
  // The largest difference relative to the largest central difference (1 when all are 0).
  auto largest = [](const std::vector<double>& a, const std::vector<double>& b) {
    double scale = 0, most = 0;
    for (double v : b) scale = std::max(scale, std::fabs(v));
    for (size_t j = 0; j < a.size(); ++j) most = std::max(most, std::fabs(a[j] - b[j]) / (scale > 0 ? scale : 1.0));
    return most;
  };
  if (g.exact_ok) {
    g.largest = largest(g.exact, g.differences);
    g.agree = g.largest <= kGradientAgreement;
  }
  for (auto& row : g.constraints) {
    if (row.exact.empty()) continue;
    row.largest = largest(row.exact, row.differences);
    g.agree = g.agree && row.largest <= kGradientAgreement;
  }
  return g;
}

std::string GradientCheck::FullReport() const {
  std::ostringstream out;
  out << "gradient of J at the study's gains: exact (the samples' derivatives) against central differences\n";
  auto table = [&](const std::vector<double>& ex, const std::vector<double>& diff, const char* what) {
    out << "  " << std::left << std::setw(10) << "gain" << std::setw(16) << "value" << std::setw(24) << what
        << std::setw(24) << "central difference" << "step\n";
    for (size_t j = 0; j < gains.size(); ++j)
      out << "  " << std::setw(10) << gains[j] << std::setw(16) << Significant(x[j], 8) << std::setw(24)
          << (ex.empty() ? std::string("none") : Significant(ex[j], 10)) << std::setw(24)
          << Significant(diff[j], 10) << Significant(steps[j], 3) << "\n";
    out << std::right;
  };
  auto verdict = [&](double most) {
    out << "  largest difference " << Significant(most, 3) << " of the largest component: "
        << (most <= kGradientAgreement ? "agree" : "DISAGREE") << " (within " << Significant(kGradientAgreement, 2)
        << ")\n";
  };
  table(exact, differences, "exact dJ/dgain");
  if (!exact_ok) out << "  no exact gradient: " << why << "\n";
  else verdict(largest);
  for (const auto& row : constraints) {
    out << "gradient of the constraint " << row.name << " (scaled, <= 0 when met)\n";
    table(row.exact, row.differences, "exact d/dgain");
    if (row.exact.empty()) out << "  no exact gradient: " << row.why << " (central differences are used)\n";
    else verdict(row.largest);
  }
  if (!agree && !cvode_method.empty())
    out << "  note: with sim.method=" << cvode_method
        << " the central differences carry CVODE's step sequence, which moves with the gains (a noise of about "
           "sim.rtol / step): a disagreement can be theirs; run the check again with --sim.method=dopri5 or a "
           "smaller sim.rtol (the exact gradients of the integrators agree with one another)\n";
  return out.str();
}

std::string ParetoCommandResult::FullReport() const {
  std::ostringstream out;
  for (const auto& f : result.fronts) {
    out << "tra pareto: " << ControllerName(f.controller) << ": " << f.points.size() << " points, " << f.evaluations
        << " evaluations in " << Significant(f.wall_s, 4) << " s" << ResumedNote(f.answered) << "; study gains: RMSE "
        << Significant(RadToDeg(f.start_set.rmse_rad), 4) << " deg, effort " << Significant(f.start_set.effort, 6)
        << ", TV(u) " << Significant(f.start_set.tv_u, 5) << "\n";
    for (const auto& p : f.points)
      out << "  " << std::setw(2) << p.index << " " << std::left << std::setw(10) << p.kind << std::right << " RMSE "
          << Significant(RadToDeg(p.set.rmse_rad), 4) << " deg  effort " << Significant(p.set.effort, 6) << "  TV(u) "
          << Significant(p.set.tv_u, 5) << (p.feasible ? "" : "  infeasible") << (p.dominated ? "  dominated" : "")
          << (p.convergence.still_falling ? "  NOT converged" : "") << "\n";
    for (const auto& p : f.points)
      if (p.convergence.still_falling)
        out << "  WARNING: point " << p.index << ": " << p.convergence.Text() << "; raise pareto.max_evals (pareto.anchor_max_evals for an end)\n";
  }
  if (!result.comparison.empty()) {
    const bool tv = result.fronts.front().tv;
    out << (tv ? "at equal TV(u) (RMSE deg):" : "at equal effort (RMSE deg):");
    for (const auto& f : result.fronts) out << " " << ControllerName(f.controller);
    out << "\n";
    for (const auto& row : result.comparison) {
      out << (tv ? "  TV(u) " : "  effort ") << Significant(row.effort, 6);
      for (double r : row.rmse_rad) out << "  " << Significant(RadToDeg(r), 4);
      out << "\n";
    }
  }
  for (size_t f = 0; f < result.fronts.size(); ++f)
    if (result.crosschecks[f])
      out << CrosscheckText(*result.crosschecks[f],
                            std::string("the ") + ControllerName(result.fronts[f].controller) + " front's points")
          << "\n";
  out << "wrote " << dir << "/front.csv, pareto.json, " << (figures ? "pareto.png/.svg, " : "") << "README.md\n";
  return out.str();
}

std::string ParetoCommandResult::Warnings() const {
  std::string text;
  long still_falling = 0;
  for (const auto& f : result.fronts)
    for (const auto& p : f.points) still_falling += p.convergence.still_falling;
  if (still_falling)
    text += "tra pareto: warning: " + std::to_string(still_falling) + " point" + (still_falling == 1 ? "" : "s") +
            " ran out of budget with the best J still falling (pareto.json: fronts[].points[].convergence); raise "
            "pareto.max_evals\n";
  if (!crosscheck_failed()) return text;
  return text + "tra pareto: the cross-check with CVODE differs beyond the accuracy contract (pareto.json: "
         "fronts[].crosscheck); run again with --sim.method=adams\n";
}

ParetoCommandResult RunParetoCommand(ParetoStudy& study, const CommandRun& run, const ReportRequest& report) {
  ReadmeInputs readme;
  if (!report.optimized.empty()) readme.optimized = ReadOptimizeResults(report.optimized, run.dir);
  if (!report.confirm.empty() && report.heldout.empty())
    throw UsageError("--confirm: needs --heldout, the selection set whose choice it confirms");
  if (!report.heldout.empty()) readme.selection = ReadHeldOutSet(report.heldout, run.dir, "--heldout");
  if (!report.confirm.empty()) {
    readme.confirmation = ReadHeldOutSet(report.confirm, run.dir, "--confirm");
    CheckConfirmation(*readme.selection, *readme.confirmation);
  }
  readme.command = report.command;
  readme.regenerate = report.regenerate;
  PrepareFolder(run);
  CommandCheckpoint checkpoint("tra pareto", run.dir, ParetoFingerprint(study), run.resume, run.discard_checkpoint,
                               run.writes);
  ParetoCommandResult r;
  r.dir = run.dir;
  r.figures = run.figures;
  std::ostringstream sink;
  r.result = RunParetoStudy(study, ProgressStream(run, sink), run.stop, &checkpoint);
  if (r.result.interrupted) {
    r.interruption = checkpoint.Interrupted(r.result.interrupted, FrontHistories(r.result.fronts));
    return r;
  }
  if (!run.writes) return r;
  CrosscheckFronts(r.result, study.setup.options.crosscheck);
  if (readme.selection) r.result.json["heldout_paired"] = readme.selection->paired;
  if (readme.confirmation) r.result.json["confirmation_paired"] = readme.confirmation->paired;
  WriteParetoOutputs(r.result, run.dir, run.figures, run.gnuplot, readme);
  checkpoint.Done();  // the results, now in place, replace it
  return r;
}

}  // namespace tra::optimize
