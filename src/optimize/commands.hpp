// `tra optimize` and `tra pareto` as library calls: each takes the prepared
// study and what the command line asks of the run (the folder, the figures,
// --resume, the stop request), does the whole run (checkpoint, results,
// figures, report) and returns a typed result whose FullReport() is the
// terminal text. The command-line front ends (src/cli/) parse, call one of
// these and map the result to an exit code.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "optimize/driver.hpp"
#include "optimize/pareto_study.hpp"
#include "optimize/readme.hpp"
#include "optimize/run.hpp"
#include "optimize/setup.hpp"

namespace tra::optimize {

/// What the command line asks of a run besides the study.
struct CommandRun {
  std::string dir;                  ///< --out
  bool figures = true;              ///< not --no-figures
  std::string gnuplot = "gnuplot";  ///< --gnuplot
  bool resume = false;              ///< --resume
  bool discard_checkpoint = false;  ///< --discard-checkpoint: a checkpoint in dir goes, the run starts afresh
  StopFn stop;                      ///< the stop request (signals, --interrupt-after), asked after each evaluation
  bool writes = true;               ///< this process writes (rank 0 of an MPI job)
  int ranks = 1;
  std::ostream* progress = nullptr;  ///< where the progress line goes (stderr), or null
};

/// A finished (or interrupted) `tra optimize`.
struct OptimizeResult {
  const Study* study = nullptr;
  std::string dir;
  OptimizationOutcome outcome;
  std::vector<std::string> written;  ///< the files, for the terminal
  std::string interruption;          ///< interrupted: the line for stderr (the checkpoint is written)

  /// The terminal text of a finished run: stages, J, gains, scenarios, checks, margins, files.
  std::string FullReport() const;
  /// Lines for stderr beside the report: no feasible point, a failed cross-check.
  std::string Warnings() const;
  bool crosscheck_failed() const { return outcome.crosscheck && !outcome.crosscheck->passed(); }
  int interrupted() const { return outcome.interrupted; }
};

/// Runs the optimisation of `study` into run.dir: the checkpoint (--resume,
/// interruption), the held-out check, margins and cross-check, the result set and the figures.
/// @throws UsageError for bad input (a checkpoint of another study, ...), StartFailure, std::runtime_error.
OptimizeResult RunOptimizeCommand(const Study& study, const CommandRun& run);

/// `tra optimize --evaluate FILE`: J of the gains of FILE's [controller] and of the start.
struct GainEvaluation {
  const Study* study = nullptr;
  std::string file;
  std::vector<double> x;
  Evaluation start, evaluation;
  std::string written;  ///< DIR/evaluation.json when written

  std::string FullReport() const;
};

/// Evaluates FILE's gains on the study's set; with a non-empty `dir` (and
/// `writes`) also writes DIR/evaluation.json.
/// @throws UsageError "--evaluate: ..." for a file that does not load.
GainEvaluation EvaluateGainsCommand(const Study& study, const std::string& file, const std::string& dir, bool writes);

/// The exact gradient of J at the study's gains against central differences of J (--check-gradient).
struct GradientCheck {
  std::vector<std::string> gains;
  std::vector<double> x, exact, differences, steps;
  bool exact_ok = false;
  std::string why;         ///< why there is no exact gradient, when not exact_ok
  double largest = 0;      ///< max |exact_j - differences_j| / max_j |differences_j|
  bool agree = false;      ///< largest <= kGradientAgreement, and so for every constraint with an exact gradient
  /// The same per constraint (ObjectiveSpec::constraints): its name, exact gradient (empty: none, with why),
  /// central differences and largest relative difference.
  struct ConstraintRow {
    std::string name, why;
    std::vector<double> exact, differences;
    double largest = 0;
  };
  std::vector<ConstraintRow> constraints;
  /// The samples' sim.method when it is CVODE's (adams, bdf), whose central differences move with its
  /// step sequence; empty for dopri5.
  std::string cvode_method;
  std::string FullReport() const;
};

/// The agreement --check-gradient requires, relative to the largest component.
constexpr double kGradientAgreement = 1e-5;

/// Evaluates J's and the constraints' exact gradients (Objective::EvaluateWithGradient) at the study's gains
/// and the central differences of each gain (Objective::CentralDifferences).
GradientCheck CheckGradientCommand(const Study& study);

/// What the Pareto report includes besides the fronts (--optimized, --heldout, --confirm, --regenerate).
struct ReportRequest {
  std::vector<std::string> optimized;  ///< tra optimize folders
  std::vector<std::string> heldout;    ///< the selection set's tra montecarlo folders, the baseline's first
  std::vector<std::string> confirm;    ///< the confirmation set's folders (the same gain sets and cases, another seed)
  std::string command;                 ///< the command line that wrote the report
  std::string regenerate;              ///< the command that regenerates everything
};

/// A finished (or interrupted) `tra pareto`.
struct ParetoCommandResult {
  std::string dir;
  bool figures = true;
  ParetoResult result;
  std::string interruption;  ///< interrupted: the line for stderr

  std::string FullReport() const;
  std::string Warnings() const;
  bool crosscheck_failed() const { return !result.crosscheck_passed(); }
  int interrupted() const { return result.interrupted; }
};

/// Traces the fronts of `study` into run.dir and writes front.csv,
/// pareto.json, the figure and README.md with what `report` names.
/// @throws UsageError for bad input (an unreadable --optimized or --heldout folder, ...).
ParetoCommandResult RunParetoCommand(ParetoStudy& study, const CommandRun& run, const ReportRequest& report);

}  // namespace tra::optimize
