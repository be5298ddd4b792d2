#include "sim/simulator.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "base/format.hpp"
#include "control/controller.hpp"
#include "metrics/metrics.hpp"
#include "model/plant.hpp"
#include "sim/cvode/cvode.hpp"
#include "sim/dopri5_impl.hpp"
#include "sim/near_angle.hpp"

namespace tra {

namespace {

// State layout. Sampled mode integrates the first four; continuous mode adds
// the controller's states and the effort quadrature, and with a lagged
// actuator (actuator.tau > 0) the applied input u_a.
enum : int { kPhi = 0, kOmega, kLm, kVm, kInt, kFhat, kEffort, kUa };
constexpr int kSampledDim = 4;
constexpr int kContinuousDim = 7;
constexpr int kLaggedDim = 8;
// Root slots: the mass's, then (continuous mode) the clamp's and the sat's.
constexpr int kClampRoot = kMassRoots;      // 4, 5
constexpr int kSatRoot = kMassRoots + 2;    // 6, 7
constexpr int kSampledRoots = kMassRoots;
constexpr int kContinuousRoots = kMassRoots + 4;

// Sampled mode: the held command's part of the motion, integrated exactly
// outside the stepped state. CVODE steps zeta = phi - q(t), where on the
// current piece (from the anchor time t_a) q'' = b u_a(t) - base exactly
// (b = l eta, the input's gain), so
//   zeta'' = base + f_r(zeta + q(t), l_m),
// with base = b u at the last restart. The jump of u at a sample instant
// then changes only the fourth derivative of zeta, not zeta, zeta' or the
// field's continuity, and CVODE keeps its history (order and step size)
// across sample instants instead of restarting at order 1 at every one.
// Ideal actuator: u_a = u_k, q is a parabola. Lagged actuator (tau > 0): on
// the piece u_a(t) = u_k + (u_a(t_a) - u_k) e^(-(t - t_a) / tau), exactly, and
// q gains the twice-integrated exponential
//   lag tau^2 (x - 1 + e^-x),  x = (t - t_a) / tau,  lag = b (u_a(t_a) - u_k).
struct HeldInput {
  double t_a = 0;    // start of the current polynomial piece
  double q_a = 0;    // q(t_a)
  double qd_a = 0;   // q'(t_a)
  double accel = 0;  // q'' on the piece: b u_k - base
  double base = 0;   // b u at the last restart, kept in the field of zeta
  double lag = 0;    // b (u_a(t_a) - u_k); 0 for the ideal actuator
  double tau = 0;    // actuator.tau
  double u_k = 0;    // the held command
  double ua_a = 0;   // u_a(t_a)
  double Q(double t) const {
    const double tau_ = t - t_a;
    const double q = q_a + tau_ * (qd_a + 0.5 * accel * tau_);
    if (lag == 0.0) return q;
    const double x = tau_ / tau;
    return q + lag * tau * tau * (x + std::expm1(-x));
  }
  double Qd(double t) const {
    const double qd = qd_a + accel * (t - t_a);
    return lag == 0.0 ? qd : qd - lag * tau * std::expm1(-(t - t_a) / tau);
  }
  /// The applied input u_a(t) of a lagged actuator.
  double Ua(double t) const { return u_k + (ua_a - u_k) * std::exp(-(t - t_a) / tau); }
};

// A piece from t_a, where q = q_a, q' = qd_a and the lagged actuator's output
// is ua, with the held command u.
HeldInput Piece(const Params& p, double t_a, double q_a, double qd_a, double base, double u, double ua) {
  const double gain = p.plant.l * p.actuator.effectiveness;
  HeldInput h{t_a, q_a, qd_a, gain * u - base, base};
  if (p.actuator.lagged()) {
    h.tau = p.actuator.tau;
    h.u_k = u;
    h.ua_a = ua;
    h.lag = gain * (ua - u);
  }
  return h;
}

// integral over [0, h] of u_a^2 for u_a(s) = u + (ua - u) e^(-s / tau):
//   u^2 h + 2 u c tau (1 - e^(-h/tau)) + c^2 tau / 2 (1 - e^(-2h/tau)),  c = ua - u.
double LaggedEffort(double u, double ua, double h, double tau) {
  const double c = ua - u;
  return u * u * h - 2.0 * u * c * tau * std::expm1(-h / tau) - 0.5 * c * c * tau * std::expm1(-2.0 * h / tau);
}

// The computation delay (controller.delay_samples = d): the command pushed at
// sample k comes out at sample k + d; 0 before the first one.
class DelayLine {
 public:
  explicit DelayLine(long d) : line_(static_cast<size_t>(d), 0.0) {}
  double Push(double u) {
    if (line_.empty()) return u;
    const double out = line_[next_];
    line_[next_] = u;
    next_ = (next_ + 1) % line_.size();
    return out;
  }

 private:
  std::vector<double> line_;
  size_t next_ = 0;
};

// |q| and |q'| above which the next sample restarts CVODE from the physical
// state (zeta = phi): keeps zeta of the size of phi, so the tolerances keep
// their meaning and no digits cancel in phi = zeta + q.
constexpr double kMaxHeldAngle = 0.5;  // rad
constexpr double kMaxHeldRate = 5.0;   // rad/s

// What the right-hand side and the root functions read: the parameters, the
// discrete state, and the held command (sampled mode).
struct Hybrid {
  const Params* p = nullptr;
  int dim = kSampledDim;  // of the stepped state
  MassMode mass;
  ContinuousBranches branches;
  HeldInput held;       // sampled mode
  double s_offset = 0;  // continuous mode: ed(0) + k1 e(0)
  double dist_gain = 0; // m g / J_m: f_r = l_m dist_gain cos(phi) (the explicit sampled field)

  // sin and cos of phi, kept for the last angle asked for: the root
  // functions are evaluated at a step's end, where dopri5 has just evaluated
  // the field (its last stage), and a sample's row is at the state where the
  // roots were last evaluated. The same phi gives the same numbers (libm's
  // sin and cos are those of its sincos).
  const Angle& AngleOf(double phi) const {
    if (!(phi == angle_.phi)) {
      angle_ = Angle(phi);
    } else if (!has_sin_) {
      angle_.sin = std::sin(phi);
    }
    has_sin_ = true;
    return angle_;
  }
  // The same with only its cos computed (its sin is not to be read): what
  // the field needs while the mass is at rest, and a row.
  const Angle& CosOf(double phi) const {
    if (!(phi == angle_.phi)) {
      angle_.phi = phi;
      angle_.cos = std::cos(phi);
      has_sin_ = false;
    }
    return angle_;
  }

  // The explicit integrator's sin and cos of phi (its field and root
  // functions), from the expansion of src/sim/near_angle.hpp; the same phi
  // gives the same numbers.
  const Angle& NearAngle(double phi) const {
    if (!(phi == angle_.phi && has_sin_)) angle_ = near_.Of(phi);
    has_sin_ = true;
    return angle_;
  }

 private:
  mutable Angle angle_{std::numeric_limits<double>::quiet_NaN()};
  mutable bool has_sin_ = true;
  mutable NearAngles near_;
};

// CVODE's error weights w_i = 1 / (rtol |y_i| + atol), as CVodeSStolerances
// computes them, in one loop instead of its four generic vector operations
// per step. Returns nonzero (CVODE then stops) if a weight is not positive.
int ErrorWeights(N_Vector y, N_Vector ewt, void* data) {
  const SimParams& sim = static_cast<const Hybrid*>(data)->p->sim;
  const double* x = N_VGetArrayPointer(y);
  double* w = N_VGetArrayPointer(ewt);
  const long n = N_VGetLength(y);
  for (long i = 0; i < n; ++i) {
    const double d = sim.rtol * std::fabs(x[i]) + sim.atol;
    if (!(d > 0)) return -1;
    w[i] = 1.0 / d;
  }
  return 0;
}

Command LawAt(const Hybrid& h, double t, const double* x) {
  return ContinuousCommand(*h.p, EvaluateReference(h.p->reference, t), x[kPhi], x[kOmega], x[kInt], x[kFhat],
                           h.s_offset, h.branches);
}

// Sampled mode: y = (zeta, zeta', l_m, v_m), phi = zeta + q(t). kNear: the
// explicit integrator's form, the angle from Hybrid::NearAngle and f_r with
// the run's gain m g / J_m (Hybrid::dist_gain) multiplied in instead of a
// division on every evaluation; else CVODE's, libm's angle and
// Disturbance().
template <bool kNear>
void SampledFieldOf(double t, const double* x, double* dx, void* data) {
  const Hybrid& h = *static_cast<const Hybrid*>(data);
  const Params& p = *h.p;
  const bool moving = h.mass.motion != MassMode::kStuck;
  const double angle = x[kPhi] + h.held.Q(t);
  // at rest: no acceleration, so CVODE's form computes no sin
  const Angle& phi = kNear ? h.NearAngle(angle) : (moving ? h.AngleOf(angle) : h.CosOf(angle));
  dx[kPhi] = x[kOmega];
  dx[kOmega] = h.held.base + (kNear ? (x[kLm] * h.dist_gain) * phi.cos : Disturbance(p, phi, x[kLm]));
  dx[kLm] = moving ? x[kVm] : 0.0;
  dx[kVm] = moving ? MassAcceleration(p.mass, p.plant.g, h.mass, phi) : 0.0;
}

template <bool kNear>
void SampledRootFunctionsOf(double t, const double* x, double* g, void* data) {
  const Hybrid& h = *static_cast<const Hybrid*>(data);
  const double angle = x[kPhi] + h.held.Q(t);
  MassRoots(h.p->mass, h.p->plant.g, h.mass, kNear ? h.NearAngle(angle) : h.AngleOf(angle), x[kLm], x[kVm], g);
}

void ContinuousField(double t, const double* x, double* dx, void* data) {
  const Hybrid& h = *static_cast<const Hybrid*>(data);
  const Params& p = *h.p;
  const ReferenceValue ref = EvaluateReference(p.reference, t);
  const Command cmd =
      ContinuousCommand(p, ref, x[kPhi], x[kOmega], x[kInt], x[kFhat], h.s_offset, h.branches);
  const double u_a = p.actuator.lagged() ? x[kUa] : cmd.u;
  const bool moving = h.mass.motion != MassMode::kStuck;
  const Angle& phi = moving ? h.AngleOf(x[kPhi]) : h.CosOf(x[kPhi]);  // at rest: no acceleration, no sin
  dx[kPhi] = x[kOmega];
  dx[kOmega] = p.plant.l * p.actuator.effectiveness * u_a + Disturbance(p, phi, x[kLm]);
  dx[kLm] = moving ? x[kVm] : 0.0;
  dx[kVm] = moving ? MassAcceleration(p.mass, p.plant.g, h.mass, phi) : 0.0;
  dx[kInt] = x[kPhi] - ref.phi_d;
  const bool gradient = p.controller.type == ControllerType::kAismc &&
                        p.controller.adaptation == Adaptation::kGradient;
  dx[kFhat] = gradient ? p.controller.gamma * cmd.s : 0.0;
  dx[kEffort] = u_a * u_a;
  if (p.actuator.lagged()) dx[kUa] = (cmd.u - x[kUa]) / p.actuator.tau;
}

// A kink at +-limit of z, on branch b: slot A ends the linear branch upward
// or ends the +1 branch; slot B likewise downward. All count rising roots.
void KinkRoots(double z, double limit, int b, double* g) {
  g[0] = b == 0 ? z - limit : (b > 0 ? limit - z : -1.0);
  g[1] = b == 0 ? -z - limit : (b < 0 ? z + limit : -1.0);
}

void ContinuousRootFunctions(double t, const double* x, double* g, void* data) {
  const Hybrid& h = *static_cast<const Hybrid*>(data);
  const Params& p = *h.p;
  MassRoots(p.mass, p.plant.g, h.mass, h.AngleOf(x[kPhi]), x[kLm], x[kVm], g);
  const Command cmd = LawAt(h, t, x);
  KinkRoots(cmd.u_cmd, p.actuator.u_max, h.branches.clamp, g + kClampRoot);
  if (p.controller.type == ControllerType::kAismc) {
    KinkRoots(cmd.s, p.controller.Gamma, h.branches.sat, g + kSatRoot);
  } else {
    g[kSatRoot] = g[kSatRoot + 1] = -1.0;
  }
}

// The explicit integrator's forms of the four, inlined into its stages.
struct SampledProblem {
  void Field(double t, const double* x, double* dx, void* data) const { SampledFieldOf<true>(t, x, dx, data); }
  void Roots(double t, const double* x, double* g, void* data) const { SampledRootFunctionsOf<true>(t, x, g, data); }
};
struct ContinuousProblem {
  void Field(double t, const double* x, double* dx, void* data) const { ContinuousField(t, x, dx, data); }
  void Roots(double t, const double* x, double* g, void* data) const { ContinuousRootFunctions(t, x, g, data); }
};
using SampledDopri5 = Dopri5Integrator<kSampledDim, SampledProblem>;
using ContinuousDopri5 = Dopri5Integrator<kContinuousDim, ContinuousProblem>;
using LaggedDopri5 = Dopri5Integrator<kLaggedDim, ContinuousProblem>;

// CVODE's forms of the four.
int SampledRhs(double t, N_Vector y, N_Vector ydot, void* data) {
  SampledFieldOf<false>(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), data);
  return 0;
}
int SampledRoots(double t, N_Vector y, double* g, void* data) {
  SampledRootFunctionsOf<false>(t, N_VGetArrayPointer(y), g, data);
  return 0;
}
int ContinuousRhs(double t, N_Vector y, N_Vector ydot, void* data) {
  ContinuousField(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), data);
  return 0;
}
int ContinuousRoots(double t, N_Vector y, double* g, void* data) {
  ContinuousRootFunctions(t, N_VGetArrayPointer(y), g, data);
  return 0;
}

// The tolerances of either integrator (CVODE's error weights from one loop).
void SetUp(CvodeIntegrator& cv, const Params& p, Hybrid& h) {
  cv.SetUserData(&h);
  cv.ResetStats();
  cv.SetTolerances(p.sim.rtol, p.sim.atol, &ErrorWeights);
}
template <int N, class Problem>
void SetUp(Dopri5Integrator<N, Problem>& cv, const Params& p, Hybrid& h) {
  cv.SetUserData(&h);
  cv.ResetStats();
  cv.SetTolerances(p.sim.rtol, p.sim.atol);
}

int NextBranch(int b, bool slot_a) { return b == 0 ? (slot_a ? 1 : -1) : 0; }

bool AllFinite(const double* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

// A run that stops because `what` ("the state", "the command") is no longer
// finite at t.
void StopNonFinite(SimResult& result, const char* what, double t) {
  result.status = Status::kNonFinite;
  result.t_fail = t;
  result.message = std::string(what) + " became non-finite at t = " + General(t, 17);
}

void StopSolverFailure(SimResult& result, const SolverError& e) {
  result.status = Status::kSolverFailure;
  result.t_fail = e.t();
  result.message = e.what();
}

// Common set-up of both modes: the initial continuous and discrete state.
void InitialState(const Params& p, double* x, MassMode& mode) {
  x[kPhi] = DegToRad(p.sim.phi0_deg);
  x[kOmega] = p.sim.phi_dot0;
  x[kLm] = p.mass.l_init;
  x[kVm] = p.mass.v_init;
  mode = InitialMassMode(p.mass, x[kPhi]);
  if (mode.motion == MassMode::kStuck) {
    x[kVm] = 0.0;
    if (mode.stop != 0) x[kLm] = mode.stop * p.mass.l_max;
  }
}

// Handles a root return of the mass's slots. Returns true if one was found.
bool HandleMassRoots(const Params& p, const int* found, double t, double* x, MassMode& mode,
                     std::vector<MassEvent>& events) {
  // A stop takes precedence over a velocity zero found at the same instant.
  static constexpr int kOrder[kMassRoots] = {1, 0, 2, 3};
  for (int slot : kOrder) {
    if (!found[slot]) continue;
    EventKind kinds[2];
    const int n = ApplyMassRoot(p.mass, slot, x[kPhi], mode, x[kLm], x[kVm], kinds);
    for (int i = 0; i < n; ++i) events.push_back({t, kinds[i]});
    return true;
  }
  return false;
}

// Remaining time below which a segment is not restarted: CVODE cannot take a
// step shorter than a few roundoffs of t, and the state moves by |f| dt.
bool TooClose(double t, double t_next) { return t_next - t <= 1e-13 * std::fmax(1.0, std::fabs(t_next)); }

// Transitions at one instant: a run whose events stop time from advancing
// (a mass that meets a stop again at once, a kink crossed back and forth)
// fails after kMaxEventsAtInstant of them instead of spinning for ever.
constexpr int kMaxEventsAtInstant = 1000;

class EventBudget {
 public:
  /// Counts a transition at t. @throws SolverError after kMaxEventsAtInstant in a row at one instant.
  void Note(double t) {
    count_ = TooClose(t_, t) ? count_ + 1 : 0;
    if (count_ == 0) t_ = t;
    if (count_ >= kMaxEventsAtInstant)
      throw SolverError(std::to_string(kMaxEventsAtInstant) + " transitions at t = " + General(t, 17) +
                            " without time advancing (the events make no progress)",
                        t);
  }

 private:
  double t_ = -1.0;
  int count_ = 0;
};

// Sampled mode between two samples: the discrete state and the held command
// (in h), the physical state x at the last sample or transition, and the
// stepped state z = (zeta, zeta', l_m, v_m), phi = zeta + q(t).
struct SampledState {
  Hybrid h;
  std::array<double, kSampledDim> x{};
  std::array<double, kSampledDim> z{};

  // x from z at t.
  void ToPhysical(double t) {
    x[kPhi] = z[kPhi] + h.held.Q(t);
    x[kOmega] = z[kOmega] + h.held.Qd(t);
    x[kLm] = z[kLm];
    x[kVm] = z[kVm];
  }
};

// Restarts the integrator at time `at` from the physical state x, with the
// held command u and the lagged actuator's output ua there: q = 0 from here,
// its acceleration in the field of zeta.
template <class Integrator>
void RestartHeld(Integrator& cv, SampledState& s, double at, double u, double ua) {
  const Params& p = *s.h.p;
  s.z = s.x;
  s.h.held = Piece(p, at, 0.0, 0.0, p.plant.l * p.actuator.effectiveness * u, u, ua);
  cv.Restart(at, s.z.data());
}

// Integrates up to the next sample instant t_next with the held command u,
// restarting at every transition of the mass. Returns the time reached.
template <class Integrator>
double IntegrateToSample(Integrator& cv, SampledState& s, double t_next, double u, std::vector<MassEvent>& events) {
  int found[kSampledRoots];
  double t = 0;
  EventBudget budget;
  cv.SetStopTime(t_next);
  while (true) {
    const IntegratorReturn flag = cv.Advance(t_next, t);
    std::copy(cv.state(), cv.state() + kSampledDim, s.z.begin());
    if (flag != IntegratorReturn::kRoot) break;
    budget.Note(t);
    cv.RootsFound(found);
    s.ToPhysical(t);
    HandleMassRoots(*s.h.p, found, t, s.x.data(), s.h.mass, events);
    // the mass changed mode: a new field, a new start
    RestartHeld(cv, s, t, u, s.h.p->actuator.lagged() ? s.h.held.Ua(t) : u);
    if (TooClose(t, t_next)) break;
    cv.SetStopTime(t_next);
  }
  return t;
}

// The row of sample instant t_k: the physical state, the measurement y, the
// command computed from it and the input u applied at t_k.
TrajectoryRow SampledRow(const SampledState& s, double t_k, const ReferenceValue& ref, double y, const Command& cmd,
                         double u) {
  const Params& p = *s.h.p;
  const auto& x = s.x;
  return TrajectoryRow{t_k,       x[kPhi], x[kOmega], x[kLm], x[kVm],
                       ref.phi_d, y,       cmd.u_cmd, u,      cmd.s,
                       cmd.f_hat, Disturbance(p, s.h.CosOf(x[kPhi]), x[kLm]), s.h.mass.Reported(x[kVm])};
}

template <class Integrator>
SimResult RunSampled(Integrator& cv, const Params& p, const RowObserver& observer,
                     const std::vector<NoiseSample>* noise) {
  SimResult result;
  SampledState s;
  s.h.p = &p;
  s.h.dist_gain = p.mass.m * p.plant.g / p.mass.J_m;
  SetUp(cv, p, s.h);
  int dirs[kSampledRoots];
  MassRootDirections(p.mass.friction, dirs);
  cv.SetRootDirections(dirs, kSampledRoots);

  InitialState(p, s.x.data(), s.h.mass);
  MetricsAccumulator metrics(p, s.x[kPhi]);
  SampledController controller(p);
  DelayLine delay(p.controller.delay_samples);
  const bool lagged = p.actuator.lagged();
  double ua = 0.0;  // lagged actuator: u_a(t_k), u_a(0) = 0
  NoiseGenerator generator(p.sensor.seed, DegToRad(p.sensor.noise_std_deg), DegToRad(p.sensor.rate_noise_std_deg));

  const long n = p.GridIntervals();
  const double ts = p.controller.sample_time;
  const bool restart_every_sample = p.sim.hold == HoldMethod::kRestart;
  result.status = Status::kOk;
  s.z = s.x;
  try {
    for (long k = 0; k <= n; ++k) {
      const double t_k = static_cast<double>(k) * ts;
      const double q = s.h.held.Q(t_k), qd = s.h.held.Qd(t_k);
      s.ToPhysical(t_k);
      const NoiseSample nk = noise ? (*noise)[static_cast<size_t>(k)] : generator.Next();
      const ReferenceValue ref = EvaluateReference(p.reference, t_k);
      const double y = s.x[kPhi] + nk.n_phi;
      const Command cmd = controller.Step(y, s.x[kOmega] + nk.n_rate, ref);
      const double applied = delay.Push(cmd.u);  // held on [t_k, t_k+1)
      if (lagged && k > 0) ua = s.h.held.Ua(t_k);
      const TrajectoryRow row = SampledRow(s, t_k, ref, y, cmd, lagged ? ua : applied);
      if (!std::isfinite(cmd.u_cmd)) {
        StopNonFinite(result, "the command", t_k);
        break;
      }
      metrics.Add(row);
      if (lagged) metrics.SetPendingEffort(LaggedEffort(applied, ua, ts, p.actuator.tau));
      if (observer) observer(row);
      ++result.rows;
      if (k == n) break;

      if (k == 0 || restart_every_sample || std::fabs(q) > kMaxHeldAngle || std::fabs(qd) > kMaxHeldRate) {
        RestartHeld(cv, s, t_k, applied, ua);
      } else {
        s.h.held = Piece(p, t_k, q, qd, s.h.held.base, applied, ua);
      }
      const double t = IntegrateToSample(cv, s, static_cast<double>(k + 1) * ts, applied, result.events);
      if (!AllFinite(s.z.data(), kSampledDim)) {
        StopNonFinite(result, "the state", t);
        break;
      }
    }
  } catch (const SolverError& e) {
    StopSolverFailure(result, e);
  }
  result.metrics = metrics.Finish();
  result.stats = cv.Stats();
  return result;
}

// Continuous mode: the initial state of the plant and of the controller
// (I = 0, f_hat = f_hat_init, no effort yet), the offset of s that makes
// s(0) = 0, and the branches of the two kinks at t = 0.
void InitialContinuousState(const Params& p, double* x, Hybrid& h) {
  InitialState(p, x, h.mass);
  x[kInt] = 0.0;
  x[kFhat] = p.controller.f_hat_init;
  x[kEffort] = 0.0;
  if (p.actuator.lagged()) x[kUa] = 0.0;
  const ReferenceValue ref0 = EvaluateReference(p.reference, 0.0);
  h.s_offset = SlidingOffset(p.controller, x[kPhi] - ref0.phi_d, x[kOmega] - ref0.phi_d_dot);
  const Command c0 = LawAt(h, 0.0, x);
  const double u_max = p.actuator.u_max;
  h.branches.clamp = c0.u_cmd >= u_max ? 1 : (c0.u_cmd <= -u_max ? -1 : 0);
  const double G = p.controller.Gamma;
  h.branches.sat = c0.s >= G ? 1 : (c0.s <= -G ? -1 : 0);
}

// Continuous mode's output: the grid rows to the observer and the metrics,
// and the time spent on a limited branch of the clamp (|u_cmd| >= u_max).
struct ContinuousOutput {
  const Hybrid& h;
  MetricsAccumulator& metrics;
  const RowObserver& observer;
  SimResult& result;
  double saturated_time = 0;     // over the closed saturated intervals
  double t_saturated_since = 0;  // start of the current one, when the clamp is on

  // Emits the row at t_j from the state xs there (on the current branches).
  void Emit(double t_j, const double* xs) {
    const Params& p = *h.p;
    const ReferenceValue ref = EvaluateReference(p.reference, t_j);
    const Command cmd = LawAt(h, t_j, xs);
    const double u_a = p.actuator.lagged() ? xs[kUa] : cmd.u;
    TrajectoryRow row{t_j,       xs[kPhi], xs[kOmega], xs[kLm], xs[kVm],
                      ref.phi_d, xs[kPhi], cmd.u_cmd,  u_a,     cmd.s,
                      cmd.f_hat, Disturbance(p, h.CosOf(xs[kPhi]), xs[kLm]), h.mass.Reported(xs[kVm])};
    metrics.Add(row);
    const double sat_now = saturated_time + (h.branches.clamp != 0 ? t_j - t_saturated_since : 0.0);
    metrics.SetIntegrals(xs[kEffort], sat_now, t_j);
    if (observer) observer(row);
    ++result.rows;
  }
};

// Applies a root of the clamp's or the sat's slots at t: the branch moves on,
// and a saturated interval opens or closes.
void HandleKinkRoots(const int* found, double t, Hybrid& h, ContinuousOutput& out) {
  for (int slot = kClampRoot; slot < kClampRoot + 2; ++slot) {
    if (!found[slot]) continue;
    const int next = NextBranch(h.branches.clamp, slot == kClampRoot);
    if (h.branches.clamp != 0) out.saturated_time += t - out.t_saturated_since;
    if (next != 0) out.t_saturated_since = t;
    h.branches.clamp = next;
    break;
  }
  for (int slot = kSatRoot; slot < kSatRoot + 2; ++slot) {
    if (!found[slot]) continue;
    h.branches.sat = NextBranch(h.branches.sat, slot == kSatRoot);
    break;
  }
}

// Time of grid row j of n, spacing dt; the last one is t_end exactly.
double GridTime(long j, long n, double dt, double t_end) { return j == n ? t_end : static_cast<double>(j) * dt; }

// Emits the rows j, j+1, ... inside the step that ended at t, from its
// interpolant. Rows before a root belong to the old branch; a row at the root
// itself is emitted after the transition, like the sampled mode's. Returns
// the first row not emitted.
template <class Integrator>
long EmitRowsOfStep(Integrator& cv, ContinuousOutput& out, long j, double t, bool root) {
  const Params& p = *out.h.p;
  const long n = p.GridIntervals();
  const double dt = p.sim.output_dt;
  const double t_end = static_cast<double>(n) * dt;
  std::array<double, kLaggedDim> xi{};
  for (; j <= n; ++j) {
    const double t_j = GridTime(j, n, dt, t_end);
    if (root ? t_j >= t : t_j > t && !TooClose(t, t_j)) break;
    cv.Interpolate(t_j, xi.data());
    if (!AllFinite(xi.data(), out.h.dim)) break;
    out.Emit(t_j, xi.data());
  }
  return j;
}

template <class Integrator>
SimResult RunContinuous(Integrator& cv, const Params& p, const RowObserver& observer) {
  SimResult result;
  Hybrid h;
  h.p = &p;
  h.dim = p.actuator.lagged() ? kLaggedDim : kContinuousDim;
  SetUp(cv, p, h);
  int dirs[kContinuousRoots];
  MassRootDirections(p.mass.friction, dirs);
  for (int i = kMassRoots; i < kContinuousRoots; ++i) dirs[i] = +1;
  cv.SetRootDirections(dirs, kContinuousRoots);

  std::array<double, kLaggedDim> x{};
  InitialContinuousState(p, x.data(), h);
  MetricsAccumulator metrics(p, x[kPhi]);
  ContinuousOutput out{h, metrics, observer, result};

  const long n = p.GridIntervals();
  const double dt = p.sim.output_dt;
  const double t_end = static_cast<double>(n) * dt;
  result.status = Status::kOk;
  int found[kContinuousRoots];
  double t = 0;
  EventBudget budget;
  long steps = 0;
  try {
    cv.Restart(0.0, x.data());
    cv.SetStopTime(t_end);
    out.Emit(0.0, x.data());
    // One integrator step at a time; the grid rows inside each step come from
    // its interpolant, so the cost of output and root checks is per step, not
    // per row.
    long j = 1;
    while (j <= n) {
      if (++steps > p.sim.max_steps)
        throw SolverError("the continuous run took sim.max_steps = " + std::to_string(p.sim.max_steps) +
                              " steps and reached t = " + General(t, 17) + " of " + General(t_end, 17),
                          t);
      const bool root = cv.Step(t_end, t) == IntegratorReturn::kRoot;
      j = EmitRowsOfStep(cv, out, j, t, root);
      std::copy(cv.state(), cv.state() + h.dim, x.begin());
      if (!AllFinite(x.data(), h.dim)) {
        StopNonFinite(result, "the state", t);
        break;
      }
      if (!root) continue;
      budget.Note(t);
      cv.RootsFound(found);
      if (!HandleMassRoots(p, found, t, x.data(), h.mass, result.events)) HandleKinkRoots(found, t, h, out);
      if (TooClose(t, t_end)) {
        for (; j <= n; ++j) out.Emit(GridTime(j, n, dt, t_end), x.data());
        break;
      }
      cv.Restart(t, x.data());
      cv.SetStopTime(t_end);
    }
  } catch (const SolverError& e) {
    StopSolverFailure(result, e);
  }
  result.metrics = metrics.Finish();
  result.stats = cv.Stats();
  return result;
}

}  // namespace

struct Simulator::Impl {
  SunContext context;
  // One integrator per (mode, method), created on first use and kept.
  std::map<std::pair<int, Method>, std::unique_ptr<CvodeIntegrator>> integrators;
  std::unique_ptr<SampledDopri5> dopri5_sampled;
  std::unique_ptr<ContinuousDopri5> dopri5_continuous;
  std::unique_ptr<LaggedDopri5> dopri5_lagged;

  CvodeIntegrator& Get(bool continuous, bool lagged, Method method) {
    const int dim = continuous ? (lagged ? kLaggedDim : kContinuousDim) : kSampledDim;
    auto& slot = integrators[{dim, method}];
    if (!slot) {
      slot = continuous ? std::make_unique<CvodeIntegrator>(context, dim, kContinuousRoots, method, &ContinuousRhs,
                                                            &ContinuousRoots)
                        : std::make_unique<CvodeIntegrator>(context, dim, kSampledRoots, method, &SampledRhs,
                                                            &SampledRoots);
    }
    return *slot;
  }

  SimResult RunSampled(const Params& p, const RowObserver& observer, const std::vector<NoiseSample>* noise) {
    if (p.sim.method != Method::kDopri5) return tra::RunSampled(Get(false, false, p.sim.method), p, observer, noise);
    if (!dopri5_sampled)
      dopri5_sampled = std::make_unique<SampledDopri5>(kSampledRoots, SampledProblem{});
    return tra::RunSampled(*dopri5_sampled, p, observer, noise);
  }
  SimResult RunContinuous(const Params& p, const RowObserver& observer) {
    const bool lagged = p.actuator.lagged();
    if (p.sim.method != Method::kDopri5) return tra::RunContinuous(Get(true, lagged, p.sim.method), p, observer);
    if (lagged) {
      if (!dopri5_lagged)
        dopri5_lagged = std::make_unique<LaggedDopri5>(kContinuousRoots, ContinuousProblem{});
      return tra::RunContinuous(*dopri5_lagged, p, observer);
    }
    if (!dopri5_continuous)
      dopri5_continuous = std::make_unique<ContinuousDopri5>(kContinuousRoots, ContinuousProblem{});
    return tra::RunContinuous(*dopri5_continuous, p, observer);
  }
};

Simulator::Simulator() : impl_(std::make_unique<Impl>()) {}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

namespace {

// A completed run whose metrics are not all finite (a state or a command too
// large for their squares and sums) is not a result.
SimResult CheckMetrics(SimResult result) {
  if (!result.ok()) return result;
  const Metrics& m = result.metrics;
  const std::pair<const char*, double> values[] = {{"rmse_rad", m.rmse_rad}, {"effort", m.effort},
                                                   {"tv_u", m.tv_u},         {"max_abs_u", m.max_abs_u},
                                                   {"saturated_fraction", m.saturated_fraction}};
  for (const auto& [name, v] : values) {
    if (std::isfinite(v)) continue;
    result.status = Status::kNonFiniteMetric;
    result.message = std::string("the run completed but its metric ") + name + " is not finite";
    break;
  }
  return result;
}

}  // namespace

SimResult Simulator::Run(const Params& params, const RowObserver& observer, const std::vector<NoiseSample>* noise) {
  params.Validate();
  if (params.continuous()) return CheckMetrics(impl_->RunContinuous(params, observer));
  if (!noise && !params.sensor.noise_file.empty())
    throw std::logic_error("Simulator::Run: sensor.noise_file names " + params.sensor.noise_file +
                           " but no noise was passed; the caller reads the file and passes its samples");
  const long rows = params.GridIntervals() + 1;
  if (noise && static_cast<long>(noise->size()) < rows)
    throw std::invalid_argument("the noise sequence has " + std::to_string(noise->size()) + " samples, the run needs " +
                                std::to_string(rows));
  return CheckMetrics(impl_->RunSampled(params, observer, noise));
}

SimResult Simulate(const Params& params, const RowObserver& observer, const std::vector<NoiseSample>* noise) {
  Simulator sim;
  return sim.Run(params, observer, noise);
}

}  // namespace tra

