// The objective: normalisation by the start, the statistics, the penalty of
// a failed sample, and the real simulations behind it (common random numbers,
// a diverging candidate penalised and recorded, never a crash).
#include "optimize/objective.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "model/options.hpp"
#include "io/study.hpp"
#include "optimize/setup.hpp"
#include "sim/sensitivity.hpp"
#include "sim/simulator.hpp"
#include "synthetic.hpp"

#ifndef TRA_SOURCE_DIR
#define TRA_SOURCE_DIR "."
#endif

namespace tra::optimize {
namespace {

using testing::Bowl;
using testing::TwoGainProblem;

// Case 1 and case 2 shortened to `t_end` seconds, AISMC gains `params`.
Problem ShortCases(double t_end, long seeds, const std::vector<std::string>& params, OptimizeOptions o = {}) {
  Setup s;
  o.seeds = seeds;
  o.params = params;
  s.options = o;
  s.scenario_files = {TRA_SOURCE_DIR "/studies/case1.ini", TRA_SOURCE_DIR "/studies/case2.ini"};
  s.model_overrides = {{"sim.t_end", FormatDouble(t_end)}};
  return LoadProblem(s);
}

TEST(Objective, StartCostsTheSumOfTheWeightsWithTheMean) {
  const Problem problem = TwoGainProblem(3);
  OptimizeOptions o;
  o.w_rmse = 2;
  o.w_effort = 0.5;
  o.w_tv = 0.25;
  Objective objective(problem, MakeObjectiveSpec(o, problem), Bowl(problem), 1);
  const Evaluation start = objective.EvaluateStart();
  EXPECT_NEAR(start.J, 2.75, 1e-14);
  // Per-scenario normalisers: the start's mean over the scenario's seeds.
  // rmse = scale * 6 with scale = 1 + 0.5 s + 0.1 k: scenario a: 6 * 1.1, b: 6 * 1.6.
  EXPECT_NEAR(objective.normalizers().rmse[0], 6.6, 1e-12);
  EXPECT_NEAR(objective.normalizers().rmse[1], 9.6, 1e-12);
}

TEST(Objective, SetNormalisationUsesOneDivisorForAllScenarios) {
  const Problem problem = TwoGainProblem(2);
  OptimizeOptions o;
  o.normalize = Normalization::kSet;
  Objective objective(problem, MakeObjectiveSpec(o, problem), Bowl(problem), 1);
  objective.EvaluateStart();
  // scales 1, 1.1, 1.5, 1.6: mean 1.3, times 6.
  EXPECT_NEAR(objective.normalizers().rmse[0], 7.8, 1e-12);
  EXPECT_EQ(objective.normalizers().rmse[0], objective.normalizers().rmse[1]);
}

TEST(Objective, AZeroNormaliserOfAWeightedTermIsRefusedNamingTheWeight) {
  const Problem problem = TwoGainProblem();
  const SampleFunction bowl = Bowl(problem);
  SampleFunction no_tv = [bowl](const std::vector<double>& x, long s, int w) {
    SampleOutcome o = bowl(x, s, w);
    o.metrics.tv_u = 0;
    return o;
  };
  OptimizeOptions o;
  o.w_tv = 1;
  Objective objective(problem, MakeObjectiveSpec(o, problem), no_tv, 1);
  try {
    objective.EvaluateStart();
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("optimize.w_tv"), std::string::npos) << e.what();
  }
}

// The bowl's tv_u is 1 in every sample: max_tv_u = 0.25 is violated by
// (1 - 0.25) / max(0.25, 1) = 0.75 in each scenario, max_tv_u = 2 met by (1 - 2) / 2.
TEST(Objective, MaxTvUIsAPerScenarioConstraintOnTheLargestTv) {
  const Problem problem = TwoGainProblem();
  OptimizeOptions o;
  o.max_tv_u = 0.25;
  Objective objective(problem, MakeObjectiveSpec(o, problem), Bowl(problem), 1);
  ASSERT_EQ(objective.spec().constraints.size(), 2u);
  EXPECT_EQ(objective.spec().constraints[0].name, "max_tv_u[a]");
  const Evaluation e = objective.EvaluateStart();
  EXPECT_DOUBLE_EQ(e.constraints[0], 0.75);
  EXPECT_DOUBLE_EQ(e.constraints[1], 0.75);
  EXPECT_FALSE(e.feasible);
  o.max_tv_u = 2;
  objective.set_spec(MakeObjectiveSpec(o, problem));
  const Evaluation f = objective.Evaluate(problem.start);
  EXPECT_DOUBLE_EQ(f.constraints[0], -0.5);
  EXPECT_TRUE(f.feasible);
}

TEST(Objective, AFailingStartCannotNormalise) {
  const Problem problem = TwoGainProblem();
  SampleFunction fail = [](const std::vector<double>&, long, int) {
    SampleOutcome o;
    o.status = Status::kSolverFailure;
    o.message = "boom";
    return o;
  };
  Objective objective(problem, MakeObjectiveSpec(OptimizeOptions{}, problem), fail, 1);
  EXPECT_THROW(objective.EvaluateStart(), StartFailure);
}

TEST(Objective, PointsOutsideTheBoundsAreNotSimulated) {
  const Problem problem = TwoGainProblem();
  long calls = 0;
  Objective objective(problem, MakeObjectiveSpec(OptimizeOptions{}, problem), testing::Counting{Bowl(problem), &calls},
                      1);
  objective.EvaluateStart();
  calls = 0;
  const Evaluation e = objective.Evaluate({11.0, 5.0});
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(e.failed, problem.samples());
  EXPECT_EQ(e.samples[0].status, Status::kOutOfBounds);
  EXPECT_EQ(e.J, 1000.0);
}

TEST(Simulations, CommonRandomNumbersMakeJADeterministicFunctionOfTheGains) {
  const Problem problem = ShortCases(0.5, 2, {"k1", "k2"});
  ASSERT_EQ(problem.samples(), 4);
  // Samples scenario-major, seed-minor: both files have sensor.seed = 1, so
  // the seeds are 1, 2, 1, 2.
  const std::uint64_t seeds[] = {1, 2, 1, 2};
  for (long s = 0; s < 4; ++s) EXPECT_EQ(problem.SeedOf(s), seeds[s]) << s;
  ASSERT_EQ(problem.start, (std::vector<double>{15.0, 40.0})) << "the files' k1 and k2";
  Objective objective(problem, MakeObjectiveSpec(OptimizeOptions{}, problem), SimulationSamples(problem, 1), 1);
  const Evaluation start = objective.EvaluateStart();
  const Evaluation a = objective.Evaluate({20.0, 60.0});
  EXPECT_NE(a.J, start.J);
  // Common random numbers: sample s of every candidate is the simulation of
  // its scenario with the candidate's gains and noise seed seeds[s], whatever
  // the candidate, so the start and the candidate are compared on equal noise.
  Simulator simulator;
  for (long s = 0; s < 4; ++s) {
    SCOPED_TRACE("sample " + std::to_string(s));
    for (const Evaluation* e : {&start, &a}) {
      Params p = problem.scenarios[static_cast<size_t>(s / 2)].params;
      p.controller.k1 = e == &a ? 20.0 : 15.0;
      p.controller.k2 = e == &a ? 60.0 : 40.0;
      p.sensor.seed = seeds[s];
      const SimResult direct = simulator.Run(p);
      ASSERT_TRUE(direct.ok()) << direct.message;
      EXPECT_EQ(e->samples[static_cast<size_t>(s)].metrics.rmse_rad, direct.metrics.rmse_rad);
      EXPECT_EQ(e->samples[static_cast<size_t>(s)].metrics.effort, direct.metrics.effort);
    }
  }
  // So J depends on the gains alone: another objective on two threads, asked
  // for other points first, gives the same J bit for bit.
  Objective other(problem, MakeObjectiveSpec(OptimizeOptions{}, problem), SimulationSamples(problem, 2), 2);
  other.EvaluateStart();
  const Evaluation before = other.Evaluate({10.0, 30.0});
  EXPECT_NE(before.J, a.J);
  EXPECT_EQ(other.Evaluate({20.0, 60.0}).J, a.J);
  // Different seeds give different noise, so different metrics.
  EXPECT_NE(a.samples[0].metrics.rmse_rad, a.samples[1].metrics.rmse_rad);
}

TEST(Simulations, AGainBeyondItsSanityBoundIsRefusedBeforeAnySimulation) {
  // C = 1.7e308 used to overflow C sw(s) / l to infinity in the simulation
  // (status non_finite); the gains' bound (|gain| <= 1e9) now refuses it first.
  OptimizeOptions o;
  o.upper["C"] = 1.7e308;
  try {
    ShortCases(0.3, 1, {"C", "Gamma"}, o);
    ADD_FAILURE() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("controller.C must be <= 1000000000, is 1.7e+308"), std::string::npos)
        << e.what();
  }
}

// The exact gradient of J (for LD_* algorithms): its J is Evaluate's bit for bit (the runs with
// derivatives are the plain runs), and each component agrees with a central difference of J computed
// here; samples that are not the problem's simulations have none and say why.
TEST(Gradient, ExactGradientAgreesWithCentralDifferencesOfJ) {
  OptimizeOptions o;
  o.w_tv = 0.1;
  o.w_effort = 0.2;
  const Problem problem = ShortCases(2.0, 2, {"k1", "k2", "C", "Gamma"}, o);
  Objective objective(problem, MakeObjectiveSpec(o, problem), SimulationSamples(problem, 2), 2);
  objective.EvaluateStart();
  const std::vector<double> x = {17.0, 55.0, 12.0, 0.8};
  EXPECT_FALSE(objective.EvaluateWithGradient(x).ok) << "not allowed: the samples could be another function";
  objective.AllowExactGradient(true);
  const GradientEvaluation g = objective.EvaluateWithGradient(x);
  ASSERT_TRUE(g.ok) << g.why;
  EXPECT_EQ(g.at.J, objective.Evaluate(x).J);
  ASSERT_EQ(g.gradient.size(), 4u);
  for (size_t j = 0; j < 4; ++j) {
    const double h = 1e-6 * x[j];
    std::vector<double> lo = x, hi = x;
    lo[j] -= h;
    hi[j] += h;
    const double fd = (objective.Evaluate(hi).J - objective.Evaluate(lo).J) / (2 * h);
    EXPECT_NEAR(g.gradient[j], fd, 1e-6 * std::fabs(fd) + 1e-9) << "gain " << j;
    EXPECT_NE(fd, 0) << "a zero component would not test the derivative";
  }
  EXPECT_EQ(objective.WhyNoExactGradient(), "");
}


// Central differences of J and of every constraint computed here: h = 1e-6 x_j on both sides.
std::vector<double> Differences(const Objective& objective, const std::vector<double>& x, size_t j) {
  const double h = 1e-6 * x[j];
  std::vector<double> lo = x, hi = x;
  lo[j] -= h;
  hi[j] += h;
  const Evaluation up = objective.Evaluate(hi), down = objective.Evaluate(lo);
  std::vector<double> d = {(up.J - down.J) / (2 * h)};
  for (size_t c = 0; c < up.constraints.size(); ++c) d.push_back((up.constraints[c] - down.constraints[c]) / (2 * h));
  return d;
}

// Each constraint's gradient from the runs of J's (a max over a scenario's seeds: the seed that attains
// it; a mean over the set: the mean of the samples') agrees with central differences of the constraint;
// a tie of the max and the margins have none and say why.
TEST(Gradient, ConstraintGradientsAgreeWithCentralDifferences) {
  OptimizeOptions o;
  o.w_tv = 0.1;
  o.max_abs_u = 20;
  o.max_tv_u = 3000;
  o.max_mean_effort = 100;
  o.max_overshoot_pct = 50;
  o.min_phase_margin_deg = 30;
  const Problem problem = ShortCases(2.0, 2, {"k1", "k2", "C", "Gamma"}, o);
  Objective objective(problem, MakeObjectiveSpec(o, problem), SimulationSamples(problem, 2), 2);
  objective.AllowExactGradient(true);
  objective.EvaluateStart();
  const std::vector<double> x = {17.0, 55.0, 12.0, 0.8};
  const GradientEvaluation g = objective.EvaluateWithGradient(x);
  ASSERT_TRUE(g.ok) << g.why;
  const auto& specs = objective.spec().constraints;
  ASSERT_EQ(g.constraint_gradients.size(), specs.size());
  std::vector<std::vector<double>> fd;
  for (size_t j = 0; j < x.size(); ++j) fd.push_back(Differences(objective, x, j));
  long exact = 0;
  for (size_t c = 0; c < specs.size(); ++c) {
    if (specs[c].kind == ConstraintSpec::Kind::kPhaseMargin) {
      EXPECT_TRUE(g.constraint_gradients[c].empty());
      EXPECT_NE(g.constraint_why[c].find("a margin of the linearised loop"), std::string::npos) << g.constraint_why[c];
      continue;
    }
    if (specs[c].kind == ConstraintSpec::Kind::kOvershoot) {
      // In 2 s neither seed of case 1 overshoots yet: both attain the max, 0, a tie without a derivative.
      EXPECT_TRUE(g.constraint_gradients[c].empty());
      EXPECT_NE(g.constraint_why[c].find("two samples attain the max (0)"), std::string::npos) << g.constraint_why[c];
      continue;
    }
    ASSERT_EQ(g.constraint_gradients[c].size(), x.size()) << specs[c].name << ": " << g.constraint_why[c];
    ++exact;
    double scale = 0;
    for (size_t j = 0; j < x.size(); ++j) scale = std::max(scale, std::fabs(fd[j][c + 1]));
    EXPECT_GT(scale, 0) << specs[c].name << ": a zero gradient would not test the derivative";
    for (size_t j = 0; j < x.size(); ++j)
      EXPECT_NEAR(g.constraint_gradients[c][j], fd[j][c + 1], 1e-6 * scale) << specs[c].name << " gain " << j;
  }
  EXPECT_EQ(exact, 5) << "max_abs_u and max_tv_u in two scenarios, the mean effort";
  // CentralDifferences gives the same J difference as CentralDifference, with the constraints' beside it.
  long evaluations = 0;
  const std::vector<double> both = objective.CentralDifferences(x, 0, nullptr, &evaluations);
  EXPECT_EQ(evaluations, 2);
  EXPECT_EQ(both.size(), 1 + specs.size());
  EXPECT_EQ(both[0], objective.CentralDifference(x, 0));
}

// A known point (cached, a checkpoint's answer) is not simulated again: only the runs with derivatives,
// whose metrics must be the known ones bit for bit; a known sample that differs is caught, no gradient.
TEST(Gradient, AKnownPointIsOnlyDifferentiated) {
  OptimizeOptions o;
  o.w_effort = 0.2;
  const Problem problem = ShortCases(1.0, 2, {"k1", "C"}, o);
  Objective objective(problem, MakeObjectiveSpec(o, problem), SimulationSamples(problem, 2), 2);
  objective.AllowExactGradient(true);
  objective.EvaluateStart();
  const std::vector<double> x = {17.0, 12.0};
  const GradientEvaluation fresh = objective.EvaluateWithGradient(x);
  ASSERT_TRUE(fresh.ok) << fresh.why;
  EXPECT_EQ(fresh.simulations, 0) << "dopri5: the runs with derivatives are the plain runs";
  EXPECT_EQ(fresh.differentiated, problem.samples());
  const Evaluation plain = objective.Evaluate(x);
  const GradientEvaluation known = objective.EvaluateWithGradient(x, &plain.samples);
  ASSERT_TRUE(known.ok) << known.why;
  EXPECT_EQ(known.simulations, 0);
  EXPECT_EQ(known.differentiated, problem.samples());
  EXPECT_EQ(known.at.J, plain.J);
  EXPECT_EQ(known.gradient, fresh.gradient);
  std::vector<SampleOutcome> altered = plain.samples;
  altered[1].metrics.effort = std::nextafter(altered[1].metrics.effort, 1e300);
  const GradientEvaluation caught = objective.EvaluateWithGradient(x, &altered);
  EXPECT_FALSE(caught.ok);
  EXPECT_NE(caught.why.find("sample 1: the run with derivatives differs from the plain run"), std::string::npos)
      << caught.why;
}

// The bits of a double: equal bits, not equal values (NaN != NaN, -0.0 == 0.0).
std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

std::vector<std::uint64_t> Bits(const std::vector<double>& v) {
  std::vector<std::uint64_t> out;
  for (double x : v) out.push_back(Bits(x));
  return out;
}

// What MPI ranks exchange for a run with derivatives: every field back bit for bit, after an outcome in the
// same record and for an empty Sensitivity; a record cut anywhere short is refused, never read as another.
TEST(Gradient, ARunsDerivativesCrossBetweenRanksBitForBit) {
  double payload_nan;
  const std::uint64_t payload = 0x7ff8000000000123ULL;  // a quiet NaN with a payload
  std::memcpy(&payload_nan, &payload, sizeof payload_nan);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  Sensitivity s;
  s.options = {"controller.k1", "", "controller.Gamma"};
  s.obstruction = {-0.0, "sat", "u reaches the saturation with a nonzero slope"};
  s.gradient["rmse_rad"] = {nan, -0.0, 4.9e-324};
  s.gradient["effort"] = {};
  s.gradient["tv_u"] = {-inf, payload_nan, 1.0 / 3.0};
  s.metric_status["max_abs_u"] = "two samples of |u| tie at the max";
  s.metric_status[""] = "";
  s.event_time = {{0.125, "mass", {-0.0, nan, 2.5}}, {nan, "", {}}};
  s.plain_values = false;  // the default is true
  SampleOutcome o;
  o.status = Status::kOk;
  o.metrics.rmse_rad = 0.25;
  std::string bytes;
  AppendOutcome(bytes, o);
  const size_t sensitivity_at = bytes.size();
  AppendSensitivity(bytes, s);
  const size_t empty_at = bytes.size();
  AppendSensitivity(bytes, Sensitivity{});

  size_t at = 0;
  EXPECT_EQ(Bits(ReadOutcome(bytes, at).metrics.rmse_rad), Bits(0.25));
  ASSERT_EQ(at, sensitivity_at);
  const Sensitivity r = ReadSensitivity(bytes, at);
  ASSERT_EQ(at, empty_at);
  EXPECT_EQ(r.options, s.options);
  EXPECT_EQ(Bits(r.obstruction.t), Bits(-0.0));
  EXPECT_EQ(r.obstruction.kind, "sat");
  EXPECT_EQ(r.obstruction.reason, s.obstruction.reason);
  ASSERT_EQ(r.gradient.size(), 3u);
  for (const auto& [metric, d] : s.gradient) {
    ASSERT_EQ(r.gradient.count(metric), 1u) << metric;
    EXPECT_EQ(Bits(r.gradient.at(metric)), Bits(d)) << metric;
  }
  EXPECT_EQ(Bits(r.gradient.at("tv_u")[1]), payload);
  EXPECT_EQ(r.metric_status, s.metric_status);
  ASSERT_EQ(r.event_time.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(Bits(r.event_time[k].t), Bits(s.event_time[k].t)) << k;
    EXPECT_EQ(r.event_time[k].kind, s.event_time[k].kind) << k;
    EXPECT_EQ(Bits(r.event_time[k].dt), Bits(s.event_time[k].dt)) << k;
  }
  EXPECT_EQ(r.Status(), s.Status());
  EXPECT_FALSE(r.plain_values);

  const Sensitivity e = ReadSensitivity(bytes, at);
  EXPECT_EQ(at, bytes.size());
  EXPECT_TRUE(e.options.empty());
  EXPECT_FALSE(e.obstruction.found());
  EXPECT_TRUE(std::isnan(e.obstruction.t));
  EXPECT_TRUE(e.gradient.empty());
  EXPECT_TRUE(e.metric_status.empty());
  EXPECT_TRUE(e.event_time.empty());
  EXPECT_TRUE(e.plain_values);

  const std::string one = bytes.substr(sensitivity_at, empty_at - sensitivity_at);
  for (size_t cut = 0; cut < one.size(); ++cut) {
    size_t from = 0;
    EXPECT_THROW(ReadSensitivity(one.substr(0, cut), from), std::runtime_error) << "cut at byte " << cut;
  }
}

}  // namespace
}  // namespace tra::optimize
