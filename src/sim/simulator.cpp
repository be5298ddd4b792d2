#include "sim/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "base/format.hpp"
#include "control/controller.hpp"
#include "metrics/metrics.hpp"
#include "model/params_of.hpp"
#include "model/plant.hpp"
#include "sim/cvode/cvode.hpp"
#include "sim/dopri5_impl.hpp"
#include "sim/dual.hpp"
#include "sim/lanes/block.hpp"
#include "sim/near_angle.hpp"
#include "sim/sensitivity.hpp"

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
//
// Every part of the hybrid loop is written for a scalar T: double for a plain
// run, a Dual (sim/dual.hpp) for a run with derivatives, whose values are the
// plain run's bit for bit.
template <class T>
struct HeldInputT {
  double t_a = 0;  // start of the current polynomial piece
  T q_a = 0;       // q(t_a)
  T qd_a = 0;      // q'(t_a)
  T accel = 0;     // q'' on the piece: b u_k - base
  T base = 0;      // b u at the last restart, kept in the field of zeta
  T lag = 0;       // b (u_a(t_a) - u_k); 0 for the ideal actuator
  T tau = 0;       // actuator.tau
  T u_k = 0;       // the held command
  T ua_a = 0;      // u_a(t_a)
  T Q(double t) const {
    using std::expm1;
    const double tau_ = t - t_a;
    const T q = q_a + tau_ * (qd_a + 0.5 * accel * tau_);
    if (IsZero(lag)) return q;
    const T x = tau_ / tau;
    return q + lag * tau * tau * (x + expm1(-x));
  }
  T Qd(double t) const {
    using std::expm1;
    const T qd = qd_a + accel * (t - t_a);
    return IsZero(lag) ? qd : T(qd - lag * tau * expm1(-(t - t_a) / tau));
  }
  /// The applied input u_a(t) of a lagged actuator.
  T Ua(double t) const {
    using std::exp;
    return u_k + (ua_a - u_k) * exp(-(t - t_a) / tau);
  }
};

// A piece from t_a, where q = q_a, q' = qd_a and the lagged actuator's output
// is ua, with the held command u.
template <class T>
HeldInputT<T> Piece(const ParamsFor<T>& p, double t_a, const T& q_a, const T& qd_a, const T& base, const T& u,
                    const T& ua) {
  const T gain = p.plant.l * p.actuator.effectiveness;
  HeldInputT<T> h;
  h.t_a = t_a;
  h.q_a = q_a;
  h.qd_a = qd_a;
  h.accel = gain * u - base;
  h.base = base;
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
template <class T>
T LaggedEffort(const T& u, const T& ua, double h, const T& tau) {
  using std::expm1;
  const T c = ua - u;
  return u * u * h - 2.0 * u * c * tau * expm1(-h / tau) - 0.5 * c * c * tau * expm1(-2.0 * h / tau);
}

// The computation delay (controller.delay_samples = d): the command pushed at
// sample k comes out at sample k + d; 0 before the first one.
template <class T>
class DelayLine {
 public:
  explicit DelayLine(long d) : line_(static_cast<size_t>(d), T(0.0)) {}
  T Push(const T& u) {
    if (line_.empty()) return u;
    const T out = line_[next_];
    line_[next_] = u;
    next_ = (next_ + 1) % line_.size();
    return out;
  }

 private:
  std::vector<T> line_;
  size_t next_ = 0;
};

// |q| and |q'| above which the next sample restarts CVODE from the physical
// state (zeta = phi): keeps zeta of the size of phi, so the tolerances keep
// their meaning and no digits cancel in phi = zeta + q.
constexpr double kMaxHeldAngle = 0.5;  // rad
constexpr double kMaxHeldRate = 5.0;   // rad/s

// What the right-hand side and the root functions read: the parameters, the
// discrete state, and the held command (sampled mode).
template <class T>
struct HybridT {
  const ParamsFor<T>* p = nullptr;
  const Params* base = nullptr;  // the values of *p (p itself for a plain run)
  int dim = kSampledDim;  // of the stepped state
  MassMode mass;
  ContinuousBranches branches;
  HeldInputT<T> held;  // sampled mode
  T s_offset = 0;      // continuous mode: ed(0) + k1 e(0)
  T dist_gain = 0;     // m g / J_m: f_r = l_m dist_gain cos(phi) (the explicit sampled field)

  // sin and cos of phi, kept for the last angle asked for: the root
  // functions are evaluated at a step's end, where dopri5 has just evaluated
  // the field (its last stage), and a sample's row is at the state where the
  // roots were last evaluated. The same phi gives the same numbers (libm's
  // sin and cos are those of its sincos).
  const AngleT<T>& AngleOf(const T& phi) const {
    using std::sin;
    if (!Identical(phi, angle_.phi)) {
      angle_ = AngleT<T>(phi);
    } else if (!has_sin_) {
      angle_.sin = sin(phi);
    }
    has_sin_ = true;
    return angle_;
  }
  // The same with only its cos computed (its sin is not to be read): what
  // the field needs while the mass is at rest, and a row.
  const AngleT<T>& CosOf(const T& phi) const {
    using std::cos;
    if (!Identical(phi, angle_.phi)) {
      angle_.phi = phi;
      angle_.cos = cos(phi);
      has_sin_ = false;
    }
    return angle_;
  }

  // The explicit integrator's sin and cos of phi (its field and root
  // functions), from the expansion of src/sim/near_angle.hpp; the same phi
  // gives the same numbers.
  const AngleT<T>& NearAngle(const T& phi) const {
    if (!(Identical(phi, angle_.phi) && has_sin_)) angle_ = near_.Of(phi);
    has_sin_ = true;
    return angle_;
  }
  // The near-angle state, for the lanes' kernels (src/sim/lanes), which
  // compute the stages of many runs at once with this expansion: its centre,
  // and after the stages the centre they leave and the angle of the last one
  // (whose values the cache then holds, as NearAngle leaves it).
  const Angle& NearCentre() const { return near_.centre_angle(); }
  void AfterStages(const Angle& centre, const AngleT<T>& last) const {
    near_.SetCentre(centre);
    angle_ = last;
    has_sin_ = true;
  }
  // The angles' state (the cache and the expansion's centre), to put back.
  struct AngleState {
    AngleT<T> angle;
    bool has_sin;
    Angle centre;
  };
  AngleState SaveAngles() const { return {angle_, has_sin_, near_.centre_angle()}; }
  void RestoreAngles(const AngleState& s) const {
    angle_ = s.angle;
    has_sin_ = s.has_sin;
    near_.SetCentre(s.centre);
  }
  // The same for the root functions, which read values only: with
  // derivatives, the expansion's centre moves as in the plain run and a value
  // not cached is not cached (its derivatives are not known).
  decltype(auto) RootAngle(double phi) const {
    if constexpr (std::is_same_v<T, double>) {
      return NearAngle(phi);
    } else {
      if (phi == angle_.phi.v && has_sin_) return Angle(ValueAngle(angle_));
      const Angle a = near_.Of(phi);
      angle_.phi = std::numeric_limits<double>::quiet_NaN();
      return Angle(a);
    }
  }

 private:
  static Angle ValueAngle(const AngleT<T>& a) {
    Angle r;
    r.phi = Real(a.phi);
    r.sin = Real(a.sin);
    r.cos = Real(a.cos);
    return r;
  }
  mutable AngleT<T> angle_{T(std::numeric_limits<double>::quiet_NaN())};
  mutable bool has_sin_ = true;
  mutable NearAngles near_;
};
using Hybrid = HybridT<double>;

// CVODE's error weights w_i = 1 / (rtol |y_i| + atol), as CVodeSStolerances
// computes them, in one loop instead of its four generic vector operations
// per step. Returns nonzero (CVODE then stops) if a weight is not positive.
// With sensitivities, CVODES calls it also for the scaled sensitivities
// (CVodeSensEEtolerances).
template <class T>
int ErrorWeightsOf(N_Vector y, N_Vector ewt, void* data) {
  const auto& sim = static_cast<const HybridT<T>*>(data)->p->sim;
  const double rtol = Real(sim.rtol), atol = Real(sim.atol);
  const double* x = N_VGetArrayPointer(y);
  double* w = N_VGetArrayPointer(ewt);
  const long n = N_VGetLength(y);
  for (long i = 0; i < n; ++i) {
    const double d = rtol * std::fabs(x[i]) + atol;
    if (!(d > 0)) return -1;
    w[i] = 1.0 / d;
  }
  return 0;
}

template <class T>
CommandT<T> LawAt(const HybridT<T>& h, double t, const T* x) {
  return ContinuousCommand(*h.p, EvaluateReference(h.p->reference, t), x[kPhi], x[kOmega], x[kInt], x[kFhat],
                           h.s_offset, h.branches);
}

// Sampled mode: y = (zeta, zeta', l_m, v_m), phi = zeta + q(t). kNear: the
// explicit integrator's form, the angle from Hybrid::NearAngle and f_r with
// the run's gain m g / J_m (Hybrid::dist_gain) multiplied in instead of a
// division on every evaluation; else CVODE's, libm's angle and
// Disturbance().
template <bool kNear, class T>
void SampledFieldOf(double t, const T* x, T* dx, void* data) {
  const HybridT<T>& h = *static_cast<const HybridT<T>*>(data);
  const auto& p = *h.p;
  const bool moving = h.mass.motion != MassMode::kStuck;
  const T angle = x[kPhi] + h.held.Q(t);
  // at rest: no acceleration, so CVODE's form computes no sin
  const AngleT<T>& phi = kNear ? h.NearAngle(angle) : (moving ? h.AngleOf(angle) : h.CosOf(angle));
  dx[kPhi] = x[kOmega];
  if constexpr (kNear) {
    dx[kOmega] = h.held.base + (x[kLm] * h.dist_gain) * phi.cos;
  } else {
    dx[kOmega] = h.held.base + Disturbance(p, phi, x[kLm]);
  }
  dx[kLm] = moving ? x[kVm] : T(0.0);
  dx[kVm] = moving ? T(MassAcceleration(p.mass, p.plant.g, h.mass, phi)) : T(0.0);
}

template <bool kNear, class T>
void SampledRootFunctionsOf(double t, const double* x, double* g, void* data) {
  const HybridT<T>& h = *static_cast<const HybridT<T>*>(data);
  const double angle = x[kPhi] + Real(h.held.Q(t));
  if constexpr (kNear) {
    MassRoots(h.base->mass, h.base->plant.g, h.mass, h.RootAngle(angle), x[kLm], x[kVm], g);
  } else if constexpr (std::is_same_v<T, double>) {
    MassRoots(h.base->mass, h.base->plant.g, h.mass, h.AngleOf(angle), x[kLm], x[kVm], g);
  } else {
    MassRoots(h.base->mass, h.base->plant.g, h.mass, Angle(angle), x[kLm], x[kVm], g);
  }
}

template <class T>
void ContinuousField(double t, const T* x, T* dx, void* data) {
  const HybridT<T>& h = *static_cast<const HybridT<T>*>(data);
  const auto& p = *h.p;
  const ReferenceValueT<T> ref = EvaluateReference(p.reference, t);
  const CommandT<T> cmd =
      ContinuousCommand(p, ref, x[kPhi], x[kOmega], x[kInt], x[kFhat], h.s_offset, h.branches);
  const T u_a = p.actuator.lagged() ? x[kUa] : cmd.u;
  const bool moving = h.mass.motion != MassMode::kStuck;
  const AngleT<T>& phi = moving ? h.AngleOf(x[kPhi]) : h.CosOf(x[kPhi]);  // at rest: no acceleration, no sin
  dx[kPhi] = x[kOmega];
  dx[kOmega] = p.plant.l * p.actuator.effectiveness * u_a + Disturbance(p, phi, x[kLm]);
  dx[kLm] = moving ? x[kVm] : T(0.0);
  dx[kVm] = moving ? T(MassAcceleration(p.mass, p.plant.g, h.mass, phi)) : T(0.0);
  dx[kInt] = x[kPhi] - ref.phi_d;
  const bool gradient = p.controller.type == ControllerType::kAismc &&
                        p.controller.adaptation == Adaptation::kGradient;
  dx[kFhat] = gradient ? T(p.controller.gamma * cmd.s) : T(0.0);
  dx[kEffort] = u_a * u_a;
  if (p.actuator.lagged()) dx[kUa] = (cmd.u - x[kUa]) / p.actuator.tau;
}

// A kink at +-limit of z, on branch b: slot A ends the linear branch upward
// or ends the +1 branch; slot B likewise downward. All count rising roots.
template <class Z, class L, class G>
void KinkRoots(const Z& z, const L& limit, int b, G* g) {
  g[0] = b == 0 ? G(z - limit) : (b > 0 ? G(limit - z) : G(-1.0));
  g[1] = b == 0 ? G(-z - limit) : (b < 0 ? G(z + limit) : G(-1.0));
}

// The root functions of continuous mode at (t, x): p, x and the law of any
// scalar (the values, or a Dual for an event's derivatives).
template <class Pr, class S>
void ContinuousRootsOf(const Pr& p, const ReferenceValueT<S>& ref, const S* x, const S& s_offset, MassMode mass,
                       ContinuousBranches branches, const AngleT<S>& phi, S* g) {
  MassRoots(p.mass, p.plant.g, mass, phi, x[kLm], x[kVm], g);
  const CommandT<S> cmd = ContinuousCommand(p, ref, x[kPhi], x[kOmega], x[kInt], x[kFhat], s_offset, branches);
  KinkRoots(cmd.u_cmd, p.actuator.u_max, branches.clamp, g + kClampRoot);
  if (p.controller.type == ControllerType::kAismc) {
    KinkRoots(cmd.s, p.controller.Gamma, branches.sat, g + kSatRoot);
  } else {
    g[kSatRoot] = g[kSatRoot + 1] = S(-1.0);
  }
}

template <class T>
void ContinuousRootFunctions(double t, const double* x, double* g, void* data) {
  const HybridT<T>& h = *static_cast<const HybridT<T>*>(data);
  const Params& p = *h.base;
  if constexpr (std::is_same_v<T, double>) {
    ContinuousRootsOf(p, EvaluateReference(p.reference, t), x, h.s_offset, h.mass, h.branches, h.AngleOf(x[kPhi]),
                      g);
  } else {
    ContinuousRootsOf(p, EvaluateReference(p.reference, t), x, Real(h.s_offset), h.mass, h.branches, Angle(x[kPhi]),
                      g);
  }
}

// The explicit integrator's forms of the four, inlined into its stages.
template <class T>
struct SampledProblemT {
  void Field(double t, const T* x, T* dx, void* data) const { SampledFieldOf<true>(t, x, dx, data); }
  void Roots(double t, const double* x, double* g, void* data) const {
    SampledRootFunctionsOf<true, T>(t, x, g, data);
  }
};
template <class T>
struct ContinuousProblemT {
  void Field(double t, const T* x, T* dx, void* data) const { ContinuousField(t, x, dx, data); }
  void Roots(double t, const double* x, double* g, void* data) const { ContinuousRootFunctions<T>(t, x, g, data); }
};
template <class T>
using SampledDopri5T = Dopri5Integrator<kSampledDim, SampledProblemT<T>, T>;
template <class T>
using ContinuousDopri5T = Dopri5Integrator<kContinuousDim, ContinuousProblemT<T>, T>;
template <class T>
using LaggedDopri5T = Dopri5Integrator<kLaggedDim, ContinuousProblemT<T>, T>;
using SampledDopri5 = SampledDopri5T<double>;
using ContinuousDopri5 = ContinuousDopri5T<double>;
using LaggedDopri5 = LaggedDopri5T<double>;

// CVODE's forms of the four.
int SampledRhs(double t, N_Vector y, N_Vector ydot, void* data) {
  SampledFieldOf<false>(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), data);
  return 0;
}
template <class T>
int SampledRoots(double t, N_Vector y, double* g, void* data) {
  SampledRootFunctionsOf<false, T>(t, N_VGetArrayPointer(y), g, data);
  return 0;
}
int ContinuousRhs(double t, N_Vector y, N_Vector ydot, void* data) {
  ContinuousField(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), data);
  return 0;
}
template <class T>
int ContinuousRoots(double t, N_Vector y, double* g, void* data) {
  ContinuousRootFunctions<T>(t, N_VGetArrayPointer(y), g, data);
  return 0;
}

// The dimension of the stepped state (see the layout above).
int StateDim(bool continuous, bool lagged) {
  return continuous ? (lagged ? kLaggedDim : kContinuousDim) : kSampledDim;
}

// CVODES's forms with derivatives: the state's field at the values (the
// plain run's numbers: a Dual's value is computed as the double), and the
// sensitivities' field s_j' = df/dx s_j + df/dp_j, the derivatives of the
// field on Duals whose lanes are the s_j (the options seeded in the
// parameters' lanes).
template <class T, void (*Field)(double, const T*, T*, void*)>
int DualRhs(double t, N_Vector y, N_Vector ydot, void* data) {
  const double* yv = N_VGetArrayPointer(y);
  double* f = N_VGetArrayPointer(ydot);
  const int n = static_cast<int>(N_VGetLength(y));
  std::array<T, kLaggedDim> x{}, dx{};
  for (int i = 0; i < n; ++i) x[i] = T(yv[i]);
  Field(t, x.data(), dx.data(), data);
  for (int i = 0; i < n; ++i) f[i] = Real(dx[i]);
  return 0;
}
template <class T, void (*Field)(double, const T*, T*, void*)>
int DualSensRhs(int ns, double t, N_Vector y, N_Vector, N_Vector* ys, N_Vector* ysdot, void* data, N_Vector,
                N_Vector) {
  const double* yv = N_VGetArrayPointer(y);
  const int n = static_cast<int>(N_VGetLength(y));
  std::array<T, kLaggedDim> x{}, dx{};
  for (int i = 0; i < n; ++i) {
    x[i] = T(yv[i]);
    for (int j = 0; j < ns; ++j) x[i].d[static_cast<size_t>(j)] = N_VGetArrayPointer(ys[j])[i];
  }
  Field(t, x.data(), dx.data(), data);
  for (int j = 0; j < ns; ++j) {
    double* f = N_VGetArrayPointer(ysdot[j]);
    for (int i = 0; i < n; ++i) f[i] = dx[i].d[static_cast<size_t>(j)];
  }
  return 0;
}
template <class T>
void SampledCvodeField(double t, const T* x, T* dx, void* data) {
  SampledFieldOf<false>(t, x, dx, data);
}

// A CVODE integrator with CVODES's forward sensitivities for the first n
// lanes of Dual<P>, in the interface of Dopri5Integrator<.., Dual<P>>: the
// hybrid loop restarts it from a Dual state (the jumps of the derivatives at
// the transitions are the loop's) and reads Dual states back.
template <int P>
class CvodesDual {
 public:
  using T = Dual<P>;
  CvodesDual(const SunContext& ctx, bool continuous, int dim, Method method, int n, const std::vector<double>& pbar)
      : cv_(ctx, dim, continuous ? kContinuousRoots : kSampledRoots, method,
            continuous ? &DualRhs<T, &ContinuousField<T>> : &DualRhs<T, &SampledCvodeField<T>>,
            continuous ? &ContinuousRoots<T> : &SampledRoots<T>),
        n_(n),
        dim_(dim),
        s_(static_cast<size_t>(n * dim)) {
    cv_.EnableSensitivities(ctx, n, continuous ? &DualSensRhs<T, &ContinuousField<T>> : &DualSensRhs<T, &SampledCvodeField<T>>,
                            pbar);
  }
  CvodeIntegrator& base() { return cv_; }
  void SetRootDirections(const int* d, int count) { cv_.SetRootDirections(d, count); }
  void SetStopTime(double t) { cv_.SetStopTime(t); }
  void RootsFound(int* found) { cv_.RootsFound(found); }
  SolverStats Stats() { return cv_.Stats(); }
  void Restart(double t0, const T* x) {
    double y[kLaggedDim];
    for (int i = 0; i < dim_; ++i) {
      y[i] = x[i].v;
      for (int j = 0; j < n_; ++j) s_[static_cast<size_t>(j * dim_ + i)] = x[i].d[static_cast<size_t>(j)];
    }
    cv_.Restart(t0, y, s_.data());
    Load(y, s_.data());
  }
  IntegratorReturn Advance(double tout, double& t) { return Loaded(cv_.Advance(tout, t)); }
  IntegratorReturn Step(double tout, double& t) { return Loaded(cv_.Step(tout, t)); }
  void Interpolate(double t, T* out) {
    double y[kLaggedDim];
    cv_.Interpolate(t, y);
    cv_.InterpolateSensitivities(t, s_.data());
    for (int i = 0; i < dim_; ++i) out[i] = Lanes(y[i], s_.data(), i);
  }
  T* state() { return state_.data(); }

 private:
  IntegratorReturn Loaded(IntegratorReturn r) {
    cv_.Sensitivities(s_.data());
    Load(cv_.state(), s_.data());
    return r;
  }
  T Lanes(double v, const double* s, int i) const {
    T x(v);
    for (int j = 0; j < n_; ++j) x.d[static_cast<size_t>(j)] = s[j * dim_ + i];
    return x;
  }
  void Load(const double* y, const double* s) {
    for (int i = 0; i < dim_; ++i) state_[static_cast<size_t>(i)] = Lanes(y[i], s, i);
  }
  CvodeIntegrator cv_;
  int n_, dim_;
  std::vector<double> s_;
  std::array<T, kLaggedDim> state_{};
};

// The tolerances of either integrator (CVODE's error weights from one loop).
void SetUp(CvodeIntegrator& cv, const Params& p, Hybrid& h) {
  cv.SetUserData(&h);
  cv.ResetStats();
  cv.SetTolerances(p.sim.rtol, p.sim.atol, &ErrorWeightsOf<double>);
}
template <int P>
void SetUp(CvodesDual<P>& cv, const ParamsFor<Dual<P>>& p, HybridT<Dual<P>>& h) {
  cv.base().SetUserData(&h);
  cv.base().ResetStats();
  cv.base().SetTolerances(Real(p.sim.rtol), Real(p.sim.atol), &ErrorWeightsOf<Dual<P>>);
}
template <int N, class Problem, class T>
void SetUp(Dopri5Integrator<N, Problem, T>& cv, const ParamsFor<T>& p, HybridT<T>& h) {
  cv.SetUserData(&h);
  cv.ResetStats();
  cv.SetTolerances(p.sim.rtol, p.sim.atol);
}

int NextBranch(int b, bool slot_a) { return b == 0 ? (slot_a ? 1 : -1) : 0; }

template <class T>
bool AllFinite(const T* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(Real(x[i]))) return false;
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
template <class T>
void InitialState(const ParamsFor<T>& p, T* x, MassMode& mode) {
  x[kPhi] = DegToRadOf(p.sim.phi0_deg);
  x[kOmega] = p.sim.phi_dot0;
  x[kLm] = p.mass.l_init;
  x[kVm] = p.mass.v_init;
  mode = InitialMassMode(static_cast<const MassParams&>(p.mass), Real(x[kPhi]));
  if (mode.motion == MassMode::kStuck) {
    x[kVm] = 0.0;
    if (mode.stop != 0) x[kLm] = mode.stop * p.mass.l_max;
  }
}

// A stop takes precedence over a velocity zero found at the same instant.
constexpr int kMassOrder[kMassRoots] = {1, 0, 2, 3};

// Handles a root return of the mass's slots. Returns true if one was found.
// With derivatives, the reset (l_m to the stop, v_m to 0) carries the
// derivatives of the stop's position and of 0.
template <class Pr, class T>
bool HandleMassRoots(const Pr& p, const int* found, double t, T* x, MassMode& mode, std::vector<MassEvent>& events,
                     int* n_kinds = nullptr) {
  for (int slot : kMassOrder) {
    if (!found[slot]) continue;
    EventKind kinds[2];
    double l_m = Real(x[kLm]), v_m = Real(x[kVm]);
    const double l_before = l_m;
    const int n = ApplyMassRoot(static_cast<const MassParams&>(p.mass), slot, Real(x[kPhi]), mode, l_m, v_m, kinds);
    if constexpr (std::is_same_v<T, double>) {
      x[kLm] = l_m;
      x[kVm] = v_m;
    } else {
      if (l_m != l_before) x[kLm] = (l_m > 0 ? 1.0 : -1.0) * p.mass.l_max;
      if (v_m == 0.0) x[kVm] = T(0.0);
    }
    for (int i = 0; i < n; ++i) events.push_back({t, kinds[i]});
    if (n_kinds) *n_kinds = n;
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

// ---- derivatives (a run on Dual scalars only)

// The derivatives of the metrics of docs/model.md section 6 that have one, accumulated as
// MetricsAccumulator accumulates their values, and the first obstruction.
template <class T>
class Tangents {
 public:
  Tangents(const ParamsFor<T>& p, const T& phi0, int n_options, Sensitivity& out, const TangentObserver& observer)
      : p_(p),
        n_(n_options),
        out_(out),
        observer_(observer),
        continuous_(p.continuous()),
        constant_ref_(p.reference.type == ReferenceType::kConstant),
        lagged_(p.actuator.lagged()),
        step_(p.GridStep()),
        phi0_(phi0),
        phi_d_const_(DegToRadOf(p.reference.value_deg)) {}

  /// The first obstruction only.
  void Note(double t, const char* kind, const std::string& reason) {
    if (out_.obstruction.found()) return;
    out_.obstruction.t = t;
    out_.obstruction.kind = kind;
    out_.obstruction.reason = reason;
  }
  bool valid() const { return !out_.obstruction.found(); }

  /// A transition at t whose time has the derivative tau.
  void Event(double t, const std::string& kind, const T& tau) {
    Sensitivity::EventDerivative e;
    e.t = t;
    e.kind = kind;
    e.dt.assign(tau.d.begin(), tau.d.begin() + n_);
    out_.event_time.push_back(std::move(e));
  }

  /// The command of a sample: a kink of the law exactly at its corner has no derivative.
  void CheckCommand(double t, const CommandT<T>& cmd) {
    const auto& c = p_.controller;
    const double u_max = Real(p_.actuator.u_max);
    if (std::fabs(Real(cmd.u_cmd)) == u_max)
      Note(t, "clamp", "the command is exactly at the actuator limit (the clamp's corner)");
    if (c.type != ControllerType::kAismc) return;
    if (c.switching == Switching::kSat && std::fabs(Real(cmd.s)) == Real(c.Gamma))
      Note(t, "sat", "|s| is exactly Gamma (the boundary layer's corner)");
    if (c.switching == Switching::kSign && Real(cmd.s) == 0.0 && Varies(cmd.s))
      Note(t, "sign", "s = 0 under sign switching, with a derivative of s that is not zero");
  }

  /// Grid row at t: the true state x (phi, omega, l_m, v_m), the command, the applied input u.
  void Row(double t, const T* x, const T& phi_ref, const CommandT<T>& cmd, const T& u) {
    using std::fabs;
    const T err = x[kPhi] - phi_ref;
    sum_sq_err_ += err * err;
    if (rows_ > 0) {
      const T du = u - u_prev_;
      if (Real(du) == 0.0 && Varies(du) && !metric_why_.count("tv_u"))
        metric_why_["tv_u"] = "u repeats a value at t = " + General(t, 17) + " with another derivative (|du| has none)";
      tv_ += fabs(du);
      if (!continuous_) effort_ += lagged_ ? pending_effort_ : pending_u_ * pending_u_ * step_;
    }
    Max(fabs(u), max_abs_u_, max_tie_);
    u_prev_ = u;
    pending_u_ = u;
    if (constant_ref_) {
      const double span = Real(phi_d_const_) - Real(phi0_);
      const double dir = (span > 0) - (span < 0);
      Max(dir * (x[kPhi] - phi_d_const_), max_excursion_, excursion_tie_);
    }
    ++rows_;
    if (!observer_) return;
    const T columns[kTangentColumns] = {x[kPhi], x[kOmega], x[kLm], x[kVm], cmd.u_cmd, u, cmd.s, cmd.f_hat};
    row_.resize(static_cast<size_t>(n_) * kTangentColumns);
    for (int j = 0; j < n_; ++j)
      for (int c = 0; c < kTangentColumns; ++c) row_[static_cast<size_t>(j * kTangentColumns + c)] = columns[c].d[j];
    observer_(t, row_.data(), valid());
  }
  void SetPendingEffort(const T& e) { pending_effort_ = e; }
  void SetEffort(const T& e) { effort_ = e; }

  /// The gradients into out (none with an obstruction).
  void Finish() {
    if (rows_ == 0 || !valid()) return;
    using std::sqrt;
    const T rmse = sqrt(sum_sq_err_ / static_cast<double>(rows_));
    Put("rmse_rad", rmse);
    Put("rmse_deg", rmse * (180.0 / kPi));
    Put("effort", effort_);
    if (!metric_why_.count("tv_u")) Put("tv_u", tv_);
    if (max_tie_) {
      metric_why_["max_abs_u"] = "the max of |u| is attained at rows with different derivatives";
    } else {
      Put("max_abs_u", max_abs_u_);
    }
    if (constant_ref_) {
      const T span = fabs(phi_d_const_ - phi0_);
      if (Real(span) > 0) {
        if (excursion_tie_) {
          metric_why_["overshoot_pct"] = "the largest excursion is attained at rows with different derivatives";
        } else {
          Put("overshoot_pct", 100.0 * max_excursion_ / span);
        }
      }
    }
    out_.metric_status = metric_why_;
  }

 private:
  // m = max(m, v), noting a tie of values whose derivatives differ.
  static void Max(const T& v, T& m, bool& tie) {
    if (v > m) {
      m = v;
      tie = false;
    } else if (Real(v) == Real(m) && !Identical(v, m)) {
      tie = true;
    }
  }
  void Put(const std::string& name, const T& v) { out_.gradient[name].assign(v.d.begin(), v.d.begin() + n_); }

  const ParamsFor<T>& p_;
  int n_;
  Sensitivity& out_;
  const TangentObserver& observer_;
  bool continuous_, constant_ref_, lagged_;
  double step_;
  T phi0_, phi_d_const_;
  long rows_ = 0;
  T sum_sq_err_ = 0, effort_ = 0, tv_ = 0, u_prev_ = 0, max_abs_u_ = 0, pending_u_ = 0, pending_effort_ = 0;
  T max_excursion_ = 0;
  bool max_tie_ = false, excursion_tie_ = false;
  std::map<std::string, std::string> metric_why_;
  std::vector<double> row_;
};

// For a plain run: nothing.
template <>
class Tangents<double> {};

// The jump of the derivatives at a transition at t (docs/model.md section 9): with
// g the event function, f- and f+ the fields before and after, and s the
// derivative of the state at fixed time,
//   dt_e/dp = -(dg/dx s + dg/dp) / (dg/dx f- + dg/dt),
//   s+ = R_x (s + f- dt_e/dp) + R_p - f+ dt_e/dp   (R the reset: l_m to a stop, v_m to 0).
// `g` is the event function with derivatives, `rate` its time derivative along
// f-. Adds f- tau to x (before the reset); returns tau.
template <class T>
T JumpTime(const T& g, double rate, const double* f_minus, T* x, int dim, double t, Tangents<T>& tangents) {
  T tau = 0.0;
  if (!(rate != 0.0) || !std::isfinite(rate)) {
    tangents.Note(t, "grazing", "the event function's rate along the flow is zero at the event (a grazing event)");
    return tau;
  }
  for (size_t j = 0; j < tau.d.size(); ++j) tau.d[j] = -g.d[j] / rate;
  for (int i = 0; i < dim; ++i)
    for (size_t j = 0; j < tau.d.size(); ++j) x[i].d[j] += f_minus[i] * tau.d[j];
  return tau;
}
template <class T>
void JumpAfter(const T& tau, const double* f_plus, T* x, int dim) {
  for (int i = 0; i < dim; ++i)
    for (size_t j = 0; j < tau.d.size(); ++j) x[i].d[j] -= f_plus[i] * tau.d[j];
}

int CountFound(const int* found, int from, int to) {
  int n = 0;
  for (int i = from; i < to; ++i) n += found[i] != 0;
  return n;
}
int FirstMassSlot(const int* found) {
  for (int slot : kMassOrder)
    if (found[slot]) return slot;
  return -1;
}

// Sampled mode between two samples: the discrete state and the held command
// (in h), the physical state x at the last sample or transition, and the
// stepped state z = (zeta, zeta', l_m, v_m), phi = zeta + q(t).
template <class T>
struct SampledStateT {
  HybridT<T> h;
  std::array<T, kSampledDim> x{};
  std::array<T, kSampledDim> z{};

  // x from z at t.
  void ToPhysical(double t) {
    x[kPhi] = z[kPhi] + h.held.Q(t);
    x[kOmega] = z[kOmega] + h.held.Qd(t);
    x[kLm] = z[kLm];
    x[kVm] = z[kVm];
  }
};

// The physical field of sampled mode (phi, omega, l_m, v_m)' at the values of
// x, with the applied input ua, in the mass mode `mode`.
template <class T>
void SampledPhysicalField(const Params& p, const T* x, double ua, MassMode mode, double* f) {
  const Angle a(Real(x[kPhi]));
  const bool moving = mode.motion != MassMode::kStuck;
  f[kPhi] = Real(x[kOmega]);
  f[kOmega] = p.plant.l * p.actuator.effectiveness * ua + Disturbance(p, a, Real(x[kLm]));
  f[kLm] = moving ? Real(x[kVm]) : 0.0;
  f[kVm] = moving ? MassAcceleration(p.mass, p.plant.g, mode, a) : 0.0;
}

// The time derivative along f of mass slot `slot` at the values of x.
template <class T>
double MassRootRate(const Params& p, MassMode mode, const T* x, const double* f, int slot) {
  using D = Dual<1>;
  const D phi(Real(x[kPhi]), {f[kPhi]}), l(Real(x[kLm]), {f[kLm]}), v(Real(x[kVm]), {f[kVm]});
  D g[kMassRoots];
  MassRoots(p.mass, p.plant.g, mode, AngleT<D>(phi), l, v, g);
  return g[slot].d[0];
}

// A transition of the mass at t in sampled mode, with derivatives: the
// event time's derivative and the jump of the state's derivatives.
template <class T>
void SampledMassJump(SampledStateT<T>& s, const int* found, double t, const T& u, std::vector<MassEvent>& events,
                     Tangents<T>& tangents) {
  const auto& p = *s.h.p;
  const Params& b = *s.h.base;
  if (CountFound(found, 0, kMassRoots) > 1)
    tangents.Note(t, "simultaneous", "two transitions of the mass at one instant");
  const int slot = FirstMassSlot(found);
  const double ua = Real(p.actuator.lagged() ? s.h.held.Ua(t) : u);
  double f_minus[kSampledDim], f_plus[kSampledDim];
  SampledPhysicalField(b, s.x.data(), ua, s.h.mass, f_minus);
  T g[kMassRoots];
  MassRoots(p.mass, p.plant.g, s.h.mass, AngleT<T>(s.x[kPhi]), s.x[kLm], s.x[kVm], g);
  const double rate = MassRootRate(b, s.h.mass, s.x.data(), f_minus, slot);
  const T tau = JumpTime(g[slot], rate, f_minus, s.x.data(), kSampledDim, t, tangents);
  const size_t before = events.size();
  int n = 0;
  HandleMassRoots(p, found, t, s.x.data(), s.h.mass, events, &n);
  if (n == 0) tangents.Note(t, "touch", "the mass's velocity touched zero and it slipped on the same way");
  if (slot == 0 && std::fabs(std::sin(Real(s.x[kPhi]))) == b.mass.mu_s * std::cos(Real(s.x[kPhi])))
    tangents.Note(t, "stick", "the mass stopped exactly at the break-away threshold (stick or slip is undecided)");
  SampledPhysicalField(b, s.x.data(), ua, s.h.mass, f_plus);
  JumpAfter(tau, f_plus, s.x.data(), kSampledDim);
  for (size_t i = before; i < events.size(); ++i) tangents.Event(t, EventName(events[i].kind), tau);
}

// Restarts the integrator at time `at` from the physical state x, with the
// held command u and the lagged actuator's output ua there: q = 0 from here,
// its acceleration in the field of zeta.
template <class Integrator, class T>
void RestartHeld(Integrator& cv, SampledStateT<T>& s, double at, const T& u, const T& ua) {
  const auto& p = *s.h.p;
  s.z = s.x;
  s.h.held = Piece(p, at, T(0.0), T(0.0), T(p.plant.l * p.actuator.effectiveness * u), u, ua);
  cv.Restart(at, s.z.data());
}

// A trajectory row of the values: the state x (phi, omega, l_m, v_m), the
// reference, the measured angle, the command, the applied input, f_r.
template <class T>
TrajectoryRow ValueRow(double t, const T* x, const T& phi_ref, const T& phi_meas, const CommandT<T>& cmd, const T& u,
                       const T& f_r, int mass_mode) {
  return TrajectoryRow{t,           Real(x[kPhi]),   Real(x[kOmega]), Real(x[kLm]), Real(x[kVm]),
                       Real(phi_ref), Real(phi_meas), Real(cmd.u_cmd), Real(u),      Real(cmd.s),
                       Real(cmd.f_hat), Real(f_r),    mass_mode};
}

// The row of sample instant t_k: the physical state, the measurement y, the
// command computed from it and the input u applied at t_k.
template <class T>
TrajectoryRow SampledRow(const SampledStateT<T>& s, double t_k, const ReferenceValueT<T>& ref, const T& y,
                         const CommandT<T>& cmd, const T& u) {
  const auto& p = *s.h.p;
  const auto& x = s.x;
  return ValueRow(t_k, x.data(), ref.phi_d, y, cmd, u, Disturbance(p, s.h.CosOf(x[kPhi]), x[kLm]),
                  s.h.mass.Reported(Real(x[kVm])));
}


// The sampled loop of one run, one sample interval at a time. Sample() takes
// the sample at t_k (the measurement, the command, the row, the held command)
// and starts the interval to t_k+1; the caller advances the integrator towards
// t_next() and hands every return to Returned(), which handles a transition
// of the mass (and restarts the integrator) and says whether the interval
// goes on. RunSampled drives it with Advance; RunLanes steps many runs' loops
// together, one step at a time.
template <class T, class Integrator>
class SampledLoop {
 public:
  SampledLoop(Integrator& cv, const ParamsFor<T>& p, const RowObserver& observer,
              const std::vector<NoiseSample>* noise, Tangents<T>* tangents)
      : cv_(cv),
        p_(p),
        values_(static_cast<const Params&>(p)),
        observer_(observer),
        noise_(noise),
        tangents_(tangents),
        phi0_(Prepare()),
        metrics_(values_, phi0_),
        controller_(p),
        delay_(p.controller.delay_samples),
        generator_(p.sensor.seed, DegToRad(p.sensor.noise_std_deg), DegToRad(p.sensor.rate_noise_std_deg)),
        n_(p.GridIntervals()),
        ts_(p.controller.sample_time),
        lagged_(p.actuator.lagged()),
        restart_every_sample_(p.sim.hold == HoldMethod::kRestart) {
    result_.status = Status::kOk;
    s_.z = s_.x;
  }

  /// Takes sample k and starts the interval after it; false once the run is over.
  bool Sample() {
    if (done_) return false;
    const auto& p = p_;
    auto& s = s_;
    const long k = k_;
    const double t_k = static_cast<double>(k) * ts_;
    const T q = s.h.held.Q(t_k), qd = s.h.held.Qd(t_k);
    s.ToPhysical(t_k);
    const NoiseSample nk = noise_ ? (*noise_)[static_cast<size_t>(k)] : generator_.Next();
    const ReferenceValueT<T> ref = EvaluateReference(p.reference, t_k);
    const T y = s.x[kPhi] + nk.n_phi;
    const CommandT<T> cmd = controller_.Step(y, s.x[kOmega] + nk.n_rate, ref);
    const T applied = delay_.Push(cmd.u);  // held on [t_k, t_k+1)
    if (lagged_ && k > 0) ua_ = s.h.held.Ua(t_k);
    const TrajectoryRow row = SampledRow(s, t_k, ref, y, cmd, lagged_ ? ua_ : applied);
    if (!std::isfinite(row.u_cmd)) {
      StopNonFinite(result_, "the command", t_k);
      done_ = true;
      return false;
    }
    metrics_.Add(row);
    if constexpr (IsDual<T>::value) {
      tangents_->CheckCommand(t_k, cmd);
      tangents_->Row(t_k, s.x.data(), ref.phi_d, cmd, lagged_ ? ua_ : applied);
    }
    if (lagged_) {
      const T effort = LaggedEffort(applied, ua_, ts_, p.actuator.tau);
      metrics_.SetPendingEffort(Real(effort));
      if constexpr (IsDual<T>::value) tangents_->SetPendingEffort(effort);
    }
    if (observer_) observer_(row);
    ++result_.rows;
    if (k == n_) {
      done_ = true;
      return false;
    }

    if (k == 0 || restart_every_sample_ || std::fabs(Real(q)) > kMaxHeldAngle || std::fabs(Real(qd)) > kMaxHeldRate) {
      RestartHeld(cv_, s, t_k, applied, ua_);
    } else {
      s.h.held = Piece(p, t_k, q, qd, s.h.held.base, applied, ua_);
    }
    applied_ = applied;
    t_next_ = static_cast<double>(k + 1) * ts_;
    budget_ = EventBudget();
    cv_.SetStopTime(t_next_);
    return true;
  }

  /// The end of the current interval, where the integrator is to stop.
  double t_next() const { return t_next_; }

  /// The integrator returned `flag` at t: handles a transition of the mass; true while the interval goes on
  /// (the integrator restarted, its stop time set again).
  bool Returned(IntegratorReturn flag, double t) {
    auto& s = s_;
    // element by element: a copy of four numbers the compiler keeps in registers (std::copy becomes a call)
    const auto* state = cv_.state();
    for (int i = 0; i < kSampledDim; ++i) s.z[static_cast<size_t>(i)] = state[i];
    if (flag == IntegratorReturn::kRoot) {
      int found[kSampledRoots];
      budget_.Note(t);
      cv_.RootsFound(found);
      s.ToPhysical(t);
      if constexpr (std::is_same_v<T, double>) {
        HandleMassRoots(*s.h.p, found, t, s.x.data(), s.h.mass, result_.events);
      } else {
        SampledMassJump(s, found, t, applied_, result_.events, *tangents_);
      }
      // the mass changed mode: a new field, a new start
      RestartHeld(cv_, s, t, applied_, s.h.p->actuator.lagged() ? s.h.held.Ua(t) : applied_);
      if (!TooClose(t, t_next_)) {
        cv_.SetStopTime(t_next_);
        return true;
      }
    }
    if (!AllFinite(s.z.data(), kSampledDim)) {
      StopNonFinite(result_, "the state", t);
      done_ = true;
    }
    ++k_;
    return false;
  }

  /// An integrator failure ends the run.
  void Fail(const SolverError& e) {
    StopSolverFailure(result_, e);
    done_ = true;
  }

  SimResult Finish() {
    result_.metrics = metrics_.Finish();
    result_.stats = cv_.Stats();
    return std::move(result_);
  }

  /// What the field and the root functions read (the lanes' stages read it too).
  HybridT<T>& hybrid() { return s_.h; }

 private:
  // The integrator's set-up and the initial state; returns the initial angle.
  double Prepare() {
    s_.h.p = &p_;
    s_.h.base = &values_;
    s_.h.dist_gain = p_.mass.m * p_.plant.g / p_.mass.J_m;
    SetUp(cv_, p_, s_.h);
    int dirs[kSampledRoots];
    MassRootDirections(p_.mass.friction, dirs);
    cv_.SetRootDirections(dirs, kSampledRoots);
    InitialState(p_, s_.x.data(), s_.h.mass);
    return Real(s_.x[kPhi]);
  }

  Integrator& cv_;
  const ParamsFor<T>& p_;
  const Params& values_;
  const RowObserver& observer_;
  const std::vector<NoiseSample>* noise_;
  Tangents<T>* tangents_;
  SimResult result_;
  SampledStateT<T> s_;
  double phi0_;
  MetricsAccumulator metrics_;
  SampledControllerT<ParamsFor<T>, T> controller_;
  DelayLine<T> delay_;
  NoiseGenerator generator_;
  long n_;
  double ts_;
  bool lagged_, restart_every_sample_;
  T ua_ = 0.0;  // lagged actuator: u_a(t_k), u_a(0) = 0
  T applied_ = 0.0;  // the command held on the current interval
  long k_ = 0;
  double t_next_ = 0;
  EventBudget budget_;
  bool done_ = false;
};

template <class T, class Integrator>
SimResult RunSampled(Integrator& cv, const ParamsFor<T>& p, const RowObserver& observer,
                     const std::vector<NoiseSample>* noise, Tangents<T>* tangents = nullptr) {
  SampledLoop<T, Integrator> loop(cv, p, observer, noise, tangents);
  try {
    while (loop.Sample()) {
      double t = 0;
      IntegratorReturn flag;
      do {
        flag = cv.Advance(loop.t_next(), t);
      } while (loop.Returned(flag, t));
    }
  } catch (const SolverError& e) {
    loop.Fail(e);
  }
  return loop.Finish();
}

// Continuous mode: the initial state of the plant and of the controller
// (I = 0, f_hat = f_hat_init, no effort yet), the offset of s that makes
// s(0) = 0, and the branches of the two kinks at t = 0.
template <class T>
void InitialContinuousState(const ParamsFor<T>& p, T* x, HybridT<T>& h) {
  InitialState(p, x, h.mass);
  x[kInt] = 0.0;
  x[kFhat] = p.controller.f_hat_init;
  x[kEffort] = 0.0;
  if (p.actuator.lagged()) x[kUa] = 0.0;
  const ReferenceValueT<T> ref0 = EvaluateReference(p.reference, 0.0);
  h.s_offset = SlidingOffset(p.controller, T(x[kPhi] - ref0.phi_d), T(x[kOmega] - ref0.phi_d_dot));
  const CommandT<T> c0 = LawAt(h, 0.0, x);
  const double u_max = Real(p.actuator.u_max);
  h.branches.clamp = c0.u_cmd >= u_max ? 1 : (c0.u_cmd <= -u_max ? -1 : 0);
  const double G = Real(p.controller.Gamma);
  h.branches.sat = c0.s >= G ? 1 : (c0.s <= -G ? -1 : 0);
}

// Continuous mode's output: the grid rows to the observer and the metrics,
// and the time spent on a limited branch of the clamp (|u_cmd| >= u_max).
template <class T>
struct ContinuousOutput {
  const HybridT<T>& h;
  MetricsAccumulator& metrics;
  const RowObserver& observer;
  SimResult& result;
  Tangents<T>* tangents = nullptr;
  double saturated_time = 0;     // over the closed saturated intervals
  double t_saturated_since = 0;  // start of the current one, when the clamp is on

  // Emits the row at t_j from the state xs there (on the current branches).
  void Emit(double t_j, const T* xs) {
    const auto& p = *h.p;
    const ReferenceValueT<T> ref = EvaluateReference(p.reference, t_j);
    const CommandT<T> cmd = LawAt(h, t_j, xs);
    const T u_a = p.actuator.lagged() ? xs[kUa] : cmd.u;
    const TrajectoryRow row = ValueRow(t_j, xs, ref.phi_d, xs[kPhi], cmd, u_a, Disturbance(p, h.CosOf(xs[kPhi]), xs[kLm]),
                                       h.mass.Reported(Real(xs[kVm])));
    metrics.Add(row);
    const double sat_now = saturated_time + (h.branches.clamp != 0 ? t_j - t_saturated_since : 0.0);
    metrics.SetIntegrals(Real(xs[kEffort]), sat_now, t_j);
    if constexpr (IsDual<T>::value) {
      tangents->Row(t_j, xs, ref.phi_d, cmd, u_a);
      tangents->SetEffort(xs[kEffort]);
    }
    if (observer) observer(row);
    ++result.rows;
  }
};

// Applies a root of the clamp's or the sat's slots at t: the branch moves on,
// and a saturated interval opens or closes.
template <class T>
void HandleKinkRoots(const int* found, double t, HybridT<T>& h, ContinuousOutput<T>& out) {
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

// The values of the continuous field at the state x.
template <class T>
void ContinuousFieldValues(const HybridT<T>& h, double t, const T* x, double* f) {
  std::array<T, kLaggedDim> dx{};
  ContinuousField(t, x, dx.data(), const_cast<HybridT<T>*>(&h));
  for (int i = 0; i < h.dim; ++i) f[i] = Real(dx[i]);
}

// A transition at t in continuous mode, with derivatives (see JumpTime).
template <class T>
void ContinuousJump(HybridT<T>& h, const int* found, double t, T* x, ContinuousOutput<T>& out,
                    std::vector<MassEvent>& events, Tangents<T>& tangents) {
  const auto& p = *h.p;
  const Params& b = *h.base;
  const int n_found = CountFound(found, 0, kContinuousRoots);
  if (n_found > 1) tangents.Note(t, "simultaneous", "two transitions at one instant");
  int slot = FirstMassSlot(found);
  if (slot < 0)
    for (int i = kClampRoot; i < kContinuousRoots && slot < 0; ++i)
      if (found[i]) slot = i;
  double f_minus[kLaggedDim], f_plus[kLaggedDim];
  ContinuousFieldValues(h, t, x, f_minus);
  // the event function with the derivatives, and its rate along the flow
  T g[kContinuousRoots];
  ContinuousRootsOf(p, EvaluateReference(p.reference, t), x, h.s_offset, h.mass, h.branches, AngleT<T>(x[kPhi]), g);
  using D = Dual<1>;
  D xs[kLaggedDim];
  for (int i = 0; i < kLaggedDim; ++i) xs[i] = i < h.dim ? D(Real(x[i]), {f_minus[i]}) : D(0.0);
  D g1[kContinuousRoots];
  ContinuousRootsOf(b, EvaluateReference(b.reference, D(t, {1.0})), xs, D(Real(h.s_offset)), h.mass, h.branches,
                    AngleT<D>(xs[kPhi]), g1);
  const T tau = JumpTime(g[slot], g1[slot].d[0], f_minus, x, h.dim, t, tangents);
  const size_t before = events.size();
  int n = 0;
  if (HandleMassRoots(p, found, t, x, h.mass, events, &n)) {
    if (n == 0) tangents.Note(t, "touch", "the mass's velocity touched zero and it slipped on the same way");
    for (size_t i = before; i < events.size(); ++i) tangents.Event(t, EventName(events[i].kind), tau);
  } else {
    HandleKinkRoots(found, t, h, out);
    tangents.Event(t, slot < kSatRoot ? "clamp" : "sat", tau);
  }
  ContinuousFieldValues(h, t, x, f_plus);
  JumpAfter(tau, f_plus, x, h.dim);
}

// Time of grid row j of n, spacing dt; the last one is t_end exactly.
double GridTime(long j, long n, double dt, double t_end) { return j == n ? t_end : static_cast<double>(j) * dt; }

// Emits the rows j, j+1, ... inside the step that ended at t, from its
// interpolant. Rows before a root belong to the old branch; a row at the root
// itself is emitted after the transition, like the sampled mode's. Returns
// the first row not emitted.
template <class Integrator, class T>
long EmitRowsOfStep(Integrator& cv, ContinuousOutput<T>& out, long j, double t, bool root) {
  const auto& p = *out.h.p;
  const long n = p.GridIntervals();
  const double dt = p.sim.output_dt;
  const double t_end = static_cast<double>(n) * dt;
  std::array<T, kLaggedDim> xi{};
  for (; j <= n; ++j) {
    const double t_j = GridTime(j, n, dt, t_end);
    if (root ? t_j >= t : t_j > t && !TooClose(t, t_j)) break;
    cv.Interpolate(t_j, xi.data());
    if (!AllFinite(xi.data(), out.h.dim)) break;
    out.Emit(t_j, xi.data());
  }
  return j;
}

template <class T, class Integrator>
SimResult RunContinuous(Integrator& cv, const ParamsFor<T>& p, const RowObserver& observer,
                        Tangents<T>* tangents = nullptr) {
  SimResult result;
  HybridT<T> h;
  const Params& values = static_cast<const Params&>(p);
  h.p = &p;
  h.base = &values;
  h.dim = p.actuator.lagged() ? kLaggedDim : kContinuousDim;
  SetUp(cv, p, h);
  int dirs[kContinuousRoots];
  MassRootDirections(p.mass.friction, dirs);
  for (int i = kMassRoots; i < kContinuousRoots; ++i) dirs[i] = +1;
  cv.SetRootDirections(dirs, kContinuousRoots);

  std::array<T, kLaggedDim> x{};
  InitialContinuousState(p, x.data(), h);
  MetricsAccumulator metrics(values, Real(x[kPhi]));
  ContinuousOutput<T> out{h, metrics, observer, result, tangents};
  if constexpr (IsDual<T>::value) {
    const CommandT<T> c0 = LawAt(h, 0.0, x.data());
    if (std::fabs(Real(c0.u_cmd)) == Real(p.actuator.u_max))
      tangents->Note(0.0, "clamp", "the initial command is exactly at the actuator limit");
  }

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
      if constexpr (std::is_same_v<T, double>) {
        if (!HandleMassRoots(p, found, t, x.data(), h.mass, result.events)) HandleKinkRoots(found, t, h, out);
      } else {
        ContinuousJump(h, found, t, x.data(), out, result.events, *tangents);
      }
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

// A run with derivatives by P lanes (P >= the number of options): the
// options seeded in the first lanes of a ParamsOf<Dual<P>>.
template <int P>
SimResult RunDual(const Params& params, const std::vector<int>& ids, const RowObserver& observer,
                  const std::vector<NoiseSample>* noise, Sensitivity& out, const TangentObserver& tangent_observer) {
  using T = Dual<P>;
  ParamsOf<T> p(params);
  for (size_t j = 0; j < ids.size(); ++j) NumericField(p, ids[j])->d[j] = 1.0;
  T phi0 = DegToRadOf(p.sim.phi0_deg);
  Tangents<T> tangents(p, phi0, static_cast<int>(ids.size()), out, tangent_observer);
  // The initial mode is a discrete choice: it has no derivative where it is on a boundary.
  const MassParams& m = params.mass;
  const double phi0v = Real(phi0);
  const bool v_opt = std::find(ids.begin(), ids.end(), 6) != ids.end();
  if (m.friction == Friction::kCoulomb && m.v_init == 0.0 && v_opt)
    tangents.Note(0.0, "initial_mode", "mass.v_init = 0: its sign chooses the initial mode of the mass");
  if (m.friction == Friction::kCoulomb && m.v_init == 0.0 && std::fabs(std::sin(phi0v)) == m.mu_s * std::cos(phi0v))
    tangents.Note(0.0, "initial_mode", "the initial angle is exactly at the break-away threshold");
  if (std::fabs(m.l_init) == m.l_max && m.v_init == 0.0)
    tangents.Note(0.0, "initial_mode", "the mass starts exactly at an end stop");
  SimResult result;
  if (params.sim.method != Method::kDopri5) {
    // CVODES: the sensitivities' tolerances scaled by the options' sizes
    std::vector<double> pbar;
    for (int id : ids) {
      const double v = Real(*NumericField(p, id));
      pbar.push_back(v != 0.0 && std::isfinite(v) ? std::fabs(v) : 1.0);
    }
    const bool continuous = params.continuous();
    const int dim = StateDim(continuous, params.actuator.lagged());
    SunContext context;
    CvodesDual<P> cv(context, continuous, dim, params.sim.method, static_cast<int>(ids.size()), pbar);
    result = continuous ? RunContinuous<T>(cv, p, observer, &tangents) : RunSampled<T>(cv, p, observer, noise, &tangents);
    out.plain_values = cv.base().SensitivityInterventions() == 0;
  } else if (params.continuous()) {
    if (params.actuator.lagged()) {
      LaggedDopri5T<T> cv(kContinuousRoots, ContinuousProblemT<T>{});
      result = RunContinuous<T>(cv, p, observer, &tangents);
    } else {
      ContinuousDopri5T<T> cv(kContinuousRoots, ContinuousProblemT<T>{});
      result = RunContinuous<T>(cv, p, observer, &tangents);
    }
  } else {
    SampledDopri5T<T> cv(kSampledRoots, SampledProblemT<T>{});
    result = RunSampled<T>(cv, p, observer, noise, &tangents);
  }
  if (result.ok()) tangents.Finish();
  return result;
}

}  // namespace

namespace {

// The checks Simulator::Run makes of a sampled run before it starts and of its metrics after (below).
void CheckNoise(const Params& params, const std::vector<NoiseSample>* noise);
SimResult CheckMetrics(SimResult result);

// Sampled runs with sim.method = dopri5 stepped together in lanes: each lane
// is a whole run (its loop and its integrator, as Simulator::Run has them),
// and every step of the lanes' runs is one attempt of the kernel for all of
// them: BeginStep per lane, the stages in the kernel, FinishStep per lane,
// which judges the attempt (its error test, its roots: a lane that meets an
// event or a rejection finishes that step by the scalar logic while the
// others go on). A run that ends leaves its lane to the next one queued.
class LaneRunner {
 public:
  void Run(const std::vector<BatchItem*>& queue, int width) {
    const lanes::StepKernel kernel = lanes::KernelFor(width);
    if (!kernel) throw std::invalid_argument("Simulator::RunBatch: no kernel for " + std::to_string(width) + " lanes");
    // No run is left in a lane from before, and the lanes never move (a run's integrator points into it).
    for (Lane& lane : lanes_) Clear(lane);
    lanes_.reserve(lanes::kMaxLanes);
    while (static_cast<int>(lanes_.size()) < width) {
      lanes_.emplace_back();
      lanes_.back().cv = std::make_unique<SampledDopri5>(kSampledRoots, SampledProblemT<double>{});
    }
    queue_ = &queue;
    next_ = 0;
    // Lane j is column j of the block; an idle lane's column holds numbers that are computed and not read.
    lanes::StepBlock& block = *block_;
    block = lanes::StepBlock{};
    int busy = 0;
    for (int j = 0; j < width; ++j) busy += Load(j);
    bool in_tick[lanes::kMaxLanes];
    while (busy > 0) {
      bool any = false;
      block.any_lag = false;
      for (int j = 0; j < width; ++j) {
        Lane& lane = lanes_[static_cast<size_t>(j)];
        in_tick[j] = false;
        if (!lane.item) continue;
        if (!Begin(lane)) {
          if (!Load(j)) --busy;
          continue;
        }
        Gather(lane, j, block);
        in_tick[j] = any = true;
      }
      if (!any) continue;
      kernel(block);
      for (int j = 0; j < width; ++j)
        if (in_tick[j] && !Finish(lanes_[static_cast<size_t>(j)], j, block) && !Load(j)) --busy;
    }
  }

 private:
  struct Lane {
    std::unique_ptr<SampledDopri5> cv;
    std::optional<SampledLoop<double, SampledDopri5>> loop;
    BatchItem* item = nullptr;  // the run in the lane; null when it is idle
    SampledDopri5::Attempt attempt;
    Hybrid::AngleState angles;  // before the attempt's stages
    static void Restore(void* lane) {
      Lane& l = *static_cast<Lane*>(lane);
      l.loop->hybrid().RestoreAngles(l.angles);
    }
  };

  // The run of the lane is over: its result (or what it threw) to its item.
  void Deliver(Lane& lane) {
    lane.item->result = CheckMetrics(lane.loop->Finish());
    Clear(lane);
  }
  void Threw(Lane& lane) {
    lane.item->error = std::current_exception();
    Clear(lane);
  }
  void Clear(Lane& lane) {
    lane.loop.reset();
    lane.item = nullptr;
  }

  // The next sample of the lane's run and the interval after it; false when the run is over (delivered).
  bool NextInterval(Lane& lane) {
    try {
      if (lane.loop->Sample()) {
        lane.cv->BeginAdvance(lane.loop->t_next());
        return true;
      }
    } catch (const SolverError& e) {
      lane.loop->Fail(e);
    } catch (...) {  // as Run would throw it
      Threw(lane);
      return false;
    }
    Deliver(lane);
    return false;
  }

  // Starts queued runs in lane j until one has an interval to step; false when the queue is empty.
  bool Load(int j) {
    Lane& lane = lanes_[static_cast<size_t>(j)];
    while (next_ < queue_->size()) {
      BatchItem& item = *(*queue_)[next_++];
      lane.item = &item;
      try {
        item.params->Validate();
        CheckNoise(*item.params, item.noise);
        lane.loop.emplace(*lane.cv, *item.params, item.observer, item.noise, nullptr);
        Constants(lane, j, *block_);
        if (NextInterval(lane)) return true;
      } catch (...) {
        Threw(lane);
      }
    }
    return false;
  }

  // The lane's next attempt; false when its run is over.
  bool Begin(Lane& lane) {
    try {
      lane.cv->BeginStep(lane.attempt);
      return true;
    } catch (const SolverError& e) {
      lane.loop->Fail(e);
      Deliver(lane);
    } catch (...) {
      Threw(lane);
    }
    return false;
  }

  // The attempt's end from lane j of the block: the step judged, and the run moved on; false when it is over.
  bool Finish(Lane& lane, int j, const lanes::StepBlock& b) {
    Angle centre, last;
    centre.phi = b.centre_phi[j];
    centre.sin = b.centre_sin[j];
    centre.cos = b.centre_cos[j];
    last.phi = b.last_phi[j];
    last.sin = b.last_sin[j];
    last.cos = b.last_cos[j];
    lane.loop->hybrid().AfterStages(centre, last);
    SampledDopri5::State y_new, f_new, err;
    for (int i = 0; i < kSampledDim; ++i) {
      y_new[static_cast<size_t>(i)] = b.y_new[i][j];
      f_new[static_cast<size_t>(i)] = b.f_new[i][j];
      err[static_cast<size_t>(i)] = b.err[i][j];
    }
    try {
      double t = 0;
      const IntegratorReturn flag =
          lane.cv->FinishStep(lane.attempt, y_new, f_new, err, t, &Lane::Restore, &lane, &b.error_mean[j]);
      if (flag == IntegratorReturn::kSuccess) return true;
      if (lane.loop->Returned(flag, t)) {
        lane.cv->BeginAdvance(lane.loop->t_next());
        return true;
      }
    } catch (const SolverError& e) {
      lane.loop->Fail(e);
      Deliver(lane);
      return false;
    } catch (...) {
      Threw(lane);
      return false;
    }
    return NextInterval(lane);
  }

  // The lane's attempt and field into column j of the block.
  static void Gather(Lane& lane, int j, lanes::StepBlock& b) {
    SampledDopri5& cv = *lane.cv;
    const Hybrid& h = lane.loop->hybrid();
    b.t[j] = cv.time();
    b.h[j] = lane.attempt.h;
    for (int i = 0; i < kSampledDim; ++i) {
      b.y[i][j] = cv.state()[i];
      b.f[i][j] = cv.derivative()[i];
    }
    const HeldInputT<double>& held = h.held;
    b.t_a[j] = held.t_a;
    b.q_a[j] = held.q_a;
    b.qd_a[j] = held.qd_a;
    b.accel[j] = held.accel;
    b.base[j] = held.base;
    b.lag[j] = held.lag;
    b.tau[j] = held.tau;
    b.motion[j] = static_cast<double>(h.mass.motion);
    lane.angles = h.SaveAngles();
    const Angle& c = h.NearCentre();
    b.centre_phi[j] = c.phi;
    b.centre_sin[j] = c.sin;
    b.centre_cos[j] = c.cos;
    b.any_lag = b.any_lag || held.lag != 0.0;
  }
  // The numbers of the lane's run that its steps do not change, into column j.
  static void Constants(Lane& lane, int j, lanes::StepBlock& b) {
    const Hybrid& h = lane.loop->hybrid();
    b.dist_gain[j] = h.dist_gain;
    b.g[j] = h.p->plant.g;
    b.mu_k[j] = h.p->mass.mu_k;
    b.rtol[j] = h.p->sim.rtol;
    b.atol[j] = h.p->sim.atol;
  }

  std::vector<Lane> lanes_;
  std::unique_ptr<lanes::StepBlock> block_ = std::make_unique<lanes::StepBlock>();
  const std::vector<BatchItem*>* queue_ = nullptr;
  size_t next_ = 0;
};

}  // namespace

struct Simulator::Impl {
  SunContext context;
  LaneRunner lanes;
  // One integrator per (mode, method), created on first use and kept.
  std::map<std::pair<int, Method>, std::unique_ptr<CvodeIntegrator>> integrators;
  std::unique_ptr<SampledDopri5> dopri5_sampled;
  std::unique_ptr<ContinuousDopri5> dopri5_continuous;
  std::unique_ptr<LaggedDopri5> dopri5_lagged;

  CvodeIntegrator& Get(bool continuous, bool lagged, Method method) {
    const int dim = StateDim(continuous, lagged);
    auto& slot = integrators[{dim, method}];
    if (!slot) {
      slot = continuous ? std::make_unique<CvodeIntegrator>(context, dim, kContinuousRoots, method, &ContinuousRhs,
                                                            &ContinuousRoots<double>)
                        : std::make_unique<CvodeIntegrator>(context, dim, kSampledRoots, method, &SampledRhs,
                                                            &SampledRoots<double>);
    }
    return *slot;
  }

  SimResult RunSampled(const Params& p, const RowObserver& observer, const std::vector<NoiseSample>* noise) {
    if (p.sim.method != Method::kDopri5)
      return tra::RunSampled<double>(Get(false, false, p.sim.method), p, observer, noise);
    if (!dopri5_sampled)
      dopri5_sampled = std::make_unique<SampledDopri5>(kSampledRoots, SampledProblemT<double>{});
    return tra::RunSampled<double>(*dopri5_sampled, p, observer, noise);
  }
  SimResult RunContinuous(const Params& p, const RowObserver& observer) {
    const bool lagged = p.actuator.lagged();
    if (p.sim.method != Method::kDopri5) return tra::RunContinuous<double>(Get(true, lagged, p.sim.method), p, observer);
    if (lagged) {
      if (!dopri5_lagged)
        dopri5_lagged = std::make_unique<LaggedDopri5>(kContinuousRoots, ContinuousProblemT<double>{});
      return tra::RunContinuous<double>(*dopri5_lagged, p, observer);
    }
    if (!dopri5_continuous)
      dopri5_continuous = std::make_unique<ContinuousDopri5>(kContinuousRoots, ContinuousProblemT<double>{});
    return tra::RunContinuous<double>(*dopri5_continuous, p, observer);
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

// The noise checks of a sampled run.
void CheckNoise(const Params& params, const std::vector<NoiseSample>* noise) {
  if (!noise && !params.sensor.noise_file.empty())
    throw std::logic_error("Simulator::Run: sensor.noise_file names " + params.sensor.noise_file +
                           " but no noise was passed; the caller reads the file and passes its samples");
  const long rows = params.GridIntervals() + 1;
  if (noise && static_cast<long>(noise->size()) < rows)
    throw std::invalid_argument("the noise sequence has " + std::to_string(noise->size()) + " samples, the run needs " +
                                std::to_string(rows));
}

}  // namespace

int ResolveLanes(int lanes) { return lanes == 0 ? lanes::AutoLanes() : lanes; }

void Simulator::RunBatch(std::vector<BatchItem>& items, int lanes) {
  lanes = ResolveLanes(lanes);
  if (lanes != 1 && lanes != 2 && lanes != 4 && lanes != 8)
    throw std::invalid_argument("Simulator::RunBatch: lanes is 0 (auto), 1, 2, 4 or 8, not " + std::to_string(lanes));
  std::vector<BatchItem*> queue;
  for (BatchItem& item : items) {
    item.error = nullptr;
    const Params& p = *item.params;
    if (lanes > 1 && !p.continuous() && p.sim.method == Method::kDopri5) {
      queue.push_back(&item);
      continue;
    }
    try {
      item.result = Run(p, item.observer, item.noise);
    } catch (...) {
      item.error = std::current_exception();
    }
  }
  if (!queue.empty()) impl_->lanes.Run(queue, lanes);
}

SimResult Simulator::Run(const Params& params, const RowObserver& observer, const std::vector<NoiseSample>* noise) {
  params.Validate();
  if (params.continuous()) return CheckMetrics(impl_->RunContinuous(params, observer));
  CheckNoise(params, noise);
  return CheckMetrics(impl_->RunSampled(params, observer, noise));
}

SimResult Simulator::Differentiate(const Params& params, const std::vector<std::string>& options, Sensitivity& out,
                                   const RowObserver& observer, const TangentObserver& tangents,
                                   const std::vector<NoiseSample>* noise) {
  params.Validate();
  if (!params.continuous()) CheckNoise(params, noise);
  std::vector<int> ids;
  const auto& names = DifferentiableOptions();
  for (const std::string& o : options) {
    const auto it = std::find(names.begin(), names.end(), o);
    if (it == names.end()) throw std::invalid_argument("Simulator::Differentiate: " + o + " is not differentiable");
    ids.push_back(static_cast<int>(it - names.begin()));
  }
  if (ids.empty() || ids.size() > static_cast<size_t>(kMaxSensitivityOptions))
    throw std::invalid_argument("Simulator::Differentiate: 1 to 8 options");
  out = Sensitivity{};
  out.options = options;
  SimResult result;
  if (ids.size() == 1) {
    result = RunDual<1>(params, ids, observer, noise, out, tangents);
  } else if (ids.size() == 2) {
    result = RunDual<2>(params, ids, observer, noise, out, tangents);
  } else if (ids.size() <= 4) {
    result = RunDual<4>(params, ids, observer, noise, out, tangents);
  } else {
    result = RunDual<8>(params, ids, observer, noise, out, tangents);
  }
  return CheckMetrics(result);
}

SimResult Simulate(const Params& params, const RowObserver& observer, const std::vector<NoiseSample>* noise) {
  Simulator sim;
  return sim.Run(params, observer, noise);
}

}  // namespace tra
