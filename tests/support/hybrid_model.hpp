// The hybrid model of docs/model.md for independent solvers: the
// right-hand side with its branches locked, the event functions, the
// transitions, and the sampled and continuous drivers, written from that
// page alone (it shares only the data types of src/model and src/sim with
// the simulator). What advances the state between two grid instants is a
// separate piece, the integrator, so that several schemes share one model
// and one event machinery:
//
//   FixedStepRk<Tableau>  equal steps of an explicit Runge-Kutta scheme with
//                         exact event location by re-integration (below);
//                         with the DOP853 tableau it is the reference solver
//                         (reference_solver.hpp), with RK4 a baseline of the
//                         benchmark (tests/bench).
//
// An integrator is a type with `void Integrate(Model& m, double ta, double tb)`
// that advances m.x from the grid instant ta to tb. It must treat every
// discontinuity of the right-hand side as an event: between events the field
// is evaluated with the current branch locked (Model::Derivative: the clamp,
// the boundary layer and the mass mode do not change inside a step), so every
// step integrates a smooth field. An event function g is "triggered" over an
// interval when g <= 0 at its start and g > 0 at its end (Model::Triggered);
// its time is located to the resolution of t, the transition is applied at
// the right end of the final bracket (where g is already > 0, so the function
// of the new mode that undoes the transition starts strictly negative) by
// Model::Handle, and the integration goes on from there.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "model/events.hpp"
#include "model/noise.hpp"
#include "model/params.hpp"

namespace tra::testing {

/// Work of one run of an independent solver.
struct WorkCounters {
  long steps = 0;        ///< accepted steps, including those cut short at an event
  long rhs_evals = 0;    ///< evaluations of the right-hand side (rejected and bisection trials included)
  long event_evals = 0;  ///< evaluations of the set of event functions
  long restarts = 0;     ///< integrator restarts (at events; a stepper with memory also at samples)
};

namespace hybrid {

// ---------------------------------------------------------------------------
// State of the ODE. The controller states (I, f_hat) only move with the
// continuous controller; in sampled mode their derivatives are zero and the
// controller keeps its own discrete states. The effort integral moves with
// the continuous controller and, in sampled mode, with a lagged actuator
// (docs/model.md 7: u_a is then not constant between samples). The applied input
// u_a is a state only with a lagged actuator (actuator.tau > 0), else its
// derivative is zero.

constexpr int kDim = 8;
using State = std::array<double, kDim>;
enum : int { kPhi = 0, kOmega, kLm, kVm, kInt, kFhat, kEffort, kUa };

/// Mass modes. Coulomb uses the first five, paper the last three.
enum class MassMode {
  kSlipPlus,      ///< coulomb, slipping toward +l
  kSlipMinus,     ///< coulomb, slipping toward -l
  kStuck,         ///< coulomb, stuck away from the stops
  kStuckAtPlus,   ///< coulomb, stuck at +l_max: may only break toward -l
  kStuckAtMinus,  ///< coulomb, stuck at -l_max: may only break toward +l
  kFree,          ///< paper, moving freely by eq. 27
  kAtPlusStop,    ///< paper, resting against +l_max
  kAtMinusStop,   ///< paper, resting against -l_max
};

/// Event functions; each triggers when it rises through zero.
enum class EventId {
  kVelocityZero,   ///< coulomb slipping: v_m reaches 0
  kStopPlus,       ///< l_m reaches +l_max
  kStopMinus,      ///< l_m reaches -l_max
  kBreakPlus,      ///< coulomb stuck: sin phi - mu_s cos phi rises through 0
  kBreakMinus,     ///< coulomb stuck: -sin phi - mu_s cos phi rises through 0
  kLeavePlusStop,  ///< paper at +l_max: a_m turns inward (-a_m rises through 0)
  kLeaveMinusStop, ///< paper at -l_max: a_m turns inward
  kClampEnter,     ///< continuous: |u_cmd| rises through u_max (branch linear -> +-1)
  kClampEnterNeg,
  kClampLeave,     ///< continuous: |u_cmd| falls through u_max (branch +-1 -> linear)
  kSatEnter,       ///< continuous, sat: s rises through +Gamma
  kSatEnterNeg,    ///< continuous, sat: s falls through -Gamma
  kSatLeave,       ///< continuous, sat: |s| falls through Gamma
  kCount,
};

constexpr int kMaxEvents = 8;
struct EventValue {
  EventId id;
  double g;
};
struct EventList {
  std::array<EventValue, kMaxEvents> v;
  int n = 0;
  void Add(EventId id, double g) { v[n++] = {id, g}; }
};

inline double Sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }
inline double Sat(double s, double width) { return std::fabs(s) < width ? s / width : Sign(s); }

/// Commands of the continuous controller at one state.
struct Command {
  double u_cmd = 0, s = 0, f_hat = 0, e = 0, ed = 0;
};

/// The model, its discrete state and the drivers. One value is one run.
class Model {
 public:
  /// @throws std::invalid_argument for a continuous controller with sign
  ///         switching (ill-posed, docs/model.md 3), Coulomb friction with
  ///         mu_k > mu_s, or a non-positive grid step.
  explicit Model(const Params& p) : p_(p) {
    continuous_ = p.controller.sample_time == 0.0;
    smc_ = p.controller.type == ControllerType::kAismc;
    coulomb_ = p.mass.friction == Friction::kCoulomb;
    if (continuous_ && smc_ && p.controller.switching == Switching::kSign)
      throw std::invalid_argument(
          "hybrid model: sign switching with a continuous controller is ill-posed");
    if (coulomb_ && p.mass.mu_k > p.mass.mu_s)
      throw std::invalid_argument("hybrid model: coulomb friction needs mu_k <= mu_s");
    step_ = continuous_ ? p.sim.output_dt : p.controller.sample_time;
    if (!(step_ > 0)) throw std::invalid_argument("hybrid model: grid step must be > 0");
  }

  const Params& params() const { return p_; }
  bool continuous() const { return continuous_; }
  /// Number of grid intervals N (t_k = k * step, k = 0..N).
  long GridIntervals() const { return std::llround(p_.sim.t_end / step_); }

  /// Runs the whole simulation with `integrator`, the sensor noise `noise`
  /// (sample k used at sample k; missing samples are zero; ignored with the
  /// continuous controller), and hands every grid row to `sink(row)`.
  template <class Integrator, class Sink>
  void Run(Integrator& integrator, const std::vector<NoiseSample>& noise, Sink&& sink) {
    const long n = GridIntervals();
    x.fill(0.0);
    x[kPhi] = DegToRad(p_.sim.phi0_deg);
    x[kOmega] = p_.sim.phi_dot0;
    x[kLm] = p_.mass.l_init;
    x[kVm] = p_.mass.v_init;
    InitMass();
    if (continuous_) {
      RunContinuous(n, integrator, sink);
    } else {
      RunSampled(n, integrator, noise, sink);
    }
  }

  // ---- what integrators use -------------------------------------------------
  /// The continuous state; integrators advance it.
  State x{};
  /// Work done so far (integrators add their steps and restarts).
  mutable WorkCounters work;
  /// Mass events in time order.
  std::vector<MassEvent> events;
  /// integral of u_a^2 over [0, t_N] (sampled: sum_{k<N} u_k^2 Ts; lagged actuator: the integral).
  double effort = 0;
  /// Time in [0, t_N] with |u_cmd| >= u_max.
  double saturated_time = 0;

  /// The field on the current (locked) branches.
  State Derivative(double t, const State& xs) const {
    ++work.rhs_evals;
    State d{};
    double u_target = u_hold_;  // clamp(u_cmd), delayed in sampled mode
    if (continuous_) {
      const Command cmd = ContinuousCommand(t, xs, true);
      u_target = LockedActuator(cmd.u_cmd);
      d[kInt] = cmd.e;
      if (smc_ && p_.controller.adaptation == Adaptation::kGradient)
        d[kFhat] = p_.controller.gamma * cmd.s;
    }
    // docs/model.md 7: u_a' = (clamp(u_cmd) - u_a) / tau, or u_a = clamp(u_cmd) when tau = 0.
    const double u_a = Lagged() ? xs[kUa] : u_target;
    if (Lagged()) d[kUa] = (u_target - xs[kUa]) / p_.actuator.tau;
    if (continuous_ || Lagged()) d[kEffort] = u_a * u_a;
    d[kPhi] = xs[kOmega];
    d[kOmega] = p_.plant.l * p_.actuator.effectiveness * u_a + Disturbance(xs);
    if (MassMoves()) {
      d[kLm] = xs[kVm];
      d[kVm] = MassAcceleration(xs);
    }
    return d;
  }

  /// The event functions of the current discrete state.
  EventList Events(double t, const State& xs) const {
    ++work.event_evals;
    EventList ev;
    const double lmax = p_.mass.l_max;
    switch (mass_) {
      case MassMode::kSlipPlus:
        ev.Add(EventId::kVelocityZero, -xs[kVm]);
        ev.Add(EventId::kStopPlus, xs[kLm] - lmax);
        break;
      case MassMode::kSlipMinus:
        ev.Add(EventId::kVelocityZero, xs[kVm]);
        ev.Add(EventId::kStopMinus, -lmax - xs[kLm]);
        break;
      case MassMode::kStuck:
        ev.Add(EventId::kBreakPlus, BreakPlus(xs));
        ev.Add(EventId::kBreakMinus, BreakMinus(xs));
        break;
      case MassMode::kStuckAtPlus: ev.Add(EventId::kBreakMinus, BreakMinus(xs)); break;
      case MassMode::kStuckAtMinus: ev.Add(EventId::kBreakPlus, BreakPlus(xs)); break;
      case MassMode::kFree:
        ev.Add(EventId::kStopPlus, xs[kLm] - lmax);
        ev.Add(EventId::kStopMinus, -lmax - xs[kLm]);
        break;
      case MassMode::kAtPlusStop: ev.Add(EventId::kLeavePlusStop, -PaperAcceleration(xs)); break;
      case MassMode::kAtMinusStop: ev.Add(EventId::kLeaveMinusStop, PaperAcceleration(xs)); break;
    }
    if (continuous_) {
      const Command cmd = ContinuousCommand(t, xs, true);
      const double m = p_.actuator.u_max;
      if (clamp_branch_ == 0) {
        ev.Add(EventId::kClampEnter, cmd.u_cmd - m);
        ev.Add(EventId::kClampEnterNeg, -m - cmd.u_cmd);
      } else if (clamp_branch_ > 0) {
        ev.Add(EventId::kClampLeave, m - cmd.u_cmd);
      } else {
        ev.Add(EventId::kClampLeave, cmd.u_cmd + m);
      }
      if (smc_) {
        const double gw = p_.controller.Gamma;
        if (sat_branch_ == 0) {
          ev.Add(EventId::kSatEnter, cmd.s - gw);
          ev.Add(EventId::kSatEnterNeg, -gw - cmd.s);
        } else if (sat_branch_ > 0) {
          ev.Add(EventId::kSatLeave, gw - cmd.s);
        } else {
          ev.Add(EventId::kSatLeave, cmd.s + gw);
        }
      }
    }
    return ev;
  }

  /// Function i rose through zero between the interval start and `now`.
  static bool Fired(const EventList& start, const EventList& now, int i) {
    return start.v[i].g <= 0 && now.v[i].g > 0;
  }
  static bool Triggered(const EventList& start, const EventList& now) {
    for (int i = 0; i < start.n; ++i)
      if (Fired(start, now, i)) return true;
    return false;
  }

  /// Bookkeeping over a completed portion of length dt of the integration.
  void Advance(double dt) {
    if (continuous_ && clamp_branch_ != 0) saturated_time += dt;
  }

  /// Applies, at time t to the state x, the transitions of every function
  /// triggered between `start` and `now` (the lists of one discrete state).
  void Handle(double t, const EventList& start, const EventList& now) {
    bool fired[static_cast<int>(EventId::kCount)] = {};
    for (int i = 0; i < start.n; ++i)
      if (Fired(start, now, i)) fired[static_cast<int>(start.v[i].id)] = true;
    auto is = [&](EventId id) { return fired[static_cast<int>(id)]; };

    // The mass: one transition; a stop reached with v = 0 is a stop.
    if (is(EventId::kStopPlus)) {
      EnterStop(t, +1);
    } else if (is(EventId::kStopMinus)) {
      EnterStop(t, -1);
    } else if (is(EventId::kVelocityZero)) {
      VelocityZero(t);
    } else if (is(EventId::kBreakPlus)) {
      Record(t, EventKind::kBreakPlus);
      mass_ = MassMode::kSlipPlus;
    } else if (is(EventId::kBreakMinus)) {
      Record(t, EventKind::kBreakMinus);
      mass_ = MassMode::kSlipMinus;
    } else if (is(EventId::kLeavePlusStop)) {
      Record(t, EventKind::kBreakMinus);
      mass_ = MassMode::kFree;
    } else if (is(EventId::kLeaveMinusStop)) {
      Record(t, EventKind::kBreakPlus);
      mass_ = MassMode::kFree;
    }
    if (is(EventId::kClampEnter)) clamp_branch_ = 1;
    if (is(EventId::kClampEnterNeg)) clamp_branch_ = -1;
    if (is(EventId::kClampLeave)) clamp_branch_ = 0;
    if (is(EventId::kSatEnter)) sat_branch_ = 1;
    if (is(EventId::kSatEnterNeg)) sat_branch_ = -1;
    if (is(EventId::kSatLeave)) sat_branch_ = 0;
  }

 private:
  // ---- reference (docs/model.md 2) ---------------------------------------------
  struct Ref {
    double r, rd, rdd;
  };
  Ref Reference(double t) const {
    const auto& ref = p_.reference;
    if (ref.type == ReferenceType::kConstant) return {DegToRad(ref.value_deg), 0.0, 0.0};
    const double a = DegToRad(ref.amplitude_deg), w = ref.omega, phase = DegToRad(ref.phase_deg);
    return {DegToRad(ref.offset_deg) + a * std::cos(w * t + phase), -a * w * std::sin(w * t + phase),
            -a * w * w * std::cos(w * t + phase)};
  }

  // ---- plant (docs/model.md 1) -------------------------------------------------
  bool Lagged() const { return p_.actuator.tau > 0; }
  double Disturbance(const State& xs) const {
    return xs[kLm] * p_.mass.m * p_.plant.g * std::cos(xs[kPhi]) / p_.mass.J_m;
  }
  double BreakPlus(const State& xs) const {
    return std::sin(xs[kPhi]) - p_.mass.mu_s * std::cos(xs[kPhi]);
  }
  double BreakMinus(const State& xs) const {
    return -std::sin(xs[kPhi]) - p_.mass.mu_s * std::cos(xs[kPhi]);
  }
  /// a_m while slipping toward `dir` (coulomb) or moving freely (paper, dir = +1).
  double SlipAcceleration(const State& xs, double dir) const {
    return p_.plant.g * (std::sin(xs[kPhi]) - dir * p_.mass.mu_k * std::cos(xs[kPhi]));
  }
  double PaperAcceleration(const State& xs) const { return SlipAcceleration(xs, 1.0); }

  double MassAcceleration(const State& xs) const {
    switch (mass_) {
      case MassMode::kSlipPlus: return SlipAcceleration(xs, 1.0);
      case MassMode::kSlipMinus: return SlipAcceleration(xs, -1.0);
      case MassMode::kFree: return PaperAcceleration(xs);
      default: return 0.0;
    }
  }
  bool MassMoves() const {
    return mass_ == MassMode::kSlipPlus || mass_ == MassMode::kSlipMinus ||
           mass_ == MassMode::kFree;
  }
  int MassModeValue(const State& xs) const {
    switch (mass_) {
      case MassMode::kSlipPlus: return 1;
      case MassMode::kSlipMinus: return -1;
      case MassMode::kFree: return static_cast<int>(Sign(xs[kVm]));
      default: return 0;
    }
  }

  // ---- continuous controller (docs/model.md 4) ---------------------------------
  /// The command at (t, x). `locked`: evaluate the boundary layer on the
  /// branch sat_branch_ (extended smoothly past its kink) instead of by |s|.
  Command ContinuousCommand(double t, const State& xs, bool locked) const {
    const auto& c = p_.controller;
    const Ref ref = Reference(t);
    Command cmd;
    cmd.e = xs[kPhi] - ref.r;
    cmd.ed = xs[kOmega] - ref.rd;
    if (!smc_) {
      cmd.u_cmd = -(c.kP * cmd.e + c.kI * xs[kInt] + c.kD * cmd.ed);
      return cmd;
    }
    cmd.s = c.k1 * (cmd.e - e0_) + (cmd.ed - ed0_) + c.k2 * xs[kInt];
    cmd.f_hat = FHat(xs[kFhat], cmd.s);
    const double sw = locked ? (sat_branch_ == 0 ? cmd.s / c.Gamma : sat_branch_)
                             : Sat(cmd.s, c.Gamma);
    cmd.u_cmd = (-c.k2 * cmd.e - cmd.f_hat + ref.rdd - c.k1 * cmd.ed - c.C * sw) / p_.plant.l;
    return cmd;
  }
  double FHat(double f_hat_state, double s) const {
    switch (p_.controller.adaptation) {
      case Adaptation::kGradient: return f_hat_state;
      case Adaptation::kAlgebraic: return s;
      case Adaptation::kNone: return 0.0;
    }
    return 0.0;
  }
  double Clamp(double u) const {
    const double m = p_.actuator.u_max;
    return u > m ? m : (u < -m ? -m : u);
  }
  /// Actuator output on the locked clamp branch.
  double LockedActuator(double u_cmd) const {
    return clamp_branch_ == 0 ? u_cmd : clamp_branch_ * p_.actuator.u_max;
  }

  // ---- transitions ----------------------------------------------------------
  void Record(double t, EventKind kind) { events.push_back({t, kind}); }

  /// Perfectly inelastic impact at the stop `side` (+1: +l_max).
  void EnterStop(double t, int side) {
    x[kLm] = side * p_.mass.l_max;
    x[kVm] = 0.0;
    Record(t, side > 0 ? EventKind::kStopPlus : EventKind::kStopMinus);
    SettleAtStop(t, side);
  }

  /// The mass rests at the stop `side`; if it is already pushed inward it
  /// leaves at once (an event at the same time), otherwise it stays.
  void SettleAtStop(double t, int side) {
    const EventKind leave = side > 0 ? EventKind::kBreakMinus : EventKind::kBreakPlus;
    if (coulomb_) {
      const double g_leave = side > 0 ? BreakMinus(x) : BreakPlus(x);
      if (g_leave > 0) {
        Record(t, leave);
        mass_ = side > 0 ? MassMode::kSlipMinus : MassMode::kSlipPlus;
      } else {
        mass_ = side > 0 ? MassMode::kStuckAtPlus : MassMode::kStuckAtMinus;
      }
    } else {
      const double inward = -side * PaperAcceleration(x);
      if (inward > 0) {
        Record(t, leave);
        mass_ = MassMode::kFree;
      } else {
        mass_ = side > 0 ? MassMode::kAtPlusStop : MassMode::kAtMinusStop;
      }
    }
  }

  /// Coulomb: the slipping mass reaches v_m = 0.
  void VelocityZero(double t) {
    x[kVm] = 0.0;
    if (BreakPlus(x) <= 0 && BreakMinus(x) <= 0) {  // |sin phi| <= mu_s cos phi
      Record(t, EventKind::kStick);
      mass_ = MassMode::kStuck;
      return;
    }
    const double dir = Sign(std::sin(x[kPhi]));
    const MassMode next = dir > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
    if (dir == 0 || next == mass_)
      throw std::runtime_error("hybrid model: mass at rest keeps no consistent mode at t = " +
                               std::to_string(t));
    Record(t, EventKind::kReverse);
    mass_ = next;
  }

  /// Initial mode (docs/model.md 1). At a stop: an outward initial velocity is an
  /// impact at t = 0 (event); at rest against a stop the mass stays there
  /// unless it is pushed inward.
  void InitMass() {
    const double lmax = p_.mass.l_max;
    const double v = x[kVm];
    const int at_stop = x[kLm] >= lmax ? 1 : (x[kLm] <= -lmax ? -1 : 0);
    if (at_stop != 0 && v * at_stop > 0) {
      EnterStop(0.0, at_stop);
      return;
    }
    if (at_stop != 0 && v == 0) {
      x[kLm] = at_stop * lmax;
      const bool pushed_inward =
          coulomb_ ? (at_stop > 0 ? BreakMinus(x) : BreakPlus(x)) > 0
                   : -at_stop * PaperAcceleration(x) > 0;
      if (!pushed_inward) {
        mass_ = coulomb_ ? (at_stop > 0 ? MassMode::kStuckAtPlus : MassMode::kStuckAtMinus)
                         : (at_stop > 0 ? MassMode::kAtPlusStop : MassMode::kAtMinusStop);
        return;
      }
      // pushed inward: the rule away from the stops below gives the inward mode
    }
    if (!coulomb_) {
      mass_ = MassMode::kFree;
      return;
    }
    if (v != 0) {
      mass_ = v > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
    } else if (BreakPlus(x) <= 0 && BreakMinus(x) <= 0) {
      mass_ = MassMode::kStuck;
    } else {
      mass_ = std::sin(x[kPhi]) > 0 ? MassMode::kSlipPlus : MassMode::kSlipMinus;
    }
  }

  // ---- the two drivers ------------------------------------------------------
  /// @param u the applied input at t (docs/model.md 7).
  TrajectoryRow Row(double t, double phi_ref, double phi_meas, double u_cmd, double u, double s,
                    double f_hat) const {
    TrajectoryRow row;
    row.t = t;
    row.phi = x[kPhi];
    row.phi_dot = x[kOmega];
    row.l_m = x[kLm];
    row.l_m_dot = x[kVm];
    row.phi_ref = phi_ref;
    row.phi_meas = phi_meas;
    row.u_cmd = u_cmd;
    row.u = u;
    row.s = s;
    row.f_hat = f_hat;
    row.f_r = Disturbance(x);
    row.mass_mode = MassModeValue(x);
    return row;
  }

  template <class Integrator, class Sink>
  void RunSampled(long n, Integrator& integrator, const std::vector<NoiseSample>& noise, Sink& sink) {
    const auto& c = p_.controller;
    const double ts = c.sample_time;
    double integral = 0, f_hat_state = c.f_hat_init, e_prev = 0, s_prev = 0;
    double e0 = 0, ed0 = 0;
    long saturated = 0;
    std::vector<double> commands;  // clamp(u_cmd_k), k = 0, 1, ...: the delay line
    const long d = c.delay_samples;
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * ts;
      const NoiseSample ns = k < static_cast<long>(noise.size()) ? noise[k] : NoiseSample{};
      const double y = x[kPhi] + ns.n_phi;
      const double r = x[kOmega] + ns.n_rate;
      const Ref ref = Reference(t);
      const double e = y - ref.r, ed = r - ref.rd;
      if (k == 0) {
        e0 = e;
        ed0 = ed;
      } else {
        integral += ts * e_prev;
        f_hat_state += c.gamma * ts * s_prev;
      }
      double u_cmd, s = 0, f_hat = 0;
      if (!smc_) {
        u_cmd = -(c.kP * e + c.kI * integral + c.kD * ed);
      } else {
        // Grouped so that s_0 is exactly 0 (sign(s_0) = 0 matters with sign switching).
        s = c.k1 * (e - e0) + (ed - ed0) + c.k2 * integral;
        f_hat = FHat(f_hat_state, s);
        const double sw = c.switching == Switching::kSat ? Sat(s, c.Gamma) : Sign(s);
        u_cmd = (-c.k2 * e - f_hat + ref.rdd - c.k1 * ed - c.C * sw) / p_.plant.l;
      }
      // docs/model.md 7: the command computed at t_k is applied on [t_{k+d}, t_{k+d+1}), 0 before t_d.
      commands.push_back(Clamp(u_cmd));
      u_hold_ = k >= d ? commands[static_cast<size_t>(k - d)] : 0.0;
      sink(Row(t, ref.r, y, u_cmd, Lagged() ? x[kUa] : u_hold_, s, f_hat));
      if (k == n) break;
      if (!Lagged()) effort += u_hold_ * u_hold_ * ts;
      if (std::fabs(u_cmd) >= p_.actuator.u_max) ++saturated;
      integrator.Integrate(*this, t, static_cast<double>(k + 1) * ts);
      e_prev = e;
      s_prev = s;
    }
    saturated_time = ts * static_cast<double>(saturated);
    if (Lagged()) effort = x[kEffort];
  }

  template <class Integrator, class Sink>
  void RunContinuous(long n, Integrator& integrator, Sink& sink) {
    const double dt = p_.sim.output_dt;
    const Ref ref0 = Reference(0.0);
    e0_ = x[kPhi] - ref0.r;
    ed0_ = x[kOmega] - ref0.rd;
    x[kInt] = 0.0;
    x[kFhat] = (smc_ && p_.controller.adaptation == Adaptation::kGradient)
                   ? p_.controller.f_hat_init
                   : 0.0;
    x[kEffort] = 0.0;
    {
      const Command cmd = ContinuousCommand(0.0, x, false);
      const double m = p_.actuator.u_max, gw = p_.controller.Gamma;
      clamp_branch_ = cmd.u_cmd > m ? 1 : (cmd.u_cmd < -m ? -1 : 0);
      sat_branch_ = !smc_ ? 0 : (cmd.s > gw ? 1 : (cmd.s < -gw ? -1 : 0));
    }
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * dt;
      const Command cmd = ContinuousCommand(t, x, false);
      sink(Row(t, Reference(t).r, x[kPhi], cmd.u_cmd, Lagged() ? x[kUa] : Clamp(cmd.u_cmd), cmd.s, cmd.f_hat));
      if (k == n) break;
      integrator.Integrate(*this, t, static_cast<double>(k + 1) * dt);
    }
    effort = x[kEffort];
  }

  const Params& p_;
  bool continuous_ = false, smc_ = false, coulomb_ = true;
  double step_ = 0;

  MassMode mass_ = MassMode::kStuck;
  double u_hold_ = 0;    // sampled: the held actuator output
  int clamp_branch_ = 0; // continuous: -1, 0 (linear), +1
  int sat_branch_ = 0;   // continuous sat: -1, 0 (linear), +1
  double e0_ = 0, ed0_ = 0;
};

/// Equal steps of the explicit Runge-Kutta scheme `Tableau` (rk_tableau.hpp),
/// `substeps` per grid interval, with exact event location: when a step
/// triggers an event, the event time is found by bisection on the length of
/// the step (each trial re-integrates the step from its start with the
/// shortened length) down to the resolution of t.
template <class Tableau>
class FixedStepRk {
 public:
  /// @throws std::invalid_argument if substeps < 1.
  explicit FixedStepRk(int substeps) : substeps_(substeps) {
    if (substeps_ < 1) throw std::invalid_argument("fixed-step solver: substeps must be >= 1");
  }

  /// One step of length h from (t, x) on the current branches.
  static State Step(const Model& m, double t, const State& x, double h) {
    constexpr int s = Tableau::kStages;
    std::array<State, s> k;
    for (int i = 0; i < s; ++i) {
      State xi = x;
      for (int j = 0; j < i; ++j) {
        const double a = Tableau::kA[i][j];
        if (a == 0.0) continue;
        for (int q = 0; q < kDim; ++q) xi[q] += h * a * k[j][q];
      }
      k[i] = m.Derivative(t + Tableau::kC[i] * h, xi);
    }
    State out = x;
    for (int q = 0; q < kDim; ++q) {
      double sum = 0;
      for (int i = 0; i < s; ++i) sum += Tableau::kB[i] * k[i][q];
      out[q] += h * sum;
    }
    return out;
  }

  /// Integrates m.x from ta to tb (exact grid instants) with substeps equal
  /// steps, locating and applying every event on the way.
  void Integrate(Model& m, double ta, double tb) const {
    double t = ta;
    int j = 0;
    int events_here = 0;
    EventList g0 = m.Events(t, m.x);
    while (j < substeps_) {
      const double t_target = (j + 1 == substeps_) ? tb : ta + (j + 1) * ((tb - ta) / substeps_);
      const double h = t_target - t;
      if (h <= 0) {
        ++j;
        continue;
      }
      State x1 = Step(m, t, m.x, h);
      EventList g1 = m.Events(t_target, x1);
      ++m.work.steps;
      if (!Model::Triggered(g0, g1)) {
        m.Advance(h);
        t = t_target;
        m.x = x1;
        g0 = g1;  // the same function values at the next step's start
        ++j;
        continue;
      }
      // Bisection on the step length: not triggered at a, triggered at b.
      double a = 0, b = h;
      State xb = x1;
      EventList gb = g1;
      const double tol = 2 * std::numeric_limits<double>::epsilon() * (std::fabs(t) + h);
      while (b - a > tol) {
        const double mid = a + 0.5 * (b - a);
        if (!(mid > a && mid < b)) break;
        State xm = Step(m, t, m.x, mid);
        EventList gm = m.Events(t + mid, xm);
        if (Model::Triggered(g0, gm)) {
          b = mid;
          xb = xm;
          gb = gm;
        } else {
          a = mid;
        }
      }
      m.Advance(b);
      t = (b == h) ? t_target : t + b;
      m.x = xb;
      if (++events_here > 1000)
        throw std::runtime_error("fixed-step solver: events do not let time advance at t = " +
                                 std::to_string(t));
      m.Handle(t, g0, gb);
      ++m.work.restarts;
      g0 = m.Events(t, m.x);  // the functions of the new discrete state
    }
  }

 private:
  int substeps_;
};

}  // namespace hybrid
}  // namespace tra::testing
