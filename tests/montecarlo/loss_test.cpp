// Loss of control, docs/model.md section 11: a sustained departure (the
// smallest |phi - phi_d| over the last mc.loss_window seconds above
// mc.loss_band_deg), checked on constructed runs whose answer is known by
// construction: a large transient that recovers is kept, a roll that has
// gone and stays gone is lost, a slow drift is decided by where it ends,
// a fault is neither.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "base/errors.hpp"
#include "model/plant.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/sampler.hpp"
#include "sim/simulator.hpp"

namespace tra::montecarlo {
namespace {

constexpr double kTEnd = 10, kDt = 1e-3;

// A completed run of 10 s at 1 kHz whose tracking error is e_deg(t): its
// departure through the monitor, as the Monte Carlo runs compute it.
Outcome RunWithError(const std::function<double(double)>& e_deg, double window = 2) {
  DepartureMonitor monitor(kTEnd, window);
  for (long k = 0; k <= 10000; ++k) {
    const double t = static_cast<double>(k) * kDt;
    monitor.Add(t, DegToRad(e_deg(t)));
  }
  Outcome o;
  o.status = Status::kOk;
  o.metrics.fill(1.0);
  o.metrics[kDepartureDeg] = monitor.departure_deg();
  return o;
}

// The same minimum by brute force over the rows with t >= t_end - window.
double BruteDeparture(const std::function<double(double)>& e_deg, double window = 2) {
  double m = INFINITY;
  for (long k = 0; k <= 10000; ++k) {
    const double t = static_cast<double>(k) * kDt;
    if (k >= 10000 - static_cast<long>(std::lround(window / kDt))) m = std::fmin(m, std::fabs(e_deg(t)));
  }
  return m;
}

Study DefaultStudy() {
  Study s;
  s.mc.controllers = {ControllerType::kPid};
  return s;
}

TEST(LossOfControl, TheDefaultsAreAWindowOfTwoSecondsAndABandOfFiveDegrees) {
  const Study s = DefaultStudy();
  EXPECT_EQ(s.mc.loss_window, 2.0);
  EXPECT_EQ(s.mc.loss_band_deg, 5.0);
}

TEST(LossOfControl, ConstructedRunsAreClassifiedByTheirSustainedDeparture) {
  const Study study = DefaultStudy();
  struct Case {
    const char* what;
    std::function<double(double)> e;
    bool lost;
  };
  const std::vector<Case> cases = {
      // 40 deg at t = 3 s, back to 0.3 deg long before the last 2 s: kept.
      {"a large transient that recovers", [](double t) { return 40 * std::exp(-(t - 3) * (t - 3) / 0.1) + 0.3; }, false},
      // The roll goes to 60 deg from t = 4 s on and stays there: lost.
      {"a sustained departure", [](double t) { return t < 4 ? 15 * t : 60.0; }, true},
      // A drift that levels off: at t = 8 s (the start of the window, where it is smallest) 4.99 deg.
      {"a drift ending just inside", [](double t) { return 4.99 * (1 - std::exp(-t)) / (1 - std::exp(-8.0)); }, false},
      {"a drift ending just outside", [](double t) { return 5.01 * (1 - std::exp(-t)) / (1 - std::exp(-8.0)); }, true},
      // A run that oscillates +-30 deg around the reference crosses it in the window: kept by the rule.
      {"an oscillation through the reference", [](double t) { return 30 * std::sin(2 * kPi * t); }, false},
      // Far off until 8.5 s, then back within the band: kept.
      {"a late recovery", [](double t) { return t < 8.5 ? 50.0 : 1.0; }, false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const Outcome o = RunWithError(c.e);
    EXPECT_NEAR(o.metrics[kDepartureDeg], BruteDeparture(c.e), 1e-9);
    EXPECT_EQ(LostControl(study, o), c.lost);
    RunRecord r;
    r.outcomes = {o};
    const std::string row = RunsCsvRows(study, r);
    EXPECT_NE(row.find(std::string(",ok,0,") + (c.lost ? "1," : "0,")), std::string::npos) << row;
  }
}

TEST(LossOfControl, OnlyTheRowsOfTheLastWindowCount) {
  const auto step_at_8 = [](double t) { return t < 8 ? 0.0 : 10.0; };  // on the reference until t = 8 s
  EXPECT_NEAR(RunWithError(step_at_8, 2).metrics[kDepartureDeg], 10.0, 1e-12);  // t = 8 is the window's first row
  EXPECT_NEAR(RunWithError(step_at_8, 2.001).metrics[kDepartureDeg], 0.0, 1e-12);
  EXPECT_TRUE(LostControl(10.0, 5.0));
  EXPECT_FALSE(LostControl(5.0, 5.0));  // at the band: not above it
  EXPECT_FALSE(LostControl(kNaN, 5.0));
}

TEST(LossOfControl, AFaultIsNeitherKeptNorLost) {
  Study study = DefaultStudy();
  study.mc.runs = 3;
  Outcome fault;
  fault.status = Status::kSolverFailure;
  fault.message = "step size too small";
  EXPECT_FALSE(LostControl(study, fault));
  RunRecord r;
  r.outcomes = {fault};
  EXPECT_NE(RunsCsvRows(study, r).find(",solver_failure,1,,"), std::string::npos);  // lost_control empty
  // In the summary: the fault is in neither count, and the probability is over the completed runs.
  StudyAccumulator acc(study);
  const Outcome kept = RunWithError([](double) { return 0.5; });
  const Outcome lost = RunWithError([](double) { return 45.0; });
  for (std::uint64_t i = 0; i < 3; ++i) {
    RunRecord rec;
    rec.run = i;
    rec.outcomes = {i == 0 ? kept : i == 1 ? lost : fault};
    acc.Add(rec);
  }
  EXPECT_EQ(acc.controllers()[0].lost, 1u);
  EXPECT_EQ(acc.controllers()[0].ok, 2u);
}

TEST(LossOfControl, TheRetiredOptionIsRefusedNamingItsReplacements) {
  StudyInput input;
  config::Setting s{"mc.lost_control_deg", "25", "--mc.lost_control_deg", 0, {}};
  try {
    input.retired.Apply(s);
    ADD_FAILURE() << "mc.lost_control_deg was taken";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mc.lost_control_deg is no longer an option"), std::string::npos) << m;
    EXPECT_NE(m.find("mc.loss_band_deg"), std::string::npos) << m;
    EXPECT_NE(m.find("mc.loss_window"), std::string::npos) << m;
  }
}

// The loss-of-control rule as a formula (LossOfControlRequirement) gives the
// verdict of LostControl on the runs of the committed robustness study
// (reports/robustness: 4096 samples of both controllers, 10 s each): every
// run whose departure lies within 2 deg of the band (the runs a rounding or
// a window's end could tip), and every 64th run besides, re-simulated with
// the formula evaluated over their rows. They also reproduce the committed
// lost_control column.
TEST(LossOfControl, TheRuleAsAFormulaAgreesWithLostControlOnTheRobustnessStudy) {
  const std::string dir = std::string(TRA_SOURCE_DIR) + "/reports/robustness";
  const Study study = ReadStudy(dir + "/study.ini");
  const requirements::StudyRequirements rule = {LossOfControlRequirement(study)};
  EXPECT_EQ(rule[0].name(), "kept_control");
  EXPECT_EQ(rule[0].text, "not always[8,] abs(e_deg) > 5");
  const Sampler sampler = StudySampler(study);
  Simulator simulator;
  const std::vector<double> no_envelope;
  std::uint64_t checked = 0, near_band = 0, lost = 0;
  ReadRunsCsv(dir + "/runs.csv", study, study.mc.runs, [&](const RunRecord& record) {
    bool pick = record.run % 64 == 0;
    for (const Outcome& o : record.outcomes)
      pick = pick || (o.ok() && std::fabs(o.metrics[kDepartureDeg] - study.mc.loss_band_deg) < 2);
    if (!pick) return;
    std::vector<std::string> texts;
    const Params sample = SampleParams(study, sampler, record.run, texts);
    for (size_t c = 0; c < study.mc.controllers.size(); ++c) {
      const Outcome& committed = record.outcomes[c];
      const Outcome again = SimulateParams(WithController(sample, study.mc.controllers[c]), study.mc.loss_window,
                                           simulator, no_envelope, nullptr, nullptr, nullptr, &rule);
      ASSERT_EQ(again.status, committed.status) << record.run;
      if (!again.ok()) continue;
      ASSERT_EQ(again.robustness.size(), 1u);
      const bool by_formula = again.robustness[0] < 0;
      EXPECT_EQ(by_formula, LostControl(study, again)) << "run " << record.run << " departure "
                                                       << again.metrics[kDepartureDeg];
      EXPECT_EQ(by_formula, LostControl(study, committed)) << "run " << record.run;
      // rho of the rule is B - departure_deg up to the rounding of the degrees.
      EXPECT_NEAR(again.robustness[0], study.mc.loss_band_deg - again.metrics[kDepartureDeg], 1e-12);
      ++checked;
      lost += by_formula;
      near_band += std::fabs(again.metrics[kDepartureDeg] - study.mc.loss_band_deg) < 0.5;
    }
  });
  EXPECT_GT(checked, 200u);
  EXPECT_GT(lost, 20u);
  EXPECT_GT(near_band, 5u);
  std::printf("checked %llu runs: %llu lost control, %llu within 0.5 deg of the band\n",
              static_cast<unsigned long long>(checked), static_cast<unsigned long long>(lost),
              static_cast<unsigned long long>(near_band));
}

// The formula of the rule for constructed windows and bands: the window starts
// max(0, t_end - mc.loss_window) after the start.
TEST(LossOfControl, TheRuleAsAFormulaNamesItsWindowAndBand) {
  Study study;
  study.base.sim.t_end = 10;
  study.mc.loss_window = 2.5;
  study.mc.loss_band_deg = 7.25;
  EXPECT_EQ(LossOfControlRequirement(study).text, "not always[7.5,] abs(e_deg) > 7.25");
  study.mc.loss_window = 20;
  EXPECT_EQ(LossOfControlRequirement(study).text, "not always[0,] abs(e_deg) > 7.25");
}

}  // namespace
}  // namespace tra::montecarlo
