// Whole fits on synthetic data: a parameter the data cannot see (mu_k of a
// mass stuck at its stop) is flagged, not returned with a tiny interval; an
// enumerated choice (the sign of phi(0)) is found by comparing the
// combinations' costs; several starts give the same optimum from either
// thread count.
#include "fit/run.hpp"

#include <gtest/gtest.h>

#include "base/number.hpp"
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
  const Analysis& a = outcome.Best().analysis;
  ASSERT_EQ(a.parameters.size(), 2u);
  EXPECT_FALSE(a.parameters[1].identifiable) << "mu_k: interval [" << a.parameters[1].lower95 << ", "
                                             << a.parameters[1].upper95 << "]";
  EXPECT_NE(a.parameters[1].reason.find("fit.svd_tol"), std::string::npos) << a.parameters[1].reason;
  EXPECT_TRUE(std::isnan(a.parameters[1].lower95));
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
  const ParameterStats& j_m = outcome.Best().analysis.parameters[0];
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

}  // namespace
}  // namespace tra::fit
