// An explicit Runge-Kutta integrator with the interface the simulator uses of
// CvodeIntegrator: Dormand-Prince 5(4) (Boost.Odeint's runge_kutta_dopri5
// stepper: its stages, error estimate and 4th-order continuous extension),
// with the step-size control, stop time and root finding written here.
//
// - Error control per step: the weighted RMS norm of odeint's embedded error
//   estimate, weights 1 / (rtol max(|y_old|, |y_new|) + atol), must be <= 1;
//   the next step is 0.9 h err^(-1/5), limited to [0.2 h, 5 h].
// - A step never passes the stop time: a step that would end within 1 % of it
//   or beyond is cut (or stretched) to land on it exactly (kStopTime), so in sampled mode every sample instant is
//   a step end and no value there is interpolated.
// - Roots as CVODE's: after each step the root functions are evaluated at its
//   end; a slot whose sign changed (in its allowed direction) since the step's
//   start is bracketed on the continuous extension and bisected to the
//   resolution of t; the step is cut at the right end of the bracket, which is
//   returned with kRoot and the slots found. A slot that is exactly
//   zero at a restart takes its sign from just after it, as CVODE does.
// - After a root the caller restarts (the field changes with the discrete
//   state there); Restart recomputes the derivative and keeps the step size.
//   Without a restart, the derivative at a step end is reused (FSAL), also
//   across stop times: the sampled mode's held command (sim.hold=exact) does
//   not change the field of the stepped state at a sample instant.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "sim/integrator.hpp"

namespace tra {

/// The field dx = f(t, x) and the root functions g(t, x) of a problem.
using ExplicitField = void (*)(double t, const double* x, double* dx, void* data);
using ExplicitRoots = void (*)(double t, const double* x, double* g, void* data);

/// A problem given by two function pointers. A Problem type with the same two
/// members whose bodies the compiler sees (the simulator's fields, with
/// sim/dopri5_impl.hpp) has them inlined into the stages of a step.
struct FunctionProblem {
  ExplicitField field = nullptr;
  ExplicitRoots roots = nullptr;
  void Field(double t, const double* x, double* dx, void* data) const { field(t, x, dx, data); }
  void Roots(double t, const double* x, double* g, void* data) const { roots(t, x, g, data); }
};

/// Scalar: double, or a Dual (src/sim/dual.hpp) for the exact derivatives of
/// the computed steps: the stages, the error estimate and the continuous
/// extension run on Scalar, while the step control, the root functions and
/// their location read the values alone, so a Dual run takes the steps of a
/// double run. The problem's Field then takes Scalar states; its Roots take
/// the values (doubles) always.
template <int N, class Problem = FunctionProblem, class Scalar = double>
class Dopri5Integrator {
 public:
  static constexpr int kMaxRoots = 8;
  using State = std::array<Scalar, N>;

  Dopri5Integrator(int n_roots, Problem problem);
  /// The problem of two function pointers (Problem = FunctionProblem).
  Dopri5Integrator(int n_roots, ExplicitField field, ExplicitRoots roots)
      : Dopri5Integrator(n_roots, Problem{field, roots}) {}
  ~Dopri5Integrator();
  Dopri5Integrator(const Dopri5Integrator&) = delete;
  Dopri5Integrator& operator=(const Dopri5Integrator&) = delete;

  void SetUserData(void* data) { data_ = data; }
  void SetTolerances(double rtol, double atol);
  /// +1: only rising crossings of the slot, -1: only falling, 0: both; one
  /// per root function.
  /// @throws std::invalid_argument unless count is the number of root functions.
  void SetRootDirections(const int* directions, int count);
  /// Restarts at (t0, y0); the step size of the run so far is kept.
  void Restart(double t0, const Scalar* y0);
  void SetStopTime(double t_stop);
  /// Steps until tout (kSuccess), the stop time (kStopTime) or a root
  /// (kRoot); throws SolverError on a failure.
  IntegratorReturn Advance(double tout, double& t_reached);
  /// One step (never past the stop time); returns as Advance, kSuccess
  /// meaning one step taken.
  IntegratorReturn Step(double tout, double& t_reached);
  /// Advance split into its steps, for a caller that steps many integrators
  /// together (src/sim/lanes): BeginAdvance(tout); then for every step
  /// BeginStep(), the attempt's stages from state() and derivative() at
  /// time() (do_step's arithmetic, done by the caller), and FinishStep(),
  /// until FinishStep returns other than kSuccess. The returns, the state and
  /// the counters are Advance's bit for bit when the caller's stages are
  /// odeint's and the problem's side effects (its stage evaluations) are
  /// applied as the field's.
  struct Attempt {
    double h = 0;        ///< the step size tried
    bool lands = false;  ///< the step ends on the stop time
    double t_new = 0;    ///< its end
  };
  /// Field evaluations of one attempt (FSAL: the stages after the first and the end).
  static constexpr int kFieldsPerStep = 6;
  void BeginAdvance(double tout);
  /// The first attempt of the next step, into `a`. @throws SolverError as Step.
  void BeginStep(Attempt& a);
  /// Takes the attempt's end state, derivative and error estimate; on a rejection goes on as Step does.
  /// Where a root is to be located in the attempt, its stages are computed again (the continuous extension
  /// reads them) after restore(context) has put the problem's state back as it was before them.
  /// error_mean, if given, is ErrorNorm's mean of the squared weighted errors, computed with its arithmetic.
  IntegratorReturn FinishStep(const Attempt& a, const State& y_new, const State& f_new, const State& err,
                              double& t_reached, void (*restore)(void*), void* context,
                              const double* error_mean = nullptr);
  /// The derivative at the last returned time, and that time.
  const Scalar* derivative() const { return f_.data(); }
  double time() const { return t_; }
  /// The state at t inside the last step, from its continuous extension.
  void Interpolate(double t, Scalar* out) const;
  /// Root slots found at the last kRoot return (+1 rising, -1 falling, 0 not).
  void RootsFound(int* found) const;
  /// The state at the last returned time.
  Scalar* state() { return y_.data(); }
  SolverStats Stats() const { return stats_; }
  /// Starts a new run: zeroes the statistics and forgets the step size.
  void ResetStats() {
    stats_ = SolverStats{};
    started_ = false;
    h_ = 0;
  }

 private:
  struct Odeint;  // the Boost.Odeint stepper, kept out of this header

  void EvalField(double t, const State& x, State& dx);
  void EvalRoots(double t, const State& x, double* g);
  double InitialStep();
  // The weighted RMS norm of the error estimate; 0 below kGrowthLimitError.
  double ErrorNorm(const State& err, const State& y_old, const State& y_new) const;
  bool AnyCrossed(const double* g) const;
  void StartStep();
  void Trial(Attempt& a) const;
  // Step's judgement of an attempt: false if it is rejected (h_ is then cut); else the step is taken (or its
  // root located) and flag is Step's return.
  bool Judge(const Attempt& a, const State& y_new, const State& f_new, const State& err, bool rejected,
             IntegratorReturn& flag, double& t_reached, const double* error_mean = nullptr);
  // The norm from the mean of the squared weighted errors.
  static double NormOfMean(double mean);
  // Step's attempts from number `first` on.
  IntegratorReturn Attempts(long first, bool rejected, double& t_reached);
  void CountAdvanceStep();
  void RefillStages(const Attempt& a, const State& y_new);
  void LocateRoot(double h, const double* g_new);
  [[noreturn]] void Fail(const std::string& what) const;

  std::unique_ptr<Odeint> odeint_;
  Problem problem_;
  void* data_ = nullptr;
  int n_roots_;
  int directions_[kMaxRoots] = {};
  double rtol_ = 1e-6, atol_ = 1e-8;
  bool started_ = false;       // a run has been started (Restart called)
  bool needs_restart_ = false; // a root was returned
  double t_ = 0;               // current time (end of the last step, or the root)
  double t_stop_ = 0;
  bool has_stop_ = false;
  long advance_steps_ = 0;     // steps of the current Advance
  void (*restore_)(void*) = nullptr;  // FinishStep's: see RefillStages
  void* restore_context_ = nullptr;
  double h_ = 0;               // next trial step
  State y_{}, f_{};            // state and derivative at t_
  double g_[kMaxRoots] = {};   // root functions at t_ (the baseline signs)
  // Root functions at the end of a trial step, or just after t_ at a restart: EvalRoots fills the
  // first n_roots_ slots; zeroed once here, not on every step, so that the compiler sees them set.
  double g_trial_[kMaxRoots] = {};
  int found_[kMaxRoots] = {};
  // The last step, for the continuous extension: [t_old_, t_new_].
  double t_old_ = 0, t_new_ = 0;
  State y_old_{}, f_old_{}, y_new_{}, f_new_{};
  SolverStats stats_;
};

// Compiled in src/sim/dopri5.cpp; other problems include sim/dopri5_impl.hpp.
extern template class Dopri5Integrator<4>;
extern template class Dopri5Integrator<7>;
extern template class Dopri5Integrator<8>;

}  // namespace tra
