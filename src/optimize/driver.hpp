// The optimiser driver: runs NLopt algorithms on an Objective, records every
// evaluation, and keeps the best point. Any NLopt algorithm by name; those
// that need a subsidiary (MLSL, AUGLAG) get one; constraints go to NLopt as
// inequality constraints, refused for algorithms that cannot take them.
#pragma once

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "optimize/objective.hpp"
#include "optimize/options.hpp"

namespace tra::optimize {

/// One run of one NLopt algorithm.
struct StageSettings {
  std::string phase = "main";    ///< label of its evaluations in the history
  std::string algorithm = "LN_BOBYQA";
  std::string local_algorithm;   ///< the subsidiary of MLSL / AUGLAG (resolved, never "auto")
  long max_evals = 0;            ///< 0 = no limit
  double max_time = 0;           ///< [s]; 0 = no limit
  double xtol_rel = 0, xtol_abs = 0, ftol_rel = 0, ftol_abs = 0;
  long population = 0;           ///< 0 = NLopt's default
  double initial_step = 0;       ///< fraction of each gain's range; 0 = NLopt's default
  unsigned long seed = 1;        ///< nlopt::srand before the run
};

/// What a stage did.
struct StageResult {
  std::string phase, algorithm, local_algorithm;
  std::string description;       ///< NLopt's long name of the algorithm
  int code = 0;                  ///< nlopt_result
  std::string code_name;         ///< XTOL_REACHED, MAXEVAL_REACHED, ROUNDOFF_LIMITED, ...
  std::string message;           ///< NLopt's error message, if any
  long evaluations = 0;          ///< objective calls by NLopt
  long computed = 0;             ///< of which simulated (the others were cached)
  double wall_s = 0;
  std::vector<double> x;         ///< the point NLopt returned
  double f = 0;                  ///< and its value
  long best = -1;                ///< history index of the stage's best point
  long first = -1, end = -1;     ///< its evaluations: history indices [first, end)
};

/// Called after each evaluation: the history so far and the best index.
using ProgressFn = std::function<void(const std::vector<Evaluation>& history, long best)>;

/// Evaluations known before they are asked for: the gains' bits -> the samples.
using Answers = std::map<std::vector<std::uint64_t>, std::vector<SampleOutcome>>;

/// Asked after each evaluation with the evaluations so far: the signal that
/// stops the optimisation (SIGINT, SIGTERM), or 0 to go on.
using StopFn = std::function<int(long evaluations)>;

/// An optimisation stopped by StopFn after the evaluation in progress.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal)
      : std::runtime_error("interrupted by signal " + std::to_string(signal)), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// The gains as their bits: two points are the same evaluation only when every bit is.
std::vector<std::uint64_t> GainBits(const std::vector<double>& x);

/// What a run may be given besides the problem: the progress callback, the
/// stop request, answers to evaluations (a checkpoint's; not owned).
struct DriverHooks {
  ProgressFn progress;
  StopFn stop;
  const Answers* answers = nullptr;
};

/// The algorithm stages of a problem.
struct DriverPlan {
  StageSettings main;
  bool polish = false;   ///< the main algorithm is global and optimize.polish is true
  StageSettings polish_stage;
  long starts = 1;           ///< optimize.starts: main from the start and from starts-1 Sobol points, then the polish
  unsigned long start_seed = 1;  ///< the Sobol set's scrambling seed (optimize.nlopt_seed)
  double bound_tol = 0.01;   ///< optimize.bound_tol: a best gain this close to a bound (fraction of its range) is at it
  double widen_factor = 1;   ///< optimize.widen_bounds; 1 = no re-run
  long widen_rounds = 0;     ///< optimize.widen_rounds
};
/// The problem's algorithm settings from the options.
/// @throws std::invalid_argument naming optimize.algorithm / optimize.local_algorithm:
///         unknown name (the message lists the valid ones),
///         constraints with an algorithm that cannot take them (naming ones that can),
///         a global algorithm without max_evals or max_time.
DriverPlan PlanStages(const OptimizeOptions& options, bool constrained);
/// The gradient algorithm (LD_*, GD_*) a stage of the plan runs (the main one, its subsidiary, the polish),
/// or "" when every stage is derivative-free.
std::string GradientAlgorithmOf(const DriverPlan& plan);

/// Checks one algorithm name for use with or without constraints.
/// @param option the option named in messages.
/// @return the canonical name (e.g. "LN_BOBYQA" for "nlopt_ln_bobyqa").
std::string CheckAlgorithm(const std::string& option, const std::string& name, bool constrained,
                           const std::string& local_algorithm = "");

/// Every derivative-free NLopt algorithm name; those that take inequality constraints.
std::vector<std::string> DerivativeFreeAlgorithms();
std::vector<std::string> ConstrainedAlgorithms();
/// The gradient algorithms (LD_*) that take inequality constraints (LD_MMA, LD_SLSQP, LD_CCSAQ).
std::vector<std::string> GradientConstrainedAlgorithms();
bool IsGlobal(const std::string& algorithm);
/// The version of the NLopt library linked, "2.7.1".
std::string NloptVersion();
bool NeedsLocal(const std::string& algorithm);

class Driver {
 public:
  explicit Driver(Objective& objective, ProgressFn progress = {});
  /// The stop request and the answers of DriverHooks (its progress replaces the constructor's when set).
  void SetHooks(const DriverHooks& hooks);

  /// Evaluates the start (history index 0), setting the objective's normalisers.
  const Evaluation& Start();

  /// Runs one stage from x0; its evaluations go to the history.
  /// @throws whatever the objective threw (never for a failing candidate).
  StageResult RunStage(const StageSettings& settings, const std::vector<double>& x0);


  const std::vector<Evaluation>& history() const { return history_; }
  /// The best evaluation with index in [from, to): feasible with the lowest J
  /// (the earliest on ties); if none is feasible, the least violation. -1 if empty.
  long BestIndex(long from = 0, long to = -1) const;
  const Evaluation& Best() const { return history_.at(static_cast<size_t>(BestIndex())); }
  /// Seconds since the driver was made.
  double Elapsed() const;
  /// Simulated (not cached) evaluations, and the seconds spent in them.
  long computed() const { return computed_; }
  /// Of those, the ones answered from a checkpoint (DriverHooks::answers), not simulated by this run.
  long answered() const { return answered_; }
  double compute_seconds() const { return compute_seconds_; }
  /// The gradients a gradient-based algorithm (LD_*) asked for: exact ones (Objective::EvaluateWithGradient),
  /// and ones by central differences where a sample had no derivative, with the first reason.
  long exact_gradients() const { return exact_gradients_; }
  long difference_gradients() const { return difference_gradients_; }
  const std::string& why_differences() const { return why_differences_; }
  /// The same for the constraints' gradients (one per constraint and gradient asked for).
  long exact_constraint_gradients() const { return exact_constraint_gradients_; }
  long difference_constraint_gradients() const { return difference_constraint_gradients_; }
  const std::string& why_constraint_differences() const { return why_constraint_differences_; }
  /// Runs of samples: plain and with derivatives (an evaluation answered from a checkpoint counts as the
  /// plain runs it stands for), and of those the runs with derivatives.
  long simulations() const { return simulations_; }
  long differentiated_simulations() const { return differentiated_; }

 private:
  friend struct NloptCallbacks;
  const Evaluation& Record(const std::vector<double>& x, const std::string& phase);
  /// Record, and dJ/dx into `gradient` (exact where the samples have derivatives, else central differences
  /// of J evaluated apart from the history), and the constraints' gradients at x (constraint_gradients_).
  /// A known point (cached, answered) is not simulated again: only its runs with derivatives are done; where
  /// no exact gradient can exist (Objective::WhyNoExactGradient) none are.
  const Evaluation& RecordWithGradient(const std::vector<double>& x, const std::string& phase, double* gradient);
  /// Appends a computed or cached evaluation to the history (progress, stop check).
  const Evaluation& Push(Evaluation e, const std::string& phase);

  Objective& objective_;
  ProgressFn progress_;
  StopFn stop_;
  const Answers* answers_ = nullptr;
  std::vector<Evaluation> history_;
  std::map<std::vector<double>, std::vector<SampleOutcome>> cache_;
  std::chrono::steady_clock::time_point t0_;
  long computed_ = 0, answered_ = 0;
  double compute_seconds_ = 0;
  long exact_gradients_ = 0, difference_gradients_ = 0;
  std::string why_differences_;
  long exact_constraint_gradients_ = 0, difference_constraint_gradients_ = 0;
  std::string why_constraint_differences_;
  long simulations_ = 0, differentiated_ = 0;
  std::vector<double> gradient_x_;                       ///< the point of the last RecordWithGradient
  std::vector<std::vector<double>> constraint_gradients_;  ///< and its constraints' gradients
};

/// True when evaluation a is better than b (feasible first, then J, then the earlier index).
bool Better(const Evaluation& a, const Evaluation& b);

}  // namespace tra::optimize
