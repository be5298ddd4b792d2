// The cost of a candidate: its simulations, the simulated values at the
// data's times and the targets' metrics, the weighted residuals and their sum
// of squares.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "fit/problem.hpp"
#include "sim/simulator.hpp"

namespace tra::fit {

/// Simulators shared by the threads of a fit: one is taken for a run and
/// given back after it, so that each keeps its integrator memory.
class SimulatorPool {
 public:
  /// A simulator taken from the pool, given back when it goes out of scope.
  class Lease {
   public:
    Lease(SimulatorPool& pool, std::unique_ptr<Simulator> simulator) : pool_(pool), simulator_(std::move(simulator)) {}
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Simulator& operator*() { return *simulator_; }

   private:
    SimulatorPool& pool_;
    std::unique_ptr<Simulator> simulator_;
  };

  Lease Take();

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<Simulator>> free_;
};

/// What a candidate gives.
struct Evaluation {
  bool ok = false;
  std::string message;            ///< why it failed
  std::vector<double> residuals;  ///< weighted, (simulated - observed) / sigma: data values in row order, then targets
  std::vector<double> simulated;  ///< the simulated values behind them, same order
  double cost = kUnset;           ///< sum of squared residuals
  double signal = kUnset;         ///< sum of squared weighted simulated values, (simulated / sigma)^2
};

/// The exact derivatives of a candidate's weighted residuals, or why there are none.
struct ResidualDerivatives {
  bool ok = false;
  std::string why;          ///< when not ok
  bool obstruction = false;  ///< not ok because a derivative does not exist at this candidate (an event, a kink)
  std::vector<double> jacobian;  ///< [i * parameters + j]: d residual_i / d x_j
  long simulations = 0;          ///< the differentiated runs
};

/// A target's metric of a run: docs/model.md section 6 and peak_error_pct.
/// @return NaN when the metric is not defined for the run (overshoot of a cosine).
double TargetMetric(const Metrics& metrics, double peak_error_pct, const std::string& name);

/// The observed values of a problem, in the order of Evaluation::residuals.
std::vector<double> ObservedValues(const Problem& problem);
/// The sigma of each residual, same order.
std::vector<double> ResidualSigmas(const Problem& problem);

/// What a fit minimises: the weighted residuals of a candidate of its
/// parameters. The local fits, the Jacobian and the profiles see only this,
/// so that they work alike on the simulations of a problem and on a model
/// given in closed form (the tests' linear ones).
class Residuals {
 public:
  virtual ~Residuals() = default;
  /// The fitted parameters with their bounds.
  virtual const std::vector<Parameter>& parameters() const = 0;
  /// Residuals of a candidate that can be evaluated.
  virtual size_t residual_count() const = 0;
  /// The candidate x's residuals; ok = false with the reason when it cannot be evaluated.
  /// Thread-safe. @param threads work at a time within the one evaluation.
  virtual Evaluation Evaluate(const std::vector<double>& x, int threads = 1) const = 0;
  /// The exact derivatives of the residuals at x; by default none.
  virtual ResidualDerivatives Differentiate(const std::vector<double>& /*x*/) const {
    ResidualDerivatives d;
    d.why = "this model gives no exact derivatives";
    return d;
  }
};

/// Evaluates candidates of one combination of the enumerated values.
/// Thread-safe: Evaluate may be called from several threads at once.
class Evaluator : public Residuals {
 public:
  Evaluator(const Problem& problem, Assignment assignment, SimulatorPool& pool);

  const std::vector<Parameter>& parameters() const override { return problem_.parameters; }
  size_t residual_count() const override { return problem_.residual_count(); }
  /// The candidate x's residuals; a candidate whose parameters do not
  /// validate or whose simulation fails gives ok = false and the reason.
  /// @param threads simulations at a time over the problem's runs.
  Evaluation Evaluate(const std::vector<double>& x, int threads = 1) const override;
  /// The derivatives of every run's data values and target metrics with respect to the options the
  /// parameters drive (Simulator::Differentiate), summed over a parameter's options and weighted.
  /// Not ok, with the reason, for an option, data column or target metric without derivatives, or an
  /// obstruction in a run (obstruction set).
  ResidualDerivatives Differentiate(const std::vector<double>& x) const override;

  /// Run `run` at x with every grid row kept.
  /// @throws std::invalid_argument if x does not validate.
  std::vector<TrajectoryRow> Trajectory(size_t run, const std::vector<double>& x) const;

  const Problem& problem() const { return problem_; }
  const Assignment& assignment() const { return assignment_; }

 private:
  struct RunOutput;
  void RunOne(size_t run, const std::vector<double>& x, RunOutput& out) const;

  const Problem& problem_;
  Assignment assignment_;
  SimulatorPool& pool_;
  std::vector<double> observed_, sigmas_;
};

}  // namespace tra::fit
