// Whole fits on synthetic data: a parameter the data cannot see (mu_k of a
// mass stuck at its stop) is flagged, not returned with a tiny interval; an
// enumerated choice (the sign of phi(0)) is found by comparing the
// combinations' costs; several starts give the same optimum from either
// thread count; a parameter whose sign the data do not fix gives two minima
// and "not unique"; and Case 2's PID trajectory, where one start stops short
// of the truth, is fitted to the truth at the defaults.
#include "fit/run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "base/number.hpp"
#include "fit/evaluate.hpp"
#include "io/study.hpp"
#include "model/noise.hpp"
#include "model/options.hpp"
#include "sim/simulator.hpp"

namespace tra::fit {
namespace {

constexpr double kSigma = 0.002;  // rad

Params Truth(const std::vector<std::pair<std::string, std::string>>& options) {
  Params p;
  for (const auto& [k, v] : {std::pair<std::string, std::string>{"controller.type", "pid"},
                             {"sim.t_end", "1"}, {"sim.method", "dopri5"}})
    SetOption(p, k, v);
  for (const auto& [k, v] : options) SetOption(p, k, v);
  p.Validate();
  return p;
}

// phi every 10 ms of the true run, plus white noise of kSigma.
DataSet PhiData(const Params& truth, std::uint64_t seed) {
  DataSet d;
  d.path = "synthetic";
  d.columns = {{FindColumn("phi"), {}, 0}};
  NormalStream noise(seed);
  long k = 0;
  Simulate(truth, [&](const TrajectoryRow& r) {
    if (k++ % 10 != 0) return;
    d.t.push_back(r.t);
    d.lines.push_back(0);
    d.columns[0].values.push_back(r.phi + kSigma * noise.Next());
  });
  d.columns[0].measured = static_cast<long>(d.t.size());
  return d;
}

Parameter Par(const std::string& option, double start, double lo, double hi) {
  Parameter p;
  p.name = option;
  p.options = {option};
  p.start = start;
  p.lower = lo;
  p.upper = hi;
  return p;
}

// A problem whose study is `truth` with the parameters at their starts.
Problem PhiProblem(const Params& truth, const std::vector<Parameter>& parameters, std::uint64_t seed) {
  Problem problem;
  problem.data = PhiData(truth, seed);
  problem.column_sigma = {kSigma};
  problem.column_sigma_given = {true};
  RunModel run;
  run.name = "study";
  run.base = truth;
  run.compare_data = true;
  for (const Parameter& p : parameters) SetOption(run.base, p.name, FormatDouble(p.start));
  problem.runs = {run};
  problem.parameters = parameters;
  return problem;
}

TEST(RunFit, MuOfAMassStuckAtItsStopIsFlaggedNotGivenATinyInterval) {
  // The mass starts at the -l_max stop and phi stays below zero: it never
  // breaks away (that needs phi > atan(mu_s)), so mu_k enters nothing.
  const Params truth = Truth({{"mass.l_init", "-0.5"}});
  const Problem problem =
      PhiProblem(truth, {Par("mass.J_m", 1.5, 0.8, 2.5), Par("mass.mu_k", 0.05, 0.0, 0.08)}, 7);
  FitOptions o;
  o.threads = 2;
  const FitOutcome outcome = RunFit(problem, o);
  const Analysis& a = outcome.Best().Best().analysis;
  ASSERT_EQ(a.parameters.size(), 2u);
  EXPECT_FALSE(a.parameters[1].identifiable) << "mu_k: interval [" << a.parameters[1].lower95 << ", "
                                             << a.parameters[1].upper95 << "]";
  EXPECT_NE(a.parameters[1].reason.find("fit.svd_tol"), std::string::npos) << a.parameters[1].reason;
  // Its profile (the other re-minimised) stays flat to both bounds: open, the interval is the box.
  EXPECT_EQ(a.parameters[1].method, "profile");
  EXPECT_FALSE(a.parameters[1].profile.lower.closed);
  EXPECT_FALSE(a.parameters[1].profile.upper.closed);
  EXPECT_EQ(a.parameters[1].lower95, 0.0);
  EXPECT_EQ(a.parameters[1].upper95, 0.08);
  EXPECT_EQ(a.rank, 1);
  ASSERT_TRUE(a.parameters[0].identifiable) << a.parameters[0].reason;
  EXPECT_LE(a.parameters[0].lower95, 1.25);
  EXPECT_GE(a.parameters[0].upper95, 1.25);
  EXPECT_LT(a.parameters[0].upper95 - a.parameters[0].lower95, 0.1) << "J_m is well determined";
}

TEST(RunFit, TheEnumeratedSignOfPhi0IsTheCombinationWithTheLowestCost) {
  const Params truth = Truth({{"sim.phi0_deg", "10"}});
  Problem problem = PhiProblem(truth, {Par("mass.J_m", 1.6, 0.8, 2.5)}, 11);
  SetOption(problem.runs[0].base, "sim.phi0_deg", "-10");  // the study's sign is the wrong one
  problem.enumerated = {{"sim.phi0_deg", {"-10", "10"}}};
  FitOptions o;
  o.threads = 2;
  const FitOutcome outcome = RunFit(problem, o);
  ASSERT_EQ(outcome.combinations.size(), 2u);
  EXPECT_EQ(outcome.best, 1);
  EXPECT_EQ(outcome.Best().assignment, (Assignment{{"sim.phi0_deg", "10"}}));
  EXPECT_GT(outcome.combinations[0].cost(), 10 * outcome.combinations[1].cost());
  const ParameterStats& j_m = outcome.Best().Best().analysis.parameters[0];
  EXPECT_LE(j_m.lower95, 1.25);
  EXPECT_GE(j_m.upper95, 1.25);
}

TEST(RunFit, ManyStartsGiveTheSameResultOnOneOrTwoThreads) {
  const Params truth = Truth({});
  Parameter mu = Par("mass.mu_k", 0.06, 0.02, 0.2);
  mu.options = {"mass.mu_k", "mass.mu_s"};
  Problem problem = PhiProblem(truth, {Par("mass.J_m", 2.0, 0.8, 2.5), mu}, 3);
  SetOption(problem.runs[0].base, "mass.mu_s", "0.06");
  FitOptions o;
  o.starts = 3;
  o.threads = 1;
  const FitOutcome one = RunFit(problem, o);
  o.threads = 2;
  const FitOutcome two = RunFit(problem, o);
  ASSERT_EQ(one.Best().starts.size(), 3u);
  for (size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(one.Best().starts[s].x, two.Best().starts[s].x) << "start " << s;
    EXPECT_EQ(one.Best().starts[s].evaluations, two.Best().starts[s].evaluations);
  }
  // Every start reaches the same minimum (to the stopping tolerance).
  for (const StartResult& s : one.Best().starts) EXPECT_NEAR(s.cost, one.Best().cost(), 1e-6 * one.Best().cost());
  EXPECT_EQ(one.Best().starts[1].start, (std::vector<double>{0.8 + 0.5 * (2.5 - 0.8), 0.02 + 0.5 * (0.2 - 0.02)}))
      << "the second start is the centre of the box (Sobol point 1)";
}

// The loop is mirror-symmetric about phi = 0 (reference 0, the mass centred
// and at rest, no sensor noise, Coulomb friction): phi(0) = +a and -a give
// mirrored runs with the same RMSE. Fitting phi(0) to an RMSE alone has two
// minima, +-a, with the same chi2 (0): the default starts find both and the
// fit says it is not unique, giving both.
TEST(RunFit, ASignTheDataDoNotFixGivesTwoMinimaAndNotUnique) {
  const Params truth = Truth({{"mass.l_init", "0"}, {"sensor.noise_std_deg", "0"}, {"reference.type", "constant"},
                              {"reference.value_deg", "0"}, {"sim.phi0_deg", "8"}});
  Problem problem;
  RunModel run;
  run.name = "study";
  run.base = truth;
  SetOption(run.base, "sim.phi0_deg", "5");
  problem.runs = {run};
  problem.parameters = {Par("sim.phi0_deg", 5, -15, 15)};
  Target target;
  target.key = "study.pid.rmse_deg";
  target.metric = "rmse_deg";
  target.sigma = 0.01;
  target.sigma_given = true;
  problem.targets = {target};
  // The target's value: the true run's RMSE (with the value 0, the residual is simulated / sigma).
  SimulatorPool pool;
  const Evaluation e = Evaluator(problem, {}, pool).Evaluate({8.0});
  ASSERT_TRUE(e.ok) << e.message;
  problem.targets[0].value = e.simulated[0];
  ASSERT_GT(problem.targets[0].value, 0.5) << "an RMSE that depends on phi(0)";
  FitOptions o;
  o.threads = 2;
  const FitOutcome outcome = RunFit(problem, o);
  const CombinationFit& fit = outcome.Best();
  ASSERT_GE(fit.minima.size(), 2u) << "both signs found";
  std::vector<double> ends;
  for (const Minimum& m : fit.minima)
    if (m.cost() < 1) ends.push_back(m.x[0]);
  ASSERT_EQ(ends.size(), 2u);
  std::sort(ends.begin(), ends.end());
  EXPECT_NEAR(ends[0], -8, 0.01);
  EXPECT_NEAR(ends[1], 8, 0.01);
  EXPECT_FALSE(outcome.uniqueness.unique);
  ASSERT_EQ(outcome.uniqueness.rivals.size(), 1u);
  EXPECT_LT(outcome.uniqueness.rivals[0].scaled, kChi2One95);
  // Each lies outside the other's interval.
  for (size_t m = 0; m < 2; ++m) {
    const ParameterStats& s = fit.minima[m].analysis.parameters[0];
    const double other = fit.minima[1 - m].x[0];
    EXPECT_TRUE(other < s.gn_lower95 || other > s.gn_upper95) << other << " in [" << s.gn_lower95 << ", "
                                                              << s.gn_upper95 << "]";
  }
  // From the study's value alone (phi(0) = 5) the fit finds +8 only and cannot tell it is not unique.
  o.starts = 1;
  const FitOutcome one = RunFit(problem, o);
  EXPECT_NEAR(one.Best().x()[0], 8, 0.01);
  EXPECT_TRUE(one.uniqueness.unique) << "one start sees one minimum";
}

// Case 2's PID run with J_m = 0.7 and mu_k = 0.02 (the study's 1.25 and 0.08):
// phi, phi_dot, l_m and l_m_dot every 50 ms, noise-free (sigma estimated).
// From the study's values alone the fit stops at a local minimum near
// J_m = 0.95 whose 95 % interval is far from the truth (measured:
// J_m = 0.946 [0.940, 0.953], mu_k = 0.049); at the defaults it finds the truth.
TEST(RunFit, Case2PidFromOneStartStopsShortOfTheTruthTheDefaultsFindIt) {
  Params truth = LoadStudyFile(std::string(TRA_SOURCE_DIR) + "/studies/case2.ini");
  SetOption(truth, "controller.type", "pid");
  Params start = truth;
  SetOption(truth, "mass.J_m", "0.7");
  SetOption(truth, "mass.mu_k", "0.02");
  DataSet d;
  d.path = "synthetic";
  for (const char* c : {"phi", "phi_dot", "l_m", "l_m_dot"}) d.columns.push_back({FindColumn(c), {}, 0});
  long k = 0;
  ASSERT_TRUE(Simulate(truth, [&](const TrajectoryRow& r) {
                if (k++ % 50 != 0) return;
                d.t.push_back(r.t);
                d.lines.push_back(0);
                for (DataColumn& c : d.columns) c.values.push_back(r.*(c.column->field));
              }).ok());
  for (DataColumn& c : d.columns) c.measured = static_cast<long>(c.values.size());
  Problem problem;
  problem.data = d;
  problem.column_sigma.assign(4, 1.0);
  problem.column_sigma_given.assign(4, false);
  RunModel run;
  run.name = "study";
  run.base = start;
  run.compare_data = true;
  problem.runs = {run};
  problem.parameters = {Par("mass.J_m", 1.25, 0.5, 3), Par("mass.mu_k", 0.08, 0, 0.08)};
  FitOptions o;
  o.threads = 2;
  o.starts = 1;
  const FitOutcome one = RunFit(problem, o);
  const ParameterStats& j_one = one.Best().Best().analysis.parameters[0];
  EXPECT_GT(std::fabs(j_one.value - 0.7), 0.1) << "one start: a local minimum";
  EXPECT_FALSE(j_one.lower95 <= 0.7 && 0.7 <= j_one.upper95)
      << "one start: [" << j_one.lower95 << ", " << j_one.upper95 << "]";
  o.starts = FitOptions().starts;
  const FitOutcome defaults = RunFit(problem, o);
  const std::vector<double>& x = defaults.Best().x();
  EXPECT_NEAR(x[0], 0.7, 1e-4);
  EXPECT_NEAR(x[1], 0.02, 1e-5);
  EXPECT_TRUE(defaults.uniqueness.unique) << "every other minimum explains the data far worse";
}

}  // namespace
}  // namespace tra::fit
