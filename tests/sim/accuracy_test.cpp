// The simulator (CVODE, and sim.method=dopri5; the default tolerances unless
// a scenario says otherwise) against an independent high-accuracy
// solution of MODEL.md (tests/support: 8th-order fixed-step Runge-Kutta with
// exact event location, written from MODEL.md alone): every sample within
// 1e-6 rad in phi and 1e-6 m in l_m, every event within 1e-6 s, for every
// option of the model.
//
// Measured at the defaults (rtol 1e-10, atol 1e-12): ~1e-10 rad and m in most
// scenarios; the largest, ~2e-7, in the chattering sign-switching case, where
// the command jumps by 2 C / l at almost every sample and a sample whose s is
// within the integration error of zero can flip one switching decision.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "model/options.hpp"
#include "sim/simulator.hpp"
#include "support/reference_solver.hpp"

namespace tra {
namespace {

struct Scenario {
  std::string name;
  std::vector<std::pair<std::string, std::string>> options;
  /// Also compare the applied input u of every row (MODEL.md 7: the delayed,
  /// lagged input); off where a switching decision may flip (sign switching).
  bool check_u = false;
};

void PrintTo(const Scenario& s, std::ostream* os) { *os << s.name; }

constexpr double kPhiTol = 1e-6;    // rad, the requirement
constexpr double kLmTol = 1e-6;     // m
constexpr double kEventTol = 1e-6;  // s

class Accuracy : public ::testing::TestWithParam<Scenario> {};

TEST_P(Accuracy, MatchesIndependentReference) {
  Params p;
  for (const auto& [key, value] : GetParam().options) SetOption(p, key, value);
  ASSERT_NO_THROW(p.Validate());
  // The same noise sequence for both: replayed, not regenerated.
  const std::vector<NoiseSample> noise = p.continuous() ? std::vector<NoiseSample>{} : GenerateNoise(p);
  std::vector<TrajectoryRow> rows;
  const SimResult result =
      Simulate(p, [&rows](const TrajectoryRow& r) { rows.push_back(r); }, p.continuous() ? nullptr : &noise);
  ASSERT_TRUE(result.ok()) << result.message;

  testing::ReferenceOptions options;
  options.substeps = 20;  // DOP853 at h = Ts / 20: truncation error ~ (h lambda)^9, far below 1e-9
  const testing::ReferenceSolution ref = testing::ReferenceSimulate(p, noise, options);
  ASSERT_EQ(rows.size(), ref.rows.size());

  double max_phi = 0, max_lm = 0, max_event = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].t, ref.rows[k].t);
    max_phi = std::fmax(max_phi, std::fabs(rows[k].phi - ref.rows[k].phi));
    max_lm = std::fmax(max_lm, std::fabs(rows[k].l_m - ref.rows[k].l_m));
    ASSERT_LE(std::fabs(rows[k].phi - ref.rows[k].phi), kPhiTol) << "phi at t = " << rows[k].t;
    ASSERT_LE(std::fabs(rows[k].l_m - ref.rows[k].l_m), kLmTol) << "l_m at t = " << rows[k].t;
    ASSERT_EQ(rows[k].mass_mode, ref.rows[k].mass_mode) << "at t = " << rows[k].t;
    if (GetParam().check_u) {
      ASSERT_NEAR(rows[k].u, ref.rows[k].u, 1e-6 * std::fmax(1.0, std::fabs(ref.rows[k].u))) << "u at t = " << rows[k].t;
    }
  }
  ASSERT_EQ(result.events.size(), ref.events.size());
  for (size_t i = 0; i < ref.events.size(); ++i) {
    EXPECT_EQ(EventName(result.events[i].kind), std::string(EventName(ref.events[i].kind))) << "event " << i;
    max_event = std::fmax(max_event, std::fabs(result.events[i].t - ref.events[i].t));
    EXPECT_LE(std::fabs(result.events[i].t - ref.events[i].t), kEventTol) << "event " << i;
  }
  EXPECT_NEAR(result.metrics.effort, ref.effort, 1e-6 * std::fmax(1.0, ref.effort));
  std::cout << "[ errors ] " << GetParam().name << ": phi " << max_phi << " rad, l_m " << max_lm << " m, events "
            << max_event << " s (" << ref.events.size() << " events, " << result.stats.steps << " steps)\n";
}

using O = std::vector<std::pair<std::string, std::string>>;
const O kCase2 = {{"reference.type", "cosine"}};
// MODEL.md 7: a weaker rotor, a lagged actuator and a computation delay together.
const O kRealistic = {{"actuator.effectiveness", "0.8"}, {"actuator.tau", "0.02"}, {"controller.delay_samples", "3"}};
// A reference that tilts the wing both ways, so the mass sticks, breaks away
// and reverses many times.
const O kStickSlip = {{"reference.type", "cosine"}, {"reference.amplitude_deg", "12"}, {"reference.omega", "3"},
                      {"mass.mu_k", "0.15"},        {"mass.mu_s", "0.2"},             {"mass.l_init", "0"},
                      {"sim.phi0_deg", "0"},        {"sim.t_end", "6"}};

O With(O base, const O& extra) {
  for (const auto& kv : extra) base.push_back(kv);
  return base;
}

INSTANTIATE_TEST_SUITE_P(
    Sampled, Accuracy,
    ::testing::Values(
        Scenario{"case1_aismc", {}}, Scenario{"case1_pid", {{"controller.type", "pid"}}},
        Scenario{"case2_aismc", kCase2}, Scenario{"case2_pid", With(kCase2, {{"controller.type", "pid"}})},
        // A cosine with a phase: phi_d(0) = 8 cos(150 deg) = -6.93 deg, its derivatives fed forward by the AISMC.
        Scenario{"cosine_phase_aismc",
                 With(kCase2, {{"reference.amplitude_deg", "8"}, {"reference.phase_deg", "150"}})},
        Scenario{"paper_friction_aismc", {{"mass.friction", "paper"}}},
        Scenario{"paper_friction_pid_case2", With(kCase2, {{"mass.friction", "paper"}, {"controller.type", "pid"}})},
        Scenario{"algebraic", {{"controller.adaptation", "algebraic"}}},
        Scenario{"no_adaptation", {{"controller.adaptation", "none"}}},
        Scenario{"sign_switching", {{"controller.switching", "sign"}}},
        Scenario{"sign_switching_case2", With(kCase2, {{"controller.switching", "sign"}})},
        Scenario{"rate_noise", {{"sensor.rate_noise_std_deg", "0.5"}, {"sensor.seed", "42"}}},
        Scenario{"heavy_saturation_aismc", {{"actuator.u_max", "14"}, {"sim.phi0_deg", "-30"}}},
        Scenario{"heavy_saturation_pid", {{"actuator.u_max", "14"}, {"sim.phi0_deg", "-30"}, {"controller.type", "pid"}}},
        Scenario{"loss_of_control", {{"actuator.u_max", "4"}, {"sim.t_end", "3"}}},
        Scenario{"stick_slip_aismc", kStickSlip},
        Scenario{"stick_slip_pid_paper", With(kStickSlip, {{"controller.type", "pid"}, {"mass.friction", "paper"}})},
        Scenario{"bdf", {{"sim.method", "bdf"}}},
        Scenario{"restart_hold", {{"sim.hold", "restart"}}},
        Scenario{"restart_hold_case2_pid", With(kCase2, {{"sim.hold", "restart"}, {"controller.type", "pid"}})},
        // The explicit integrator (sim.method=dopri5) through the same events.
        Scenario{"dopri5_case1_aismc", {{"sim.method", "dopri5"}}},
        Scenario{"dopri5_case2_pid", With(kCase2, {{"sim.method", "dopri5"}, {"controller.type", "pid"}})},
        Scenario{"dopri5_sign_switching_case2", With(kCase2, {{"sim.method", "dopri5"}, {"controller.switching", "sign"}})},
        Scenario{"dopri5_heavy_saturation", {{"sim.method", "dopri5"}, {"actuator.u_max", "14"}, {"sim.phi0_deg", "-30"}}},
        Scenario{"dopri5_loss_of_control", {{"sim.method", "dopri5"}, {"actuator.u_max", "4"}, {"sim.t_end", "3"}}},
        Scenario{"dopri5_stick_slip_aismc", With(kStickSlip, {{"sim.method", "dopri5"}})},
        Scenario{"dopri5_stick_slip_pid_paper",
                 With(kStickSlip, {{"sim.method", "dopri5"}, {"controller.type", "pid"}, {"mass.friction", "paper"}})},
        Scenario{"dopri5_restart_hold", {{"sim.method", "dopri5"}, {"sim.hold", "restart"}}},
        Scenario{"dopri5_loose_tolerance", {{"sim.method", "dopri5"}, {"sim.rtol", "1e-6"}, {"sim.atol", "1e-8"}}},
        // MODEL.md 7, each option alone and all three, both integrators.
        Scenario{"lag_pid", {{"actuator.tau", "0.03"}, {"controller.type", "pid"}}, true},
        Scenario{"delay_case2", With(kCase2, {{"controller.delay_samples", "5"}}), true},
        Scenario{"realistic_aismc", kRealistic, true},
        Scenario{"realistic_pid_case2", With(kRealistic, With(kCase2, {{"controller.type", "pid"}})), true},
        Scenario{"realistic_saturated", With(kRealistic, {{"actuator.u_max", "14"}, {"sim.phi0_deg", "-30"}}), true},
        Scenario{"dopri5_realistic_aismc", With(kRealistic, {{"sim.method", "dopri5"}}), true},
        Scenario{"dopri5_realistic_pid_stick_slip",
                 With(kRealistic, With(kStickSlip, {{"sim.method", "dopri5"}, {"controller.type", "pid"}})), true}),
    [](const ::testing::TestParamInfo<Scenario>& info) { return info.param.name; });

const O kContinuous = {{"controller.sample_time", "0"}, {"sensor.noise_std_deg", "0"}};

INSTANTIATE_TEST_SUITE_P(
    Continuous, Accuracy,
    ::testing::Values(
        Scenario{"case1_aismc", kContinuous}, Scenario{"case1_pid", With(kContinuous, {{"controller.type", "pid"}})},
        Scenario{"case2_aismc", With(kContinuous, kCase2)},
        Scenario{"algebraic", With(kContinuous, {{"controller.adaptation", "algebraic"}})},
        Scenario{"no_adaptation_paper", With(kContinuous, {{"controller.adaptation", "none"}, {"mass.friction", "paper"}})},
        Scenario{"clamp_and_layer", With(kContinuous, {{"sim.phi0_deg", "-40"}, {"actuator.u_max", "20"}})},
        Scenario{"stick_slip", With(kContinuous, kStickSlip)},
        Scenario{"bdf", With(kContinuous, {{"sim.method", "bdf"}})},
        Scenario{"dopri5_case1_aismc", With(kContinuous, {{"sim.method", "dopri5"}})},
        Scenario{"dopri5_case2_pid", With(kContinuous, With(kCase2, {{"sim.method", "dopri5"}, {"controller.type", "pid"}}))},
        Scenario{"dopri5_clamp_and_layer",
                 With(kContinuous, {{"sim.method", "dopri5"}, {"sim.phi0_deg", "-40"}, {"actuator.u_max", "20"}})},
        Scenario{"dopri5_stick_slip", With(kContinuous, With(kStickSlip, {{"sim.method", "dopri5"}}))},
        // MODEL.md 7 in continuous mode: effectiveness and lag (a delay is refused there).
        Scenario{"lagged_aismc", With(kContinuous, {{"actuator.effectiveness", "0.8"}, {"actuator.tau", "0.02"}}), true},
        Scenario{"lagged_clamp_pid",
                 With(kContinuous, {{"actuator.tau", "0.05"}, {"controller.type", "pid"}, {"sim.phi0_deg", "-40"},
                                    {"actuator.u_max", "20"}}),
                 true},
        Scenario{"dopri5_lagged_aismc",
                 With(kContinuous, {{"sim.method", "dopri5"}, {"actuator.effectiveness", "0.8"}, {"actuator.tau", "0.02"}}),
                 true}),
    [](const ::testing::TestParamInfo<Scenario>& info) { return info.param.name; });

}  // namespace
}  // namespace tra
