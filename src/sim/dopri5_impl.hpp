// The definitions of Dopri5Integrator (sim/dopri5.hpp), for the problems
// whose field is to be inlined into the stages of a step: include this in
// the file that instantiates them. src/sim/dopri5.cpp instantiates the
// FunctionProblem ones.
#pragma once

#include "sim/dopri5.hpp"
#include "base/format.hpp"
#include "sim/dual.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <stdexcept>

#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>

namespace tra {

namespace dopri5_detail {
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kSafety = 0.9;
constexpr double kMinFactor = 0.2;
constexpr double kMaxFactor = 5.0;
// An error norm below which kSafety e^(-1/5) exceeds kMaxFactor with room
// to spare: (kSafety / kMaxFactor)^5 = 1.9e-4.
constexpr double kGrowthLimitError = 1e-4;
// Steps between two returns above which the integration is given up (as
// CVODE's mxstep): a field that forces this many steps is not this model's.
constexpr long kMaxStepsPerCall = 1000000;

// Whether slot i's change from the baseline g0 to g is a crossing CVODE would
// report: a sign change, or reaching zero, in an allowed direction.
inline bool Crossed(double g0, double g, int direction) {
  if (g0 < 0 && g >= 0) return direction >= 0;
  if (g0 > 0 && g <= 0) return direction <= 0;
  return false;
}
}  // namespace dopri5_detail

// The algebra of a run with derivatives: odeint's, except that the error estimate (the sum whose target is
// `value_only`) is formed of the values alone, as the double run forms it: the step control reads no
// derivative, so its lanes would be work thrown away.
struct DualErrorAlgebra : boost::numeric::odeint::array_algebra {
  const void* value_only = nullptr;

  template <class S1, class S2, class S3, class S4, class S5, class S6, class S7, class Op>
  void for_each7(S1& s1, const S2& s2, const S3& s3, const S4& s4, const S5& s5, const S6& s6, const S7& s7,
                 Op op) const {
    if (static_cast<const void*>(&s1) != value_only) {
      boost::numeric::odeint::array_algebra::for_each7(s1, s2, s3, s4, s5, s6, s7, op);
      return;
    }
    // op is odeint's scale_sum6 of the error: t1 = a1 t2 + ... + a6 t7, left to right, as the Duals' values.
    for (size_t i = 0; i < s1.size(); ++i)
      s1[i] = typename S1::value_type(op.m_alpha1 * s2[i].v + op.m_alpha2 * s3[i].v + op.m_alpha3 * s4[i].v +
                                      op.m_alpha4 * s5[i].v + op.m_alpha5 * s6[i].v + op.m_alpha6 * s7[i].v);
  }
};

template <class State, class Scalar>
struct OdeintStepper {
  using type = boost::numeric::odeint::runge_kutta_dopri5<State>;
};
template <class State, int P>
struct OdeintStepper<State, Dual<P>> {
  using type = boost::numeric::odeint::runge_kutta_dopri5<State, double, State, double, DualErrorAlgebra>;
};

template <int N, class Problem, class Scalar>
struct Dopri5Integrator<N, Problem, Scalar>::Odeint {
  typename OdeintStepper<State, Scalar>::type stepper;
};

template <int N, class Problem, class Scalar>
Dopri5Integrator<N, Problem, Scalar>::Dopri5Integrator(int n_roots, Problem problem)
    : problem_(problem), n_roots_(n_roots) {
  if (n_roots < 0 || n_roots > kMaxRoots)
    throw SolverError("Dopri5Integrator: at most " + std::to_string(kMaxRoots) + " root slots", 0.0);
  odeint_ = std::make_unique<Odeint>();
}

template <int N, class Problem, class Scalar>
Dopri5Integrator<N, Problem, Scalar>::~Dopri5Integrator() = default;

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::SetTolerances(double rtol, double atol) {
  rtol_ = rtol;
  atol_ = atol;
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::SetRootDirections(const int* directions, int count) {
  if (count != n_roots_)
    throw std::invalid_argument("Dopri5Integrator::SetRootDirections: " + std::to_string(count) +
                                " directions given for " + std::to_string(n_roots_) + " root functions");
  std::copy(directions, directions + count, directions_);
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::Fail(const std::string& what) const {
  throw SolverError("dopri5: " + what + " at t = " + General(t_, 17), t_);
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::EvalField(double t, const State& x, State& dx) {
  ++stats_.rhs_evals;
  problem_.Field(t, x.data(), dx.data(), data_);
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::EvalRoots(double t, const State& x, double* g) {
  if (n_roots_ == 0) return;
  ++stats_.root_evals;
  if constexpr (std::is_same_v<Scalar, double>) {
    problem_.Roots(t, x.data(), g, data_);
  } else {
    double values[N];
    for (int i = 0; i < N; ++i) values[i] = Real(x[i]);
    problem_.Roots(t, values, g, data_);
  }
}

template <int N, class Problem, class Scalar>
double Dopri5Integrator<N, Problem, Scalar>::ErrorNorm(const State& err, const State& y_old, const State& y_new) const {
  double sum = 0;
  for (int i = 0; i < N; ++i) {
    const double w = atol_ + rtol_ * std::max(std::fabs(Real(y_old[i])), std::fabs(Real(y_new[i])));
    const double e = Real(err[i]) / w;
    sum += e * e;
  }
  // Below kGrowthLimitError the norm's value is not used (the step is
  // accepted and grows by kMaxFactor): no square root for the usual step.
  return NormOfMean(sum / N);
}

template <int N, class Problem, class Scalar>
double Dopri5Integrator<N, Problem, Scalar>::NormOfMean(double mean) {
  constexpr double kNoRoot = 0.99 * dopri5_detail::kGrowthLimitError * dopri5_detail::kGrowthLimitError;
  return mean < kNoRoot ? 0.0 : std::sqrt(mean);
}

// Hairer, Norsett and Wanner's starting step (Solving ODEs I, II.4): the step
// an Euler step's change of the field suggests, one field evaluation.
template <int N, class Problem, class Scalar>
double Dopri5Integrator<N, Problem, Scalar>::InitialStep() {
  double d0 = 0, d1 = 0;
  for (int i = 0; i < N; ++i) {
    const double sc = atol_ + rtol_ * std::fabs(Real(y_[i]));
    d0 += (Real(y_[i]) / sc) * (Real(y_[i]) / sc);
    d1 += (Real(f_[i]) / sc) * (Real(f_[i]) / sc);
  }
  d0 = std::sqrt(d0 / N);
  d1 = std::sqrt(d1 / N);
  const double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  State y1, f1;
  for (int i = 0; i < N; ++i) y1[i] = y_[i] + h0 * f_[i];
  EvalField(t_ + h0, y1, f1);
  double d2 = 0;
  for (int i = 0; i < N; ++i) {
    const double sc = atol_ + rtol_ * std::fabs(Real(y_[i]));
    d2 += ((Real(f1[i]) - Real(f_[i])) / sc) * ((Real(f1[i]) - Real(f_[i])) / sc);
  }
  d2 = std::sqrt(d2 / N) / h0;
  const double dmax = std::max(d1, d2);
  const double h1 = dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, 0.2);
  return std::min(100 * h0, h1);
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::Restart(double t0, const Scalar* y0) {
  if (started_) ++stats_.reinits;
  started_ = true;
  needs_restart_ = false;
  has_stop_ = false;
  t_ = t0;
  std::copy(y0, y0 + N, y_.begin());
  EvalField(t_, y_, f_);
  EvalRoots(t_, y_, g_);
  t_old_ = t_new_ = t_;
  y_old_ = y_new_ = y_;
  f_old_ = f_new_ = f_;
  // A slot exactly at zero takes the sign it has just after t0 (first-order
  // Taylor step), like CVODE's check at the start; if it is still zero the
  // slot stays inactive until it leaves zero.
  bool any_zero = false;
  for (int i = 0; i < n_roots_; ++i) any_zero = any_zero || g_[i] == 0.0;
  if (any_zero) {
    const double dt = 100 * dopri5_detail::kEps * (std::fabs(t_) + std::max(h_, 1e-3));
    State yp;
    for (int i = 0; i < N; ++i) yp[i] = y_[i] + dt * f_[i];
    EvalRoots(t_ + dt, yp, g_trial_);
    for (int i = 0; i < n_roots_; ++i)
      if (g_[i] == 0.0) g_[i] = g_trial_[i];
  }
  std::fill(found_, found_ + kMaxRoots, 0);
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::SetStopTime(double t_stop) {
  if (!(t_stop > t_)) Fail("the stop time is not ahead of the current time");
  t_stop_ = t_stop;
  has_stop_ = true;
}

template <int N, class Problem, class Scalar>
bool Dopri5Integrator<N, Problem, Scalar>::AnyCrossed(const double* g) const {
  bool any = false;
  for (int i = 0; i < n_roots_; ++i) any = any || dopri5_detail::Crossed(g_[i], g[i], directions_[i]);
  return any;
}

// Bisection on the continuous extension of the last step [t_old_, t_new_] of
// size h, whose end values of the root functions are g_new: a is before
// every crossing, b is at or after the first one. Stops at b.
template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::LocateRoot(double h, const double* g_new) {
  double a = t_old_, b = t_new_;
  State yb = y_new_;
  double gb[kMaxRoots];
  std::copy(g_new, g_new + n_roots_, gb);
  const double tol = 2 * dopri5_detail::kEps * (std::fabs(t_new_) + h);
  while (b - a > tol) {
    const double mid = a + 0.5 * (b - a);
    if (!(mid > a && mid < b)) break;
    State ym;
    Interpolate(mid, ym.data());
    double gm[kMaxRoots];
    EvalRoots(mid, ym, gm);
    if (AnyCrossed(gm)) {
      b = mid;
      yb = ym;
      std::copy(gm, gm + n_roots_, gb);
    } else {
      a = mid;
    }
  }
  for (int i = 0; i < n_roots_; ++i)
    found_[i] = dopri5_detail::Crossed(g_[i], gb[i], directions_[i]) ? (gb[i] > g_[i] ? 1 : -1) : 0;
  t_ = b;
  y_ = yb;
  needs_restart_ = true;
}

template <int N, class Problem, class Scalar>
[[gnu::always_inline]] inline void Dopri5Integrator<N, Problem, Scalar>::StartStep() {
  if (!started_) Fail("not started");
  if (needs_restart_) Fail("a root was returned: restart before stepping on");
  if (h_ <= 0) h_ = InitialStep();
}

template <int N, class Problem, class Scalar>
[[gnu::always_inline]] inline void Dopri5Integrator<N, Problem, Scalar>::Trial(Attempt& a) const {
  // field by field: the caller reads the fields, not the struct (no wide load of narrow stores)
  a.h = h_;
  a.lands = false;
  if (has_stop_ && t_ + 1.01 * a.h >= t_stop_) {
    a.h = t_stop_ - t_;
    a.lands = true;
  }
  a.t_new = a.lands ? t_stop_ : t_ + a.h;
  if (!(a.t_new > t_)) Fail("the step size fell below the resolution of t");
}


template <int N, class Problem, class Scalar>
[[gnu::always_inline]] inline bool Dopri5Integrator<N, Problem, Scalar>::Judge(const Attempt& a, const State& y_new, const State& f_new,
                                                 const State& err, bool rejected, IntegratorReturn& flag,
                                                 double& t_reached, const double* error_mean) {
  constexpr bool kDual = !std::is_same_v<Scalar, double>;
  const double h = a.h;
  const double e = error_mean ? NormOfMean(*error_mean) : ErrorNorm(err, y_, y_new);
  if (!(e <= 1.0)) {  // also a non-finite error estimate
    ++stats_.err_test_fails;
    const double factor = std::isfinite(e) ? std::max(dopri5_detail::kMinFactor, dopri5_detail::kSafety * std::pow(e, -0.2)) : dopri5_detail::kMinFactor;
    h_ = h * factor;
    if (h_ < 16 * dopri5_detail::kEps * std::max(std::fabs(t_), 1.0)) Fail("the step size fell below the resolution of t");
    return false;
  }
  ++stats_.steps;
  // Below kGrowthLimitError the formula gives more than kMaxFactor: no pow().
  double factor = e < dopri5_detail::kGrowthLimitError ? dopri5_detail::kMaxFactor
                                        : std::min(dopri5_detail::kMaxFactor, std::max(dopri5_detail::kMinFactor, dopri5_detail::kSafety * std::pow(e, -0.2)));
  if (rejected) factor = std::min(factor, 1.0);
  // A step shortened to land on the stop time does not shrink the next one.
  h_ = a.lands ? std::max(h_, h * factor) : h * factor;
  if (rejected) h_ = std::min(h_, h);

  t_old_ = t_;
  y_old_ = y_;
  f_old_ = f_;
  t_new_ = a.t_new;
  if constexpr (!kDual) {
    y_new_ = y_new;
    f_new_ = f_new;
  }

  EvalRoots(a.t_new, y_new, g_trial_);
  if (AnyCrossed(g_trial_)) {
    if (restore_) RefillStages(a, y_new);
    LocateRoot(h, g_trial_);
    t_reached = t_;
    flag = IntegratorReturn::kRoot;
    return true;
  }
  // The new baseline signs; a slot at exactly zero keeps its old sign.
  for (int i = 0; i < n_roots_; ++i)
    if (g_trial_[i] != 0.0) g_[i] = g_trial_[i];
  t_ = a.t_new;
  y_ = y_new;
  f_ = f_new;
  t_reached = t_;
  if (a.lands) {
    has_stop_ = false;
    flag = IntegratorReturn::kStopTime;
    return true;
  }
  flag = IntegratorReturn::kSuccess;
  return true;
}

template <int N, class Problem, class Scalar>
IntegratorReturn Dopri5Integrator<N, Problem, Scalar>::Attempts(long first, bool rejected, double& t_reached) {
  auto system = [this](const State& x, State& dx, double t) { EvalField(t, x, dx); };
  for (long attempt = first;; ++attempt) {
    if (attempt > dopri5_detail::kMaxStepsPerCall) Fail("too many rejected steps");
    Attempt a;
    Trial(a);
    // A run with derivatives takes the attempt straight into the step's end (y_new_, f_new_; nothing reads
    // them between two accepted steps), so that its Dual states are not copied twice more per step.
    constexpr bool kDual = !std::is_same_v<Scalar, double>;
    State y_local, f_local, err;
    State& y_new = kDual ? y_new_ : y_local;
    State& f_new = kDual ? f_new_ : f_local;
    if constexpr (kDual) odeint_->stepper.algebra().value_only = &err;
    odeint_->stepper.do_step(system, y_, f_, t_, y_new, f_new, a.h, err);
    IntegratorReturn flag;
    if (Judge(a, y_new, f_new, err, rejected, flag, t_reached)) return flag;
    rejected = true;
  }
}

template <int N, class Problem, class Scalar>
IntegratorReturn Dopri5Integrator<N, Problem, Scalar>::Step(double tout, double& t_reached) {
  (void)tout;  // as CVODE's CV_ONE_STEP: one step, bounded only by the stop time
  StartStep();
  return Attempts(0, false, t_reached);
}

template <int N, class Problem, class Scalar>
[[gnu::always_inline]] inline void Dopri5Integrator<N, Problem, Scalar>::BeginStep(Attempt& a) {
  CountAdvanceStep();
  StartStep();
  Trial(a);
}

template <int N, class Problem, class Scalar>
IntegratorReturn Dopri5Integrator<N, Problem, Scalar>::FinishStep(const Attempt& a, const State& y_new,
                                                                  const State& f_new, const State& err,
                                                                  double& t_reached, void (*restore)(void*),
                                                                  void* context, const double* error_mean) {
  stats_.rhs_evals += kFieldsPerStep;
  restore_ = restore;
  restore_context_ = context;
  IntegratorReturn flag;
  const bool judged = Judge(a, y_new, f_new, err, false, flag, t_reached, error_mean);
  restore_ = nullptr;
  if (judged) return flag;
  return Attempts(1, true, t_reached);
}

// The continuous extension reads the stages of the last attempt, which odeint's stepper keeps: a step whose
// stages were computed elsewhere has them computed again here, from the problem's state before them (restored),
// and the root functions at its end evaluated again, so that the problem is left as the step left it. Neither
// is counted: the step's evaluations were.
template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::RefillStages(const Attempt& a, const State& y_new) {
  restore_(restore_context_);
  auto system = [this](const State& x, State& dx, double t) { problem_.Field(t, x.data(), dx.data(), data_); };
  State y, f, err;
  odeint_->stepper.do_step(system, y_old_, f_old_, t_old_, y, f, a.h, err);
  if (n_roots_ > 0) {
    double g[kMaxRoots];
    if constexpr (std::is_same_v<Scalar, double>) problem_.Roots(a.t_new, y_new.data(), g, data_);
  }
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::BeginAdvance(double tout) {
  // Land on tout exactly rather than interpolate past it.
  if (!has_stop_ || t_stop_ > tout) SetStopTime(tout);
  advance_steps_ = 0;
}

template <int N, class Problem, class Scalar>
[[gnu::always_inline]] inline void Dopri5Integrator<N, Problem, Scalar>::CountAdvanceStep() {
  if (advance_steps_++ > dopri5_detail::kMaxStepsPerCall) Fail("too many steps before the output time");
}

template <int N, class Problem, class Scalar>
IntegratorReturn Dopri5Integrator<N, Problem, Scalar>::Advance(double tout, double& t_reached) {
  BeginAdvance(tout);
  while (true) {
    CountAdvanceStep();
    const IntegratorReturn flag = Step(tout, t_reached);
    if (flag != IntegratorReturn::kSuccess) return flag;
  }
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::Interpolate(double t, Scalar* out) const {
  if (t_new_ == t_old_ || t == t_new_) {
    std::copy(y_new_.begin(), y_new_.end(), out);
    return;
  }
  State x;
  odeint_->stepper.calc_state(t, x, y_old_, f_old_, t_old_, y_new_, f_new_, t_new_);
  std::copy(x.begin(), x.end(), out);
}

template <int N, class Problem, class Scalar>
void Dopri5Integrator<N, Problem, Scalar>::RootsFound(int* found) const {
  std::copy(found_, found_ + n_roots_, found);
}

}  // namespace tra
