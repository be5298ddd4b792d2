#include "model/params.hpp"

#include "base/number.hpp"
#include "model/options.hpp"
#include "model/params_of.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tra {
namespace {

using config::Fail;

// True when `step` divides `total` into a whole number of intervals, up to
// the rounding of decimal inputs such as 10 / 0.001.
bool Divides(double total, double step) {
  const double n = std::round(total / step);
  return n >= 1 && std::fabs(n * step - total) <= 1e-9 * total;
}

void CheckMass(const MassParams& mass) {
  const std::string l_max = FormatDouble(mass.l_max);
  if (std::fabs(mass.l_init) > mass.l_max)
    Fail("mass.l_init", "lie within the end stops, |l_init| <= mass.l_max = " + l_max, mass.l_init);
  if (mass.friction == Friction::kCoulomb && mass.mu_s < mass.mu_k)
    Fail("mass.mu_s",
         "be >= mass.mu_k = " + FormatDouble(mass.mu_k) +
             " with mass.friction=coulomb (static friction below kinetic has no consistent stick-slip)",
         mass.mu_s);
  if (std::fabs(mass.l_init) == mass.l_max && mass.v_init * mass.l_init > 0)
    Fail("mass.v_init", "not point outward when the mass starts at an end stop", mass.v_init);
}

void CheckContinuous(const Params& p) {
  if (!Divides(p.sim.t_end, p.sim.output_dt))
    Fail("sim.output_dt", "divide sim.t_end = " + FormatDouble(p.sim.t_end) + " into a whole number of intervals",
         p.sim.output_dt);
  const SensorParams& s = p.sensor;
  if (s.noise_std_deg != 0 || s.rate_noise_std_deg != 0 || !s.noise_file.empty()) {
    const char* which = !s.noise_file.empty()      ? "sensor.noise_file"
                        : s.noise_std_deg != 0 ? "sensor.noise_std_deg"
                                               : "sensor.rate_noise_std_deg";
    throw config::InvalidOption(which, std::string(which) +
                                           " must be empty/0 with the continuous controller (controller.sample_time "
                                           "= 0): sensor noise inside an ODE is ill-posed");
  }
  if (p.controller.delay_samples != 0)
    throw config::InvalidOption("controller.delay_samples",
                                "controller.delay_samples must be 0 with the continuous controller "
                                "(controller.sample_time = 0): a delay of whole samples needs samples, is " +
                                    std::to_string(p.controller.delay_samples));
  const ControllerParams& c = p.controller;
  if (c.type == ControllerType::kAismc && c.switching == Switching::kSat && c.C > 0 &&
      c.Gamma < kMinContinuousLayerTime * c.C)
    Fail("controller.Gamma",
         "be >= " + FormatDouble(kMinContinuousLayerTime) + " s x controller.C = " +
             FormatDouble(kMinContinuousLayerTime * c.C) +
             " with the continuous controller (controller.sample_time = 0): the boundary layer's time constant "
             "Gamma / C below " + FormatDouble(kMinContinuousLayerTime) +
             " s is sign switching by another name (use a sampled controller)",
         c.Gamma);
  if (p.controller.type == ControllerType::kAismc && p.controller.switching == Switching::kSign)
    throw config::InvalidOption("controller.switching",
                                "controller.switching must be sat with the continuous controller "
                                "(controller.sample_time = 0): sign switching inside an ODE is ill-posed (chattering "
                                "without a solution)");
}

}  // namespace

const char* ControllerName(ControllerType type) { return type == ControllerType::kPid ? "pid" : "aismc"; }
const char* ControllerLabel(ControllerType type) { return type == ControllerType::kPid ? "PID" : "AISMC"; }
const char* MethodName(Method method) {
  switch (method) {
    case Method::kAdams: return "adams";
    case Method::kBdf: return "bdf";
    case Method::kDopri5: return "dopri5";
  }
  return "?";
}

long Params::GridIntervals() const { return std::lround(sim.t_end / GridStep()); }

void Params::Validate() const {
  ModelOptions().Check(*this);
  CheckMass(mass);
  // Before anything divides by the grid step: t_end / step can be far beyond a long (1e21 for a
  // step of 1e-20 s), where GridIntervals() would overflow. The step that makes too many names itself.
  if (!(sim.t_end / GridStep() <= 1e8)) {
    const char* step = continuous() ? "sim.output_dt" : "controller.sample_time";
    Fail(step, "give at most 1e8 grid intervals over sim.t_end = " + FormatDouble(sim.t_end) + " (at least " +
                   FormatDouble(sim.t_end / 1e8) + " s)",
         GridStep());
  }
  if (!continuous() && sim.output_dt != SimParams{}.output_dt)
    Fail("sim.output_dt",
         "be left at its default with the sampled controller (controller.sample_time = " +
             FormatDouble(controller.sample_time) + " s: one trajectory row per sample); it sets the output grid of "
             "the continuous controller only",
         sim.output_dt);
  if (continuous()) {
    CheckContinuous(*this);
  } else if (!Divides(sim.t_end, controller.sample_time)) {
    Fail("controller.sample_time",
         "divide sim.t_end = " + FormatDouble(sim.t_end) + " into a whole number of samples", controller.sample_time);
  }
  if (!sim.sensitivity.empty()) ParseSensitivityOptions(sim.sensitivity, *this);
}

void RefuseSensitivity(const Params& p, const std::string& command) {
  if (!p.sim.sensitivity.empty())
    throw config::InvalidOption("sim.sensitivity", "sim.sensitivity = '" + p.sim.sensitivity + "': derivatives are computed by tra simulate only; " + command + " computes none (remove the option)");
}

std::vector<std::string> ParseSensitivityOptions(const std::string& list, const Params& p) {
  const auto& names = DifferentiableOptions();
  std::vector<std::string> out;
  std::string item;
  auto fail = [&](const std::string& why) {
    throw config::InvalidOption("sim.sensitivity", "sim.sensitivity = '" + list + "': " + why);
  };
  auto add = [&](std::string name) {
    const size_t a = name.find_first_not_of(" \t"), b = name.find_last_not_of(" \t");
    name = a == std::string::npos ? "" : name.substr(a, b - a + 1);
    if (name.empty()) fail("an empty option name (write OPTION,OPTION,...)");
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
      fail(name + " is not a numeric option of the dynamics; one of: " + all);
    }
    if (std::find(out.begin(), out.end(), name) != out.end()) fail(name + " is named twice");
    if (name == "actuator.tau" && !p.actuator.lagged())
      fail("actuator.tau = 0 is the ideal actuator, whose model changes form at 0 (no derivative); give tau > 0");
    out.push_back(name);
  };
  size_t start = 0;
  while (true) {
    const size_t comma = list.find(',', start);
    add(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() > static_cast<size_t>(kMaxSensitivityOptions))
    fail("at most " + std::to_string(kMaxSensitivityOptions) + " options in one run");
  return out;
}

}  // namespace tra
