// The parameters of a run with each numeric option of the dynamics held as a
// scalar T (a Dual, src/sim/dual.hpp), for the derivatives of a run with
// respect to options. ParamsOf<T> is a Params (every choice, count and
// method as given) whose numeric fields are shadowed by T copies of the same
// name, so that the generic code of the plant and the controller reads
// p.mass.mu_k, p.controller.k1, ... from either.
#pragma once

#include <string>
#include <vector>

#include "model/params.hpp"

namespace tra {

template <class T>
struct PlantOf : PlantParams {
  T l, J_b, g;
  PlantOf() = default;
  explicit PlantOf(const PlantParams& b) : PlantParams(b), l(b.l), J_b(b.J_b), g(b.g) {}
};
template <class T>
struct MassOf : MassParams {
  T m, J_m, l_init, v_init, mu_k, mu_s, l_max;
  MassOf() = default;
  explicit MassOf(const MassParams& b)
      : MassParams(b), m(b.m), J_m(b.J_m), l_init(b.l_init), v_init(b.v_init), mu_k(b.mu_k), mu_s(b.mu_s),
        l_max(b.l_max) {}
};
template <class T>
struct ActuatorOf : ActuatorParams {
  T u_max, effectiveness, tau;
  ActuatorOf() = default;
  explicit ActuatorOf(const ActuatorParams& b)
      : ActuatorParams(b), u_max(b.u_max), effectiveness(b.effectiveness), tau(b.tau) {}
};
template <class T>
struct ControllerOf : ControllerParams {
  T kP, kI, kD, k1, k2, C, Gamma, gamma, f_hat_init;
  ControllerOf() = default;
  explicit ControllerOf(const ControllerParams& b)
      : ControllerParams(b), kP(b.kP), kI(b.kI), kD(b.kD), k1(b.k1), k2(b.k2), C(b.C), Gamma(b.Gamma),
        gamma(b.gamma), f_hat_init(b.f_hat_init) {}
};
template <class T>
struct ReferenceOf : ReferenceParams {
  T value_deg, amplitude_deg, omega, offset_deg, phase_deg;
  ReferenceOf() = default;
  explicit ReferenceOf(const ReferenceParams& b)
      : ReferenceParams(b), value_deg(b.value_deg), amplitude_deg(b.amplitude_deg), omega(b.omega),
        offset_deg(b.offset_deg), phase_deg(b.phase_deg) {}
};
template <class T>
struct SimOf : SimParams {
  T phi0_deg, phi_dot0;
  SimOf() = default;
  explicit SimOf(const SimParams& b) : SimParams(b), phi0_deg(b.phi0_deg), phi_dot0(b.phi_dot0) {}
};

template <class T>
struct ParamsOf : Params {
  PlantOf<T> plant;
  MassOf<T> mass;
  ActuatorOf<T> actuator;
  ControllerOf<T> controller;
  ReferenceOf<T> reference;
  SimOf<T> sim;
  explicit ParamsOf(const Params& b)
      : Params(b), plant(b.plant), mass(b.mass), actuator(b.actuator), controller(b.controller),
        reference(b.reference), sim(b.sim) {}
  bool continuous() const { return Params::continuous(); }
};

/// The parameter type of scalar T: Params for double, ParamsOf<T> otherwise.
template <class T>
struct ParamsForT {
  using type = ParamsOf<T>;
};
template <>
struct ParamsForT<double> {
  using type = Params;
};
template <class T>
using ParamsFor = typename ParamsForT<T>::type;

/// The numeric options a run can be differentiated by, in the order of
/// NumericField's ids.
inline const std::vector<std::string>& DifferentiableOptions() {
  static const std::vector<std::string> names = {
      "plant.l",          "plant.J_b",         "plant.g",         "mass.m",
      "mass.J_m",         "mass.l_init",       "mass.v_init",     "mass.mu_k",
      "mass.mu_s",        "mass.l_max",        "actuator.u_max",  "actuator.effectiveness",
      "actuator.tau",     "controller.kP",     "controller.kI",   "controller.kD",
      "controller.k1",    "controller.k2",     "controller.C",    "controller.Gamma",
      "controller.gamma", "controller.f_hat_init", "reference.value_deg", "reference.amplitude_deg",
      "reference.omega",  "reference.offset_deg", "reference.phase_deg", "sim.phi0_deg",
      "sim.phi_dot0"};
  return names;
}

/// The field of option `id` (an index of DifferentiableOptions) in p, a
/// Params or a ParamsOf<T>; null for an id out of range.
template <class Pr>
auto* NumericField(Pr& p, int id) {
  using Ptr = decltype(&p.plant.l);
  switch (id) {
    case 0: return &p.plant.l;
    case 1: return &p.plant.J_b;
    case 2: return &p.plant.g;
    case 3: return &p.mass.m;
    case 4: return &p.mass.J_m;
    case 5: return &p.mass.l_init;
    case 6: return &p.mass.v_init;
    case 7: return &p.mass.mu_k;
    case 8: return &p.mass.mu_s;
    case 9: return &p.mass.l_max;
    case 10: return &p.actuator.u_max;
    case 11: return &p.actuator.effectiveness;
    case 12: return &p.actuator.tau;
    case 13: return &p.controller.kP;
    case 14: return &p.controller.kI;
    case 15: return &p.controller.kD;
    case 16: return &p.controller.k1;
    case 17: return &p.controller.k2;
    case 18: return &p.controller.C;
    case 19: return &p.controller.Gamma;
    case 20: return &p.controller.gamma;
    case 21: return &p.controller.f_hat_init;
    case 22: return &p.reference.value_deg;
    case 23: return &p.reference.amplitude_deg;
    case 24: return &p.reference.omega;
    case 25: return &p.reference.offset_deg;
    case 26: return &p.reference.phase_deg;
    case 27: return &p.sim.phi0_deg;
    case 28: return &p.sim.phi_dot0;
    default: return static_cast<Ptr>(nullptr);
  }
}

/// At most this many options in one run with derivatives.
constexpr int kMaxSensitivityOptions = 8;

/// The options of `list` ("a,b,c", spaces allowed), checked: each one of
/// DifferentiableOptions, none twice, at most kMaxSensitivityOptions, with a
/// derivative that exists at p (actuator.tau only with a lagged actuator).
/// @throws config::InvalidOption naming sim.sensitivity and the rule broken.
std::vector<std::string> ParseSensitivityOptions(const std::string& list, const Params& p);

/// Refuses sim.sensitivity in a command that computes no derivatives (every
/// command but `tra simulate`), rather than ignore it.
/// @throws config::InvalidOption naming sim.sensitivity and `command`.
void RefuseSensitivity(const Params& p, const std::string& command);

}  // namespace tra
