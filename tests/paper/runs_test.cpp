// The report's runs: the readings of the robustness table, the parameters
// of each run, the extra metrics, and results independent of the threads.
#include "paper/runs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "model/plant.hpp"

namespace tra::paper {
namespace {

Cases PaperCases() { return LoadCases(std::string(TRA_SOURCE_DIR) + "/studies"); }

TEST(Runs, ReadingsAreDistinctValidAndSetWhatTheyName) {
  const Cases cases = PaperCases();
  const std::vector<Reading> readings = Readings(cases);
  ASSERT_FALSE(readings.empty());
  EXPECT_EQ(readings[0].id, "baseline");
  EXPECT_TRUE(readings[0].overrides[0].empty());
  std::set<std::string> ids;
  for (const auto& r : readings) {
    EXPECT_TRUE(ids.insert(r.id).second) << "duplicate " << r.id;
    for (int c = 0; c < kCaseCount; ++c) {
      if (!r.applies[c]) continue;
      for (int k = 0; k < kControllerCount; ++k) EXPECT_NO_THROW(RunParams(cases, c, k, r.overrides[c])) << r.id;
    }
  }
  for (const char* id : {"friction_paper", "adaptation_algebraic", "J_m_half", "J_m_double", "mu_0.04", "mu_0.12",
                         "omega_0.5", "omega_2", "noise_0", "noise_0.5"})
    EXPECT_EQ(ids.count(id), 1u) << id;
  for (const auto& r : readings) {
    if (r.id.rfind("omega_", 0) == 0) {
      EXPECT_FALSE(r.applies[0]) << "Case 1's reference is constant";
      EXPECT_TRUE(r.applies[1]);
    }
    if (r.id == "friction_paper") {
      const Params p = RunParams(cases, 0, 0, r.overrides[0]);
      EXPECT_EQ(p.mass.friction, Friction::kPaper);
      EXPECT_EQ(p.mass.mu_k, cases.case1.mass.mu_k) << "the row changes the law only";
    }
    if (r.id == "J_m_half") {
      EXPECT_EQ(RunParams(cases, 1, 1, r.overrides[1]).mass.J_m, cases.case2.mass.J_m / 2);
    }
    if (r.id == "mu_0.12") {
      const Params p = RunParams(cases, 0, 1, r.overrides[0]);
      EXPECT_EQ(p.mass.mu_k, 0.12);
      EXPECT_EQ(p.mass.mu_s, 0.12);
    }
    if (r.id == "phi0_on_reference") {
      for (int c = 0; c < kCaseCount; ++c) {
        const Params p = RunParams(cases, c, 0, r.overrides[c]);
        EXPECT_NEAR(DegToRad(p.sim.phi0_deg), EvaluateReference(p.reference, 0).phi_d, 1e-15);
      }
    }
  }
}

TEST(Runs, RunParamsAppliesControllerThenOverrides) {
  const Cases cases = PaperCases();
  const Params p = RunParams(cases, 1, 0, {{"sensor.noise_std_deg", "0.5"}});
  EXPECT_EQ(p.controller.type, ControllerType::kPid);
  EXPECT_EQ(p.reference.type, ReferenceType::kCosine);
  EXPECT_EQ(p.sensor.noise_std_deg, 0.5);
  EXPECT_THROW(RunParams(cases, 0, 0, {{"mass.no_such_key", "1"}}), std::invalid_argument);
  EXPECT_THROW(RunParams(cases, 0, 0, {{"mass.J_m", "-1"}}), std::invalid_argument);
  EXPECT_EQ(FormatOverrides({{"a.b", "1"}, {"c.d", "x"}}), "a.b=1;c.d=x");
  EXPECT_EQ(FormatOverrides({}), "");
}

TEST(Runs, ExtraMetricsOverTheWindow) {
  ExtraAccumulator acc;
  // Rows before kWindowStart count only for max |f_r|.
  TrajectoryRow r;
  r.t = 0.5;
  r.phi = 1.0;
  r.f_r = -7.0;
  acc.Add(r);
  r.t = kWindowStart;
  r.phi = DegToRad(3.0);
  r.f_r = 1.0;
  acc.Add(r);
  r.t = kWindowStart + 1;
  r.phi = DegToRad(-4.0);
  acc.Add(r);
  const ExtraMetrics m = acc.Finish();
  EXPECT_NEAR(m.rmse_deg, std::sqrt((9.0 + 16.0) / 2.0), 1e-12);
  EXPECT_NEAR(m.max_abs_e_deg, 4.0, 1e-12);
  EXPECT_EQ(m.t_max_abs_e, kWindowStart + 1);
  EXPECT_EQ(m.max_abs_f_r, 7.0);
  EXPECT_TRUE(std::isnan(ExtraAccumulator().Finish().rmse_deg));
}

TEST(Runs, ResultsDoNotDependOnTheNumberOfThreads) {
  const Cases cases = PaperCases();
  auto make = [&]() {
    std::vector<paper::Run> runs;
    for (int c = 0; c < kCaseCount; ++c) {
      for (int k = 0; k < kControllerCount; ++k) {
        for (const char* noise : {"0", "0.3"}) {
          paper::Run run;
          run.case_index = c;
          run.controller_index = k;
          run.overrides = {{"sim.t_end", "2.5"}, {"sensor.noise_std_deg", noise}};
          run.params = RunParams(cases, c, k, run.overrides);
          runs.push_back(run);
        }
      }
    }
    return runs;
  };
  std::vector<paper::Run> one = make(), three = make();
  ExecuteRuns(one, {true, false, true}, 1);
  ExecuteRuns(three, {true, false, true}, 3);
  ASSERT_EQ(one.size(), three.size());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].result.metrics.rmse_rad, three[i].result.metrics.rmse_rad) << i;
    EXPECT_EQ(one[i].result.metrics.tv_u, three[i].result.metrics.tv_u) << i;
    EXPECT_EQ(one[i].extra.rmse_deg, three[i].extra.rmse_deg) << i;
    EXPECT_EQ(one[i].rows.size(), three[i].rows.size()) << i;
  }
  EXPECT_EQ(one[0].rows.size(), 2501u);
  EXPECT_TRUE(one[1].rows.empty());
  EXPECT_EQ(one[2].rows.size(), 2501u);
}

}  // namespace
}  // namespace tra::paper
