// The Jacobian of a fit from the runs' exact derivatives (fit.jacobian =
// sensitivity or auto) against central differences of the same residuals
// (fit.jacobian = differences), computed separately: on a trajectory fit of
// Case 1 (phi, l_m and u at off-grid data times; the mass's J_m, a friction
// parameter driving mu_k and mu_s at once, l_init, kD and a parameter
// setting kP and kI to one value) and on a fit to target metrics (RMSE, effort) of the AISMC in
// Case 2; and the fall-back to differences, with its reason, where the model
// has no derivative (a data column or an option without one).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "base/errors.hpp"
#include "fit/analysis.hpp"
#include "fit/evaluate.hpp"
#include "fit/solve.hpp"
#include "model/options.hpp"
#include "sim/simulator.hpp"

namespace tra::fit {
namespace {

Parameter Par(const std::string& name, double start, double lo, double hi, std::vector<std::string> options = {}) {
  Parameter p;
  p.name = name;
  p.options = options.empty() ? std::vector<std::string>{name} : std::move(options);
  p.start = start;
  p.lower = lo;
  p.upper = hi;
  return p;
}

Params Case(const std::string& type, const std::string& reference) {
  Params p;
  for (const auto& [k, v] : std::vector<std::pair<std::string, std::string>>{
           {"controller.type", type}, {"reference.type", reference}, {"sim.t_end", "3"}, {"sim.method", "dopri5"}})
    SetOption(p, k, v);
  p.Validate();
  return p;
}

// The columns of the true run at the times t = 0.0137 + 0.05 k (between the grid rows), plus `offset`.
DataSet Data(const Params& truth, const std::vector<std::string>& columns, double offset = 1e-3) {
  DataSet d;
  d.path = "synthetic";
  for (const auto& c : columns) d.columns.push_back({FindColumn(c), {}, 0});
  std::vector<TrajectoryRow> rows;
  Simulate(truth, [&](const TrajectoryRow& r) { rows.push_back(r); });
  for (double t = 0.0137; t < 2.9; t += 0.05) {
    size_t k = 0;
    while (rows[k + 1].t < t) ++k;
    d.t.push_back(t);
    d.lines.push_back(0);
    for (auto& c : d.columns) {
      const double a = rows[k].*(c.column->field), b = rows[k + 1].*(c.column->field);
      c.values.push_back(a + (b - a) * (t - rows[k].t) / (rows[k + 1].t - rows[k].t) + offset);
      ++c.measured;
    }
  }
  return d;
}

Problem DataProblem(const Params& truth, const std::vector<std::string>& columns, std::vector<Parameter> parameters,
                    double offset = 1e-3) {
  Problem problem;
  problem.data = Data(truth, columns, offset);
  problem.column_sigma.assign(columns.size(), 0.01);
  problem.column_sigma_given.assign(columns.size(), true);
  RunModel run;
  run.name = "study";
  run.base = truth;
  run.compare_data = true;
  problem.runs = {run};
  problem.parameters = std::move(parameters);
  return problem;
}

// Every entry of the exact Jacobian within `rel` of its column's largest entry of the differences.
void ExpectAgree(const Jacobian& exact, const Jacobian& differences, double rel) {
  ASSERT_EQ(exact.matrix.rows(), differences.matrix.rows());
  ASSERT_EQ(exact.matrix.cols(), differences.matrix.cols());
  for (long j = 0; j < exact.matrix.cols(); ++j) {
    const double scale = differences.matrix.col(j).cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0) << "column " << j << " is zero: the test would not see a wrong derivative";
    for (long i = 0; i < exact.matrix.rows(); ++i)
      EXPECT_NEAR(exact.matrix(i, j), differences.matrix(i, j), rel * scale) << "row " << i << ", column " << j;
  }
}

struct Both {
  Jacobian exact, differences;
};

Both Jacobians(const Problem& problem, const std::vector<double>& x) {
  SimulatorPool pool;
  const Evaluator evaluator(problem, {}, pool);
  const Evaluation at = evaluator.Evaluate(x);
  EXPECT_TRUE(at.ok) << at.message;
  FitOptions o;
  o.jacobian = JacobianMethod::kSensitivity;
  Both b{ComputeJacobian(evaluator, x, at, o, 1), {}};
  o.jacobian = JacobianMethod::kDifferences;
  b.differences = ComputeJacobian(evaluator, x, at, o, 1);
  return b;
}

TEST(ExactJacobian, AgreesWithCentralDifferencesOnATrajectoryFit) {
  const Params truth = Case("pid", "constant");
  // Off the truth, so that the residuals are not zero; the friction parameter drives mu_k and mu_s.
  const Problem problem = DataProblem(
      truth, {"phi", "l_m", "u"},
      {Par("mass.J_m", 1.3, 0.5, 3), Par("mass.mu_k", 0.085, 0.0, 0.3, {"mass.mu_k", "mass.mu_s"}),
       Par("mass.l_init", -0.11, -0.3, 0.3), Par("controller.kD", 130, 0, 500),
       Par("controller.kP", 240, 0, 2000, {"controller.kP", "controller.kI"})});
  const Both b = Jacobians(problem, {1.3, 0.085, -0.11, 130, 240});
  EXPECT_EQ(b.exact.method, "sensitivity");
  EXPECT_EQ(b.exact.evaluations, 0);
  EXPECT_EQ(b.exact.differentiated, 1);
  EXPECT_EQ(b.differences.method, "differences");
  EXPECT_EQ(b.differences.evaluations, 10);
  ExpectAgree(b.exact, b.differences, 1e-5);
}

TEST(ExactJacobian, AgreesWithCentralDifferencesOnTargetMetrics) {
  Problem problem;
  RunModel run;
  run.name = "case2.aismc";
  run.base = Case("aismc", "cosine");
  problem.runs = {run};
  for (const char* metric : {"rmse_deg", "effort"}) {
    Target t;
    t.key = std::string("case2.aismc.") + metric;
    t.metric = metric;
    t.value = 1.0;
    t.sigma = 0.1;
    t.sigma_given = true;
    problem.targets.push_back(t);
  }
  problem.parameters = {Par("controller.k1", 15, 1, 50), Par("controller.Gamma", 0.5, 0.01, 5)};
  const Both b = Jacobians(problem, {15, 0.5});
  EXPECT_EQ(b.exact.method, "sensitivity");
  ExpectAgree(b.exact, b.differences, 1e-5);
}

TEST(ExactJacobian, FallsBackToDifferencesWithTheReason) {
  const Params truth = Case("pid", "constant");
  SimulatorPool pool;
  FitOptions o;  // fit.jacobian = auto
  {
    // phi_meas has no derivative: the differences, and why.
    const Problem problem = DataProblem(truth, {"phi", "phi_meas"}, {Par("mass.J_m", 1.3, 0.5, 3)});
    const Evaluator evaluator(problem, {}, pool);
    const Evaluation at = evaluator.Evaluate({1.3});
    ASSERT_TRUE(at.ok) << at.message;
    const Jacobian j = ComputeJacobian(evaluator, {1.3}, at, o, 1);
    EXPECT_EQ(j.method, "differences");
    EXPECT_NE(j.why_differences.find("data column phi_meas has no derivatives"), std::string::npos) << j.why_differences;
    FitOptions strict;
    strict.jacobian = JacobianMethod::kSensitivity;
    try {
      ComputeJacobian(evaluator, {1.3}, at, strict, 1);
      FAIL() << "fit.jacobian = sensitivity accepted a column without derivatives";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("fit.jacobian = sensitivity: data column phi_meas"), std::string::npos)
          << e.what();
    }
  }
  {
    // sensor.noise_std_deg is not a differentiable option.
    const Problem problem = DataProblem(truth, {"phi"}, {Par("sensor.noise_std_deg", 0.2, 0.01, 1)});
    const Evaluator evaluator(problem, {}, pool);
    const Evaluation at = evaluator.Evaluate({0.2});
    ASSERT_TRUE(at.ok) << at.message;
    const Jacobian j = ComputeJacobian(evaluator, {0.2}, at, o, 1);
    EXPECT_EQ(j.method, "differences");
    EXPECT_NE(j.why_differences.find("sensor.noise_std_deg has no derivatives"), std::string::npos) << j.why_differences;
  }
}

// fit.algorithm = levenberg-marquardt on the exact Jacobian: from 20 % off it lands on the truth of
// noise-free data (J_m = 1.25, mu = 0.08, l_init = -0.1, Case 1's PID run), in fewer evaluations than
// BOBYQA needs for the same tolerance; with the truth outside the box it stops on the bound.
TEST(LevenbergMarquardt, LandsOnTheTruthAndStopsOnABound) {
  const Params truth = Case("pid", "constant");
  const Problem problem =
      DataProblem(truth, {"phi", "l_m"},
                  {Par("mass.J_m", 1.5, 0.5, 3), Par("mass.mu_k", 0.096, 0.0, 0.3, {"mass.mu_k", "mass.mu_s"}),
                   Par("mass.l_init", -0.08, -0.3, 0.3)},
                  0.0);
  SimulatorPool pool;
  const Evaluator evaluator(problem, {}, pool);
  FitOptions o;
  o.algorithm = kLevenbergMarquardt;
  const StartResult lm = LocalFit(evaluator, {1.5, 0.096, -0.08}, o);
  EXPECT_NEAR(lm.x[0], 1.25, 1e-6);
  EXPECT_NEAR(lm.x[1], 0.08, 1e-8);
  EXPECT_NEAR(lm.x[2], -0.1, 1e-8);
  EXPECT_TRUE(lm.stop == "XTOL_REACHED" || lm.stop == "FTOL_REACHED") << lm.stop;
  o.algorithm = "LN_BOBYQA";
  const StartResult bobyqa = LocalFit(evaluator, {1.5, 0.096, -0.08}, o);
  EXPECT_LT(lm.cost, 1e-8);
  EXPECT_LT(lm.evaluations, bobyqa.evaluations) << "LM " << lm.evaluations << ", BOBYQA " << bobyqa.evaluations;

  // J_m's truth 1.25 above the box [0.5, 1.1]: the fit ends on the upper bound.
  const Problem boxed = DataProblem(truth, {"phi", "l_m"}, {Par("mass.J_m", 0.8, 0.5, 1.1)}, 0.0);
  const Evaluator on_bound(boxed, {}, pool);
  o.algorithm = kLevenbergMarquardt;
  const StartResult b = LocalFit(on_bound, {0.8}, o);
  EXPECT_EQ(b.x[0], 1.1);
  EXPECT_EQ(b.stop, "XTOL_REACHED");
}

}  // namespace
}  // namespace tra::fit
