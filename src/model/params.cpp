#include "model/params.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace tra {
namespace {

// Shortest text that reads back to v, so a message quotes 0.003 as "0.003"
// rather than its 17-digit expansion "0.0030000000000000001".
std::string Num(double v) {
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

[[noreturn]] void Fail(const std::string& name, double value, const std::string& rule) {
  throw std::invalid_argument(name + " must " + rule + ", is " + Num(value));
}

void Finite(const char* name, double v) {
  if (!std::isfinite(v)) Fail(name, v, "be a finite number");
}
void Positive(const char* name, double v) {
  Finite(name, v);
  if (!(v > 0)) Fail(name, v, "be > 0");
}
void NonNegative(const char* name, double v) {
  Finite(name, v);
  if (!(v >= 0)) Fail(name, v, "be >= 0");
}

// True when `step` divides `total` into a whole number of intervals, up to
// the rounding of decimal inputs such as 10 / 0.001.
bool Divides(double total, double step) {
  const double n = std::round(total / step);
  return n >= 1 && std::fabs(n * step - total) <= 1e-9 * total;
}

// plant.* and mass.*, with the rules between the mass's fields.
void ValidateBodies(const PlantParams& plant, const MassParams& mass) {
  Positive("plant.l", plant.l);
  Positive("plant.J_b", plant.J_b);
  Positive("plant.g", plant.g);

  NonNegative("mass.m", mass.m);
  Positive("mass.J_m", mass.J_m);
  Finite("mass.l_init", mass.l_init);
  Finite("mass.v_init", mass.v_init);
  NonNegative("mass.mu_k", mass.mu_k);
  NonNegative("mass.mu_s", mass.mu_s);
  Positive("mass.l_max", mass.l_max);
  if (std::fabs(mass.l_init) > mass.l_max)
    Fail("mass.l_init", mass.l_init, "lie within the end stops, |l_init| <= mass.l_max = " + Num(mass.l_max));
  if (mass.friction == Friction::kCoulomb && mass.mu_s < mass.mu_k)
    Fail("mass.mu_s", mass.mu_s,
         "be >= mass.mu_k = " + Num(mass.mu_k) + " with mass.friction=coulomb (static friction below kinetic has no consistent stick-slip)");
  if (std::fabs(mass.l_init) == mass.l_max && mass.v_init * mass.l_init > 0)
    Fail("mass.v_init", mass.v_init, "not point outward when the mass starts at an end stop");
}

// controller.*: the gains of the law in use by its rules, every gain finite.
void ValidateController(const ControllerParams& c) {
  NonNegative("controller.sample_time", c.sample_time);
  if (c.type == ControllerType::kPid) {
    NonNegative("controller.kP", c.kP);
    NonNegative("controller.kI", c.kI);
    NonNegative("controller.kD", c.kD);
  } else {
    Positive("controller.k1", c.k1);
    Positive("controller.k2", c.k2);
    NonNegative("controller.C", c.C);
    Positive("controller.Gamma", c.Gamma);
    NonNegative("controller.gamma", c.gamma);
    Finite("controller.f_hat_init", c.f_hat_init);
  }
  // Gains of the controller not in use must still be numbers: they are
  // reported among the resolved parameters.
  Finite("controller.kP", c.kP);
  Finite("controller.kI", c.kI);
  Finite("controller.kD", c.kD);
  Finite("controller.k1", c.k1);
  Finite("controller.k2", c.k2);
  Finite("controller.C", c.C);
  Finite("controller.Gamma", c.Gamma);
  Finite("controller.gamma", c.gamma);
  Finite("controller.f_hat_init", c.f_hat_init);
}

// sensor.*, reference.* and sim.*, each on its own.
void ValidateSignals(const SensorParams& sensor, const ReferenceParams& reference, const SimParams& sim) {
  NonNegative("sensor.noise_std_deg", sensor.noise_std_deg);
  NonNegative("sensor.rate_noise_std_deg", sensor.rate_noise_std_deg);

  Finite("reference.value_deg", reference.value_deg);
  Finite("reference.amplitude_deg", reference.amplitude_deg);
  Finite("reference.omega", reference.omega);
  Finite("reference.offset_deg", reference.offset_deg);

  Positive("sim.t_end", sim.t_end);
  Finite("sim.phi0_deg", sim.phi0_deg);
  Finite("sim.phi_dot0", sim.phi_dot0);
  Positive("sim.output_dt", sim.output_dt);
  Positive("sim.rtol", sim.rtol);
  Positive("sim.atol", sim.atol);
  if (sim.rtol >= 1e-2) Fail("sim.rtol", sim.rtol, "be < 1e-2");
}

// The rules of the sampled or the continuous controller: the grid divides
// sim.t_end; the continuous controller takes no noise and no sign switching.
void ValidateMode(const Params& p) {
  const ControllerParams& c = p.controller;
  const SensorParams& sensor = p.sensor;
  const SimParams& sim = p.sim;
  if (p.continuous()) {
    if (!Divides(sim.t_end, sim.output_dt))
      Fail("sim.output_dt", sim.output_dt, "divide sim.t_end = " + Num(sim.t_end) + " into a whole number of intervals");
    const bool noisy = sensor.noise_std_deg != 0 || sensor.rate_noise_std_deg != 0 || !sensor.noise_file.empty();
    if (noisy) {
      const char* which = !sensor.noise_file.empty() ? "sensor.noise_file"
                          : sensor.noise_std_deg != 0 ? "sensor.noise_std_deg"
                                                      : "sensor.rate_noise_std_deg";
      throw std::invalid_argument(std::string(which) +
                                  " must be empty/0 with the continuous controller (controller.sample_time = 0): "
                                  "sensor noise inside an ODE is ill-posed");
    }
    if (c.type == ControllerType::kAismc && c.switching == Switching::kSign)
      throw std::invalid_argument(
          "controller.switching must be sat with the continuous controller (controller.sample_time = 0): "
          "sign switching inside an ODE is ill-posed (chattering without a solution)");
  } else {
    if (!Divides(sim.t_end, c.sample_time))
      Fail("controller.sample_time", c.sample_time,
           "divide sim.t_end = " + Num(sim.t_end) + " into a whole number of samples");
  }
}

}  // namespace

long Params::GridIntervals() const { return std::lround(sim.t_end / GridStep()); }

void Params::Validate() const {
  ValidateBodies(plant, mass);
  Positive("actuator.u_max", actuator.u_max);
  ValidateController(controller);
  ValidateSignals(sensor, reference, sim);
  ValidateMode(*this);
  if (GridIntervals() > 100000000L)
    Fail("sim.t_end", sim.t_end, "give at most 1e8 grid intervals");
}

}  // namespace tra
