// The cross-check of a dopri5 study with CVODE (mc.crosscheck): which runs,
// the differences it finds, and that it fails when the two methods differ
// beyond the contract.
#include "montecarlo/crosscheck.hpp"

#include <gtest/gtest.h>

namespace tra::montecarlo {
namespace {

Study SmallStudy(std::uint64_t runs, std::uint64_t crosscheck) {
  Study s;
  s.base.sim.method = Method::kDopri5;
  s.base.sim.t_end = 1.0;
  s.mc.runs = runs;
  s.mc.crosscheck = crosscheck;
  return s;
}

TEST(Crosscheck, RunsSpreadOverTheStudy) {
  EXPECT_EQ(CrosscheckRuns(100, 4), (std::vector<std::uint64_t>{0, 25, 50, 75}));
  EXPECT_EQ(CrosscheckRuns(3, 8), (std::vector<std::uint64_t>{0, 1, 2}));
  EXPECT_TRUE(CrosscheckRuns(10, 0).empty());
}

TEST(Crosscheck, Dopri5AgreesWithCvodeAtTheDefaults) {
  const CrosscheckResult r = Crosscheck(SmallStudy(6, 3), 1);
  EXPECT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.method, "dopri5");
  EXPECT_GT(r.phi_rad, 0.0);  // two methods: not the same bits
  EXPECT_LE(r.phi_rad, 1e-8);
  EXPECT_LE(r.l_m_m, 1e-8);
  EXPECT_EQ(r.mismatched_status, 0);
  EXPECT_TRUE(r.passed());
  EXPECT_TRUE(CrosscheckJson(r)["passed"].get<bool>());
}

// Loose tolerances in continuous mode: both methods err by more than 1e-6.
TEST(Crosscheck, FailsBeyondTheContract) {
  Study s = SmallStudy(2, 2);
  s.base.controller.sample_time = 0;
  s.base.sensor.noise_std_deg = 0;
  s.base.sim.rtol = 1e-3;
  s.base.sim.atol = 1e-5;
  const CrosscheckResult r = Crosscheck(s, 1);
  EXPECT_GT(r.phi_rad, kCrosscheckPhiRad);
  EXPECT_FALSE(r.passed());
  EXPECT_NE(CrosscheckText(r).find("FAILED"), std::string::npos);
}

}  // namespace
}  // namespace tra::montecarlo
