// Parameters of one simulation: the plant, the sliding mass, the actuator,
// the controller, the sensor, the reference and the integrator.
//
// Every field is an option of `tra simulate` under the dotted name given in
// its comment (see src/io/options.cpp, the single list of options). The
// defaults written here are docs/model.md section 5, Case 1.
#pragma once

#include <cstdint>
#include <string>

namespace tra {

/// Friction law of the sliding mass (`mass.friction`).
enum class Friction {
  kCoulomb,  ///< Coulomb friction with stiction, three modes (docs/model.md 1) [choice, default]
  kPaper,    ///< literal paper eq. 27: a_m = g sin(phi) - mu_k g cos(phi)
};

enum class ControllerType { kPid, kAismc };              ///< `controller.type`
enum class Adaptation { kGradient, kAlgebraic, kNone };  ///< `controller.adaptation`
enum class Switching { kSat, kSign };                    ///< `controller.switching`
enum class ReferenceType { kConstant, kCosine };         ///< `reference.type`
/// `sim.method`: CVODE's Adams or BDF, or the explicit Dormand-Prince 5(4) of src/sim/dopri5.
enum class Method { kAdams, kBdf, kDopri5 };
/// How the sampled controller's held command enters the integration (`sim.hold`).
enum class HoldMethod {
  kExact,    ///< its part of phi is a known polynomial, integrated exactly outside the stepped state
  kRestart,  ///< the integrator restarted at every sample instant with the new command
};

/// Rigid body: phi'' = l * u_a + f_r.
struct PlantParams {
  double l = 0.5;    ///< `plant.l` half wing span, lever arm of the thrust [m]
  double J_b = 1.25; ///< `plant.J_b` body inertia, only for the thrust split dT = u_a J_b [kg m^2]
  double g = 9.81;   ///< `plant.g` gravity [m/s^2]
};

/// The mass sliding along the wing; f_r = l_m m g cos(phi) / J_m.
struct MassParams {
  double m = 3.0;       ///< `mass.m` [kg]
  double J_m = 1.25;    ///< `mass.J_m` inertia in the disturbance term [kg m^2]
  double l_init = -0.1; ///< `mass.l_init` initial position [m]
  double v_init = 0.0;  ///< `mass.v_init` initial velocity [m/s]
  double mu_k = 0.08;   ///< `mass.mu_k` kinetic friction coefficient [-]
  double mu_s = 0.08;   ///< `mass.mu_s` static friction coefficient [-]
  double l_max = 0.5;   ///< `mass.l_max` end stops at |l_m| = l_max [m]
  Friction friction = Friction::kCoulomb;  ///< `mass.friction`
};

/// The actuator between the controller and the plant (docs/model.md 1 and 7):
///   u_a = clamp(u_cmd, -u_max, u_max)                  (tau = 0, ideal)
///   u_a' = (clamp(u_cmd, -u_max, u_max) - u_a) / tau     (tau > 0), u_a(0) = 0
///   phi'' = l * effectiveness * u_a + f_r
struct ActuatorParams {
  double u_max = 30.0;         ///< `actuator.u_max` limit of u [rad/s^2]
  double effectiveness = 1.0;  ///< `actuator.effectiveness` eta, loss of rotor effectiveness [-]
  double tau = 0.0;            ///< `actuator.tau` first-order lag of the applied input [s]; 0 = ideal
  bool lagged() const { return tau > 0.0; }
};

struct ControllerParams {
  ControllerType type = ControllerType::kAismc;  ///< `controller.type`
  double sample_time = 0.001;  ///< `controller.sample_time` Ts [s]; 0 = continuous controller
  double kP = 250.0;           ///< `controller.kP` [1/s^2]
  double kI = 50.0;            ///< `controller.kI` [1/s^3]
  double kD = 140.0;           ///< `controller.kD` [1/s]
  double k1 = 15.0;            ///< `controller.k1` [1/s]
  double k2 = 40.0;            ///< `controller.k2` [1/s^2]
  double C = 15.0;             ///< `controller.C` switching gain [rad/s^2]
  double Gamma = 0.5;          ///< `controller.Gamma` boundary layer of sat [rad/s]
  double gamma = 1.0;          ///< `controller.gamma` adaptation gain [1/s]
  Adaptation adaptation = Adaptation::kGradient;  ///< `controller.adaptation`
  Switching switching = Switching::kSat;          ///< `controller.switching`
  double f_hat_init = 0.0;     ///< `controller.f_hat_init` [rad/s^2]
  /// `controller.delay_samples` d: the command computed at t_k is applied on
  /// [t_{k+d}, t_{k+d+1}), 0 before t_d (sampled mode only) [samples]
  long delay_samples = 0;
};

struct SensorParams {
  double noise_std_deg = 0.115;      ///< `sensor.noise_std_deg` angle noise [deg]
  double rate_noise_std_deg = 0.0;   ///< `sensor.rate_noise_std_deg` gyro noise [deg/s]
  std::uint64_t seed = 1;            ///< `sensor.seed`
  std::string noise_file;            ///< `sensor.noise_file` CSV k,n_phi,n_rate [rad, rad/s]
};

struct ReferenceParams {
  ReferenceType type = ReferenceType::kConstant;  ///< `reference.type`
  double value_deg = -5.0;      ///< `reference.value_deg` [deg]
  double amplitude_deg = 5.0;   ///< `reference.amplitude_deg` [deg]
  double omega = 1.0;           ///< `reference.omega` [rad/s]
  double offset_deg = 0.0;      ///< `reference.offset_deg` [deg]
  double phase_deg = 0.0;       ///< `reference.phase_deg` [deg]: phi_d = offset + amplitude cos(omega t + phase)
};

/// Continuous mode: the least time constant Gamma / C of the AISMC's boundary
/// layer [s]. Inside the layer s' = -(C / Gamma) s; a thinner layer makes the
/// ODE as stiff as sign switching and the run takes millions of steps.
constexpr double kMinContinuousLayerTime = 1e-4;

struct SimParams {
  double t_end = 10.0;      ///< `sim.t_end` [s]
  double phi0_deg = -10.0;  ///< `sim.phi0_deg` [deg]
  double phi_dot0 = 0.0;    ///< `sim.phi_dot0` [rad/s]
  double output_dt = 0.001; ///< `sim.output_dt` output grid of continuous mode [s]
  double rtol = 1e-10;      ///< `sim.rtol` relative tolerance of the integrator [-]
  double atol = 1e-12;      ///< `sim.atol` absolute tolerance of the integrator [SI]
  Method method = Method::kAdams;  ///< `sim.method`
  HoldMethod hold = HoldMethod::kExact;  ///< `sim.hold`
  long max_steps = 10000000;  ///< `sim.max_steps` integrator steps of a continuous run before it fails
  /// `sim.lanes`: sampled dopri5 runs of an ensemble stepped together (src/sim/lanes): 1, 2, 4, 8, or
  /// 0 = auto (the widest the CPU offers). It changes no result, only the speed.
  int lanes = 0;
  /// `sim.sensitivity` options ("a,b,c") whose derivatives `tra simulate`
  /// computes (model/params_of.hpp); empty for none
  std::string sensitivity;
};

/// Everything one simulation needs. One value is one independent run.
struct Params {
  PlantParams plant;
  MassParams mass;
  ActuatorParams actuator;
  ControllerParams controller;
  SensorParams sensor;
  ReferenceParams reference;
  SimParams sim;

  /// Checks every field (the rules of model/options.cpp) and the rules between fields.
  /// @throws config::InvalidOption naming the option, its value and the rule.
  void Validate() const;

  bool continuous() const { return controller.sample_time == 0.0; }
  /// Number of sample (sampled mode) or output (continuous mode) intervals.
  long GridIntervals() const;
  /// Grid spacing: Ts in sampled mode, sim.output_dt in continuous mode.
  double GridStep() const { return continuous() ? sim.output_dt : controller.sample_time; }
};

/// "pid" / "aismc": the values of controller.type.
const char* ControllerName(ControllerType type);
/// "adams", "bdf", "dopri5": sim.method's value.
const char* MethodName(Method method);
/// "PID" / "AISMC", for text.
const char* ControllerLabel(ControllerType type);

constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * (kPi / 180.0); }
constexpr double RadToDeg(double rad) { return rad * (180.0 / kPi); }

}  // namespace tra
