#include "support/accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "model/options.hpp"

namespace tra::testing {

namespace {

using O = OptionList;
const O kCase2 = {{"reference.type", "cosine"}};
// A reference that tilts the wing both ways, so the mass sticks, breaks away
// and reverses many times.
const O kStickSlip = {{"reference.type", "cosine"}, {"reference.amplitude_deg", "12"}, {"reference.omega", "3"},
                      {"mass.mu_k", "0.15"},        {"mass.mu_s", "0.2"},             {"mass.l_init", "0"},
                      {"sim.phi0_deg", "0"},        {"sim.t_end", "6"}};
const O kContinuous = {{"controller.sample_time", "0"}, {"sensor.noise_std_deg", "0"}};
// docs/model.md 7: a weaker rotor, a lagged actuator and a computation delay together.
const O kRealistic = {{"actuator.effectiveness", "0.8"}, {"actuator.tau", "0.02"}, {"controller.delay_samples", "3"}};

O With(O base, const O& extra) {
  for (const auto& kv : extra) base.push_back(kv);
  return base;
}

std::string At(const char* what, double t) {
  std::ostringstream os;
  os << what << " at t = " << t;
  return os.str();
}

}  // namespace

bool AccuracyScenario::continuous() const {
  for (const auto& [key, value] : options)
    if (key == "controller.sample_time" && value == "0") return true;
  return false;
}

double AccuracyScenario::RequiredMargin() const {
  for (const auto& [key, value] : options)
    if (key == "controller.switching" && value == "sign") return 1.0;
  return kDefaultMargin;
}

const std::vector<AccuracyScenario>& SampledAccuracyScenarios() {
  static const std::vector<AccuracyScenario> kAll = {
      {"case1_aismc", {}},
      {"case1_pid", {{"controller.type", "pid"}}},
      {"case2_aismc", kCase2},
      {"case2_pid", With(kCase2, {{"controller.type", "pid"}})},
      // A cosine with a phase: phi_d(0) = 8 cos(150 deg) = -6.93 deg, its derivatives fed forward by the AISMC.
      {"cosine_phase_aismc", With(kCase2, {{"reference.amplitude_deg", "8"}, {"reference.phase_deg", "150"}})},
      {"paper_friction_aismc", {{"mass.friction", "paper"}}},
      {"paper_friction_pid_case2", With(kCase2, {{"mass.friction", "paper"}, {"controller.type", "pid"}})},
      {"algebraic", {{"controller.adaptation", "algebraic"}}},
      {"no_adaptation", {{"controller.adaptation", "none"}}},
      {"sign_switching", {{"controller.switching", "sign"}}},
      {"sign_switching_case2", With(kCase2, {{"controller.switching", "sign"}})},
      {"rate_noise", {{"sensor.rate_noise_std_deg", "0.5"}, {"sensor.seed", "42"}}},
      {"heavy_saturation_aismc", {{"actuator.u_max", "14"}, {"sim.phi0_deg", "-30"}}},
      {"heavy_saturation_pid", {{"actuator.u_max", "14"}, {"sim.phi0_deg", "-30"}, {"controller.type", "pid"}}},
      {"loss_of_control", {{"actuator.u_max", "4"}, {"sim.t_end", "3"}}},
      {"stick_slip_aismc", kStickSlip},
      {"stick_slip_pid_paper", With(kStickSlip, {{"controller.type", "pid"}, {"mass.friction", "paper"}})},
      {"bdf", {{"sim.method", "bdf"}}},
      {"restart_hold", {{"sim.hold", "restart"}}},
      {"restart_hold_case2_pid", With(kCase2, {{"sim.hold", "restart"}, {"controller.type", "pid"}})},
      // The explicit integrator (sim.method=dopri5) through the same events.
      {"dopri5_case1_aismc", {{"sim.method", "dopri5"}}},
      {"dopri5_case2_pid", With(kCase2, {{"sim.method", "dopri5"}, {"controller.type", "pid"}})},
      {"dopri5_sign_switching_case2", With(kCase2, {{"sim.method", "dopri5"}, {"controller.switching", "sign"}})},
      {"dopri5_heavy_saturation", {{"sim.method", "dopri5"}, {"actuator.u_max", "14"}, {"sim.phi0_deg", "-30"}}},
      {"dopri5_loss_of_control", {{"sim.method", "dopri5"}, {"actuator.u_max", "4"}, {"sim.t_end", "3"}}},
      {"dopri5_stick_slip_aismc", With(kStickSlip, {{"sim.method", "dopri5"}})},
      {"dopri5_stick_slip_pid_paper",
       With(kStickSlip, {{"sim.method", "dopri5"}, {"controller.type", "pid"}, {"mass.friction", "paper"}})},
      {"dopri5_restart_hold", {{"sim.method", "dopri5"}, {"sim.hold", "restart"}}},
      {"dopri5_loose_tolerance", {{"sim.method", "dopri5"}, {"sim.rtol", "1e-6"}, {"sim.atol", "1e-8"}}},
      // docs/model.md 7, each option alone and all three, both integrators.
      {"lag_pid", {{"actuator.tau", "0.03"}, {"controller.type", "pid"}}, true},
      {"delay_case2", With(kCase2, {{"controller.delay_samples", "5"}}), true},
      {"realistic_aismc", kRealistic, true},
      {"realistic_pid_case2", With(kRealistic, With(kCase2, {{"controller.type", "pid"}})), true},
      {"realistic_saturated", With(kRealistic, {{"actuator.u_max", "14"}, {"sim.phi0_deg", "-30"}}), true},
      {"dopri5_realistic_aismc", With(kRealistic, {{"sim.method", "dopri5"}}), true},
      {"dopri5_realistic_pid_stick_slip",
       With(kRealistic, With(kStickSlip, {{"sim.method", "dopri5"}, {"controller.type", "pid"}})), true},
  };
  return kAll;
}

const std::vector<AccuracyScenario>& ContinuousAccuracyScenarios() {
  static const std::vector<AccuracyScenario> kAll = {
      {"case1_aismc", kContinuous},
      {"case1_pid", With(kContinuous, {{"controller.type", "pid"}})},
      {"case2_aismc", With(kContinuous, kCase2)},
      {"algebraic", With(kContinuous, {{"controller.adaptation", "algebraic"}})},
      {"no_adaptation_paper", With(kContinuous, {{"controller.adaptation", "none"}, {"mass.friction", "paper"}})},
      {"clamp_and_layer", With(kContinuous, {{"sim.phi0_deg", "-40"}, {"actuator.u_max", "20"}})},
      {"stick_slip", With(kContinuous, kStickSlip)},
      {"bdf", With(kContinuous, {{"sim.method", "bdf"}})},
      {"dopri5_case1_aismc", With(kContinuous, {{"sim.method", "dopri5"}})},
      {"dopri5_case2_pid", With(kContinuous, With(kCase2, {{"sim.method", "dopri5"}, {"controller.type", "pid"}}))},
      {"dopri5_clamp_and_layer",
       With(kContinuous, {{"sim.method", "dopri5"}, {"sim.phi0_deg", "-40"}, {"actuator.u_max", "20"}})},
      {"dopri5_stick_slip", With(kContinuous, With(kStickSlip, {{"sim.method", "dopri5"}}))},
      // docs/model.md 7 in continuous mode: effectiveness and lag (a delay is refused there).
      {"lagged_aismc", With(kContinuous, {{"actuator.effectiveness", "0.8"}, {"actuator.tau", "0.02"}}), true},
      {"lagged_clamp_pid",
       With(kContinuous,
            {{"actuator.tau", "0.05"}, {"controller.type", "pid"}, {"sim.phi0_deg", "-40"}, {"actuator.u_max", "20"}}),
       true},
      {"dopri5_lagged_aismc",
       With(kContinuous, {{"sim.method", "dopri5"}, {"actuator.effectiveness", "0.8"}, {"actuator.tau", "0.02"}}),
       true},
  };
  return kAll;
}

Params ScenarioParams(const OptionList& options) {
  Params p;
  for (const auto& [key, value] : options) SetOption(p, key, value);
  return p;
}

std::vector<NoiseSample> ScenarioNoise(const Params& p) {
  return p.continuous() ? std::vector<NoiseSample>{} : GenerateNoise(p);
}

double AccuracyResult::Margin() const {
  if (!ok) return 0;
  double m = std::numeric_limits<double>::infinity();
  if (phi > 0) m = std::min(m, kContractPhi / phi);
  if (l_m > 0) m = std::min(m, kContractLm / l_m);
  if (event > 0) m = std::min(m, kContractEvent / event);
  return m;
}

AccuracyResult MeasureAccuracy(Simulator& simulator, const Params& p, const std::vector<NoiseSample>& noise,
                               const ReferenceSolution& ref) {
  AccuracyResult out;
  auto fail = [&out](const std::string& why) {
    out.failure = why;
    return out;
  };
  std::vector<TrajectoryRow> rows;
  rows.reserve(ref.rows.size());
  const SimResult result =
      simulator.Run(p, [&rows](const TrajectoryRow& r) { rows.push_back(r); }, p.continuous() ? nullptr : &noise);
  out.steps = result.stats.steps;
  out.events = static_cast<long>(ref.events.size());
  if (!result.ok()) return fail("the run failed: " + result.message);
  if (rows.size() != ref.rows.size())
    return fail(std::to_string(rows.size()) + " rows, the reference has " + std::to_string(ref.rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) {
    if (rows[k].t != ref.rows[k].t) return fail(At("the grid differs", ref.rows[k].t));
    if (rows[k].mass_mode != ref.rows[k].mass_mode) return fail(At("the mass mode differs", rows[k].t));
    const double e = std::fabs(rows[k].phi - ref.rows[k].phi);
    if (!(e <= out.phi)) {
      out.phi = e;
      out.phi_at = rows[k].t;
    }
    out.l_m = std::fmax(out.l_m, std::fabs(rows[k].l_m - ref.rows[k].l_m));
    out.u_rel = std::fmax(out.u_rel, std::fabs(rows[k].u - ref.rows[k].u) / std::fmax(1.0, std::fabs(ref.rows[k].u)));
  }
  if (result.events.size() != ref.events.size())
    return fail(std::to_string(result.events.size()) + " mass events, the reference has " +
                std::to_string(ref.events.size()));
  for (size_t i = 0; i < ref.events.size(); ++i) {
    if (result.events[i].kind != ref.events[i].kind)
      return fail("event " + std::to_string(i) + " is " + EventName(result.events[i].kind) + ", the reference's " +
                  EventName(ref.events[i].kind));
    out.event = std::fmax(out.event, std::fabs(result.events[i].t - ref.events[i].t));
  }
  out.effort_rel = std::fabs(result.metrics.effort - ref.effort) / std::fmax(1.0, ref.effort);
  out.ok = true;
  return out;
}

}  // namespace tra::testing
