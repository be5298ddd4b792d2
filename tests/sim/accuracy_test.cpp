// The simulator (CVODE, and sim.method=dopri5; the default tolerances unless
// a scenario says otherwise) against an independent high-accuracy
// solution of docs/model.md (tests/support: 8th-order fixed-step Runge-Kutta with
// exact event location, written from docs/model.md alone), for every option of
// the model: every row within the contract divided by kDefaultMargin (1e-7
// rad in phi, 1e-7 m in l_m), every event within 1e-7 s, the same mass modes
// and events; the sampled sign-switching law within the contract itself
// (AccuracyScenario::RequiredMargin says why). The scenarios are in tests/support/accuracy.cpp; the benchmark
// sweeps the same scenarios over the tolerances to choose the defaults
// (reports/performance, "Default tolerances").
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "support/accuracy.hpp"

namespace tra::testing {
void PrintTo(const AccuracyScenario& s, std::ostream* os) { *os << s.name; }
}  // namespace tra::testing

namespace tra {
namespace {

using testing::AccuracyScenario;

class Accuracy : public ::testing::TestWithParam<AccuracyScenario> {};

TEST_P(Accuracy, MatchesIndependentReference) {
  Params p;
  ASSERT_NO_THROW(p = testing::ScenarioParams(GetParam().options));
  ASSERT_NO_THROW(p.Validate());
  // The same noise sequence for both: replayed, not regenerated.
  const std::vector<NoiseSample> noise = testing::ScenarioNoise(p);
  testing::ReferenceOptions options;
  options.substeps = testing::kReferenceSubsteps;
  const testing::ReferenceSolution ref = testing::ReferenceSimulate(p, noise, options);
  Simulator simulator;
  const testing::AccuracyResult r = testing::MeasureAccuracy(simulator, p, noise, ref);
  ASSERT_TRUE(r.ok) << r.failure;
  const double margin = GetParam().RequiredMargin();
  EXPECT_LE(r.phi, testing::kContractPhi / margin) << "phi at t = " << r.phi_at;
  EXPECT_LE(r.l_m, testing::kContractLm / margin);
  EXPECT_LE(r.event, testing::kContractEvent / margin);
  EXPECT_LE(r.effort_rel, 1e-6);
  if (GetParam().check_u) {
    EXPECT_LE(r.u_rel, 1e-6);
  }
  std::cout << "[ errors ] " << GetParam().name << ": phi " << r.phi << " rad, l_m " << r.l_m << " m, events "
            << r.event << " s (" << r.events << " events, " << r.steps << " steps)\n";
}

std::string Name(const ::testing::TestParamInfo<AccuracyScenario>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Sampled, Accuracy, ::testing::ValuesIn(testing::SampledAccuracyScenarios()), Name);
INSTANTIATE_TEST_SUITE_P(Continuous, Accuracy, ::testing::ValuesIn(testing::ContinuousAccuracyScenarios()), Name);

}  // namespace
}  // namespace tra
