// The objective of an optimisation: every candidate is simulated on the
// same scenarios x seeds (common random numbers), each sample's metrics are
// normalised by the start's and weighted, and a statistic over the samples
// gives J. Constraints are computed from the same samples. A failed sample
// costs a finite penalty.
#pragma once

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "base/errors.hpp"
#include "metrics/metrics.hpp"
#include "optimize/options.hpp"
#include "optimize/problem.hpp"
#include "sim/result.hpp"

namespace tra {
struct Sensitivity;
}

namespace tra::optimize {

/// One simulation of one candidate on one (scenario, seed).
struct SampleOutcome {
  /// ok | solver_failure | non_finite (the simulator's) | non_finite_metric |
  /// invalid_parameters (refused) | out_of_bounds (not simulated) | error | not_run
  Status status = Status::kNotRun;
  std::string message;  ///< empty when ok
  Metrics metrics;
  bool requirement_failed = false;  ///< optimize.fail_if holds (robust samples only)
  /// rho of each of Problem::requirements over the run (NaN: the run did not complete); empty when it has none.
  std::vector<double> robustness;
  bool ok() const { return status == Status::kOk; }
};

/// Computes sample `sample` (0 .. Problem::samples()-1) of candidate x on
/// worker `worker` (0 .. threads-1; one worker never runs two at once). Must
/// not throw for a failing candidate: it reports the failure in the outcome.
using SampleFunction = std::function<SampleOutcome(const std::vector<double>& x, long sample, int worker)>;

/// The samples as simulations of problem.SampleParams(sample, x) (with
/// problem.robust: of the Monte Carlo sample problem.DrawOf(sample) of the
/// scenario with noise seed montecarlo::RunNoiseSeed(uncertain seed +
/// seed_offset + k, draw), and fail_if checked): one Simulator per worker,
/// metrics only (no trajectory, no files).
/// @param problem must outlive the function.
SampleFunction SimulationSamples(const Problem& problem, int threads);

/// Appends the exact bytes of a sample outcome (doubles as their bits) to `bytes`.
void AppendOutcome(std::string& bytes, const SampleOutcome& outcome);
/// Reads the outcome AppendOutcome wrote at `at`, moving `at` past it.
/// @throws std::runtime_error "truncated record" if the bytes end early.
SampleOutcome ReadOutcome(const std::string& bytes, size_t& at);
/// Appends the exact bytes of a run's derivatives (every field: the options, the obstruction, the gradient
/// and metric_status maps, the event times; doubles as their bits) to `bytes`.
void AppendSensitivity(std::string& bytes, const Sensitivity& sensitivity);
/// Reads the derivatives AppendSensitivity wrote at `at`, moving `at` past them.
/// @throws std::runtime_error "truncated record" if the bytes end early.
Sensitivity ReadSensitivity(const std::string& bytes, size_t& at);

/// An inequality constraint value <= 0 when met, scaled: (value - limit) / scale.
struct ConstraintSpec {
  enum class Kind { kOvershoot, kSaturated, kAbsU, kTvU, kMeanEffort, kMeanRmse, kFailProbability, kGainMargin,
                    kPhaseMargin, kMeanTv, kMaxViolation, kMinRobustness };
  Kind kind = Kind::kAbsU;
  long scenario = -1;    ///< the scenario it holds in (max over its seeds); -1: the mean over the whole set
  double limit = 0;
  double scale = 1;      ///< max(limit, unit): 1 % overshoot, 0.01 saturated fraction, 1 rad/s^2 of tv_u
  std::string name;      ///< "max_abs_u[case1]", "max_mean_effort", "max_mean_rmse" (the last only inside tra pareto)
  /// kMaxViolation (fraction of samples violating it - limit) and kMinRobustness (limit - least rho over the
  /// samples + constraint_tol, so that feasible within the tolerance means least rho >= limit; the penalty when a
  /// run did not complete): the index in Problem::requirements.
  long requirement = -1;
};

/// The value of a requirement constraint in its own units: kMaxViolation the fraction of samples whose run
/// violates the requirement (rho < 0 or NaN: not ok, or the run did not complete), kMinRobustness the least rho
/// over the samples (NaN when a run did not complete).
double RequirementConstraintValue(const ConstraintSpec& c, const std::vector<SampleOutcome>& samples);
/// Whether that value meets the limit (kMaxViolation: fraction <= P; kMinRobustness: least rho >= r).
bool RequirementConstraintHolds(const ConstraintSpec& c, double value);

/// How J and the constraints are formed from the samples.
struct ObjectiveSpec {
  double w_rmse = 1, w_effort = 0, w_tv = 0;
  Statistic statistic = Statistic::kMean;
  double std_k = 1;
  double quantile_q = 0.9;
  Normalization normalize = Normalization::kScenario;
  std::vector<ConstraintSpec> constraints;
  double constraint_tol = 1e-6;
  double penalty = 1000;
};

/// The spec of `options` for `problem`: one constraint per limit and scenario
/// (overshoot only in constant-reference scenarios).
/// @throws std::invalid_argument when optimize.max_overshoot_pct is set but no scenario has a constant reference.
ObjectiveSpec MakeObjectiveSpec(const OptimizeOptions& options, const Problem& problem);

/// The divisors of the three terms, per scenario (all equal with normalize = set).
struct Normalizers {
  std::vector<double> rmse, effort, tv;
};

/// The q quantile of `values` (linear interpolation between order statistics, q in [0, 1]); NaN if empty.
double Quantile(std::vector<double> values, double q);

/// One evaluation of the objective.
struct Evaluation {
  long index = -1;        ///< position in the history: 0 = the start, then in order of computation
  std::string phase;      ///< start, main, polish, or a Pareto point's name
  bool cached = false;    ///< the optimiser asked again for a point already simulated
  std::vector<double> x;
  double J = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> costs;           ///< the cost of each sample (penalty if it failed)
  std::vector<SampleOutcome> samples;  ///< per sample: scenario-major, seed-minor
  std::vector<double> constraints;     ///< per ObjectiveSpec::constraints, scaled
  long failed = 0;                     ///< samples not ok
  bool feasible = false;               ///< no failed sample and every constraint <= constraint_tol
  std::string failure;                 ///< the first failed sample: "case1 seed 2: non_finite: ..."
  /// The largest constraint value (0 if none, or if all are met).
  double MaxViolation() const;
};

/// J at a point with its gradient with respect to the gains, and the gradients of the constraints.
struct GradientEvaluation {
  Evaluation at;            ///< the evaluation (the same samples and J as Objective::Evaluate gives)
  bool ok = false;          ///< the gradient of J is exact: every sample that counts has the derivatives it needs
  std::string why;          ///< when not ok: the first sample without them, or the statistic's tie, and why
  std::vector<double> gradient;  ///< dJ / d gain, per gain (when ok)
  /// Per ObjectiveSpec::constraints: d constraint / d gain (scaled as the constraint), empty where none is exact.
  std::vector<std::vector<double>> constraint_gradients;
  std::vector<std::string> constraint_why;  ///< per constraint: "" when exact, else why not
  long simulations = 0;     ///< plain runs of samples it did (a known point's: none)
  long differentiated = 0;  ///< runs with derivatives it did
};

/// dJ / d cost_i of the statistic at the per-sample costs: 1/n each for the mean; for a quantile (and worst,
/// the quantile 1) the weights of the one or two order statistics it interpolates, which need a strict order
/// there; for mean_std 1/n + std_k (c_i - mean) / (n std). Empty, with the reason in `why`, at a tie of a
/// used order statistic or a zero standard deviation (no derivative there).
std::vector<double> StatisticWeights(const ObjectiveSpec& spec, const std::vector<double>& costs, std::string& why);

/// A sample of the start failed, so J cannot be normalised: exit code 3.
class StartFailure : public SimulationFailure {
 public:
  using SimulationFailure::SimulationFailure;
};

struct RobustSampleFunction;

class Objective {
 public:
  /// @param problem must outlive the objective.
  Objective(const Problem& problem, ObjectiveSpec spec, SampleFunction samples, int threads);

  /// Simulates the start, sets the normalisers from it and returns its evaluation.
  /// @throws StartFailure if a sample fails; UsageError (naming the weight)
  ///         if a weighted term's normaliser is 0.
  Evaluation EvaluateStart();

  /// Simulates every sample of x (in parallel, results in per-sample slots,
  /// so they do not depend on the thread count) and assembles J.
  /// @pre EvaluateStart() was called. A point outside the bounds is not
  /// simulated (status out_of_bounds) unless check_bounds is false.
  Evaluation Evaluate(const std::vector<double>& x, bool check_bounds = true) const;

  /// Evaluate, each sample simulated with the exact derivatives of its metrics with respect to the gains
  /// (Simulator::Differentiate; a robust sample with its uncertain inputs), the gradient of J from them and
  /// StatisticWeights (a failed sample or one at the penalty is constant), and each constraint's gradient from
  /// the same runs (a mean over the samples, or the max over a scenario's samples where it is strict). Not ok,
  /// with the reason, where a sample that counts has no derivative of a weighted metric; a constraint without
  /// one (a tie of its max, the fraction of failed samples, a margin) says why in constraint_why.
  /// @param known the point's samples when they are known (cached, a checkpoint's): J is assembled from them
  ///        and only the runs with derivatives are done, whose metrics must equal them bit for bit (dopri5).
  /// With MPI ranks each rank runs its share of the samples with derivatives (as Evaluate does) and every
  /// rank gets every sample's outcome and derivatives, so all return the same evaluation.
  /// @pre EvaluateStart() was called; x inside the bounds.
  GradientEvaluation EvaluateWithGradient(const std::vector<double>& x,
                                          const std::vector<SampleOutcome>* known = nullptr) const;
  /// (J(x + h e_j) - J(x - h e_j)) / 2h, h = 1e-6 max(|x_j|, 1e-3 (upper_j - lower_j)), both points held
  /// inside the bounds (one-sided at a bound; 0 for a gain with no room); h into `step` when given.
  /// Two evaluations, not recorded anywhere.
  double CentralDifference(const std::vector<double>& x, size_t j, double* step = nullptr) const;
  /// The same difference of J and then of every constraint, from the same two evaluations (none when the
  /// gain has no room: `evaluations` receives 2 or 0).
  std::vector<double> CentralDifferences(const std::vector<double>& x, size_t j, double* step = nullptr,
                                         long* evaluations = nullptr) const;
  /// "" when EvaluateWithGradient may simulate the samples with derivatives, else why not.
  std::string WhyNoExactGradient() const;
  /// Whether the samples are SimulationSamples of the problem, so that EvaluateWithGradient may simulate
  /// them itself with derivatives (off by default: another SampleFunction has no exact gradient).
  void AllowExactGradient(bool allow) { exact_gradient_ = allow; }

  /// J, costs and constraints from given sample outcomes, under the current spec.
  Evaluation Assemble(const std::vector<double>& x, std::vector<SampleOutcome> samples) const;

  const Problem& problem() const { return problem_; }
  const ObjectiveSpec& spec() const { return spec_; }
  /// Replaces the spec (same problem and normalisers), e.g. another effort limit.
  void set_spec(ObjectiveSpec spec) { spec_ = std::move(spec); }
  const Normalizers& normalizers() const { return normalizers_; }
  /// Uses given normalisers instead of the start's (a held-out set on the training scale).
  void SetNormalizers(Normalizers n) {
    normalizers_ = std::move(n);
    normalized_ = true;
  }

 private:
  std::vector<SampleOutcome> Simulate(const std::vector<double>& x, bool check_bounds = true) const;

  const Problem& problem_;
  ObjectiveSpec spec_;
  SampleFunction samples_;
  // The robust samples of SimulationSamples run in groups (sim.lanes); null otherwise.
  const RobustSampleFunction* groups_ = nullptr;
  int threads_;
  Normalizers normalizers_;
  bool normalized_ = false;
  bool exact_gradient_ = false;
};

/// A sample's mean over the seeds per scenario (rmse_rad, effort, tv_u) and
/// max (max_abs_u, saturated_fraction, overshoot_pct), NaN where a sample failed.
struct ScenarioSummary {
  double rmse_rad, effort, tv_u, max_abs_u, saturated_fraction, overshoot_pct;
};
std::vector<ScenarioSummary> Summarize(const Problem& problem, const Evaluation& e);

/// Means over all samples (rmse_rad, effort, tv_u); NaN if a sample failed.
ScenarioSummary SummarizeSet(const Evaluation& e);

}  // namespace tra::optimize
