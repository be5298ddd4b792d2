// Baseline integrator of the benchmark: Boost.Odeint's runge_kutta_dopri5
// (Dormand-Prince 5(4), FSAL) as a controlled stepper with dense output,
// driving the shared hybrid model of tests/support/hybrid_model.hpp with the
// same exact event location as the other solvers, done on the dense output:
//
// - after every accepted step the event functions are evaluated at its end
//   (or at the grid instant inside it); if one is triggered, the crossing is
//   bisected on the step's continuous extension (4th order, no right-hand
//   side evaluations) down to the resolution of t, the transition is applied
//   at the right end of the bracket, and the stepper restarts there;
// - sampled mode: the held command changes at every sample instant, so the
//   stepper restarts at each one from the state there (the dense output's
//   value if the last step went past it), with the step size it proposed;
// - continuous mode: the stepper runs freely and the grid rows are read off
//   the dense output, like CVODE's interpolant.
//
// Tolerances: odeint's error checker, max_i |err_i| / (atol + rtol (|x_i| +
// h |x'_i|)) <= 1 (a max norm, CVODE uses a weighted RMS norm).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <boost/numeric/odeint.hpp>

#include "support/hybrid_model.hpp"

namespace tra::bench {

class Dopri5Dense {
 public:
  using State = testing::hybrid::State;
  using Model = testing::hybrid::Model;
  using EventList = testing::hybrid::EventList;
  using Stepper = boost::numeric::odeint::runge_kutta_dopri5<State>;
  using DenseStepper = boost::numeric::odeint::result_of::make_dense_output<Stepper>::type;

  /// @param first_step the first trial step (the grid step is a good one).
  Dopri5Dense(double rtol, double atol, double first_step)
      : stepper_(boost::numeric::odeint::make_dense_output(atol, rtol, Stepper())), dt_(first_step) {}

  void Integrate(Model& m, double ta, double tb) {
    auto system = [&m](const State& x, State& dxdt, double t) { dxdt = m.Derivative(t, x); };
    if (!valid_ || !m.continuous()) Restart(m, ta, tb);
    double tc = ta;
    EventList gc = m.Events(tc, m.x);
    int events_here = 0;
    while (true) {
      if (!(stepper_.current_time() > tc)) {
        stepper_.do_step(system);
        ++m.work.steps;
      }
      const double t_new = stepper_.current_time();
      const bool reaches = t_new >= tb || TooClose(t_new, tb);
      const double t_hi = reaches ? tb : t_new;
      State x_hi;
      if (t_hi == t_new) {
        x_hi = stepper_.current_state();
      } else {
        stepper_.calc_state(t_hi, x_hi);
      }
      const EventList g_hi = m.Events(t_hi, x_hi);
      if (!Model::Triggered(gc, g_hi)) {
        m.Advance(t_hi - tc);
        tc = t_hi;
        gc = g_hi;
        if (reaches) {
          m.x = x_hi;
          return;
        }
        continue;
      }
      // Bisection on the dense output: not triggered at a, triggered at b.
      double a = tc, b = t_hi;
      State xb = x_hi;
      EventList gb = g_hi;
      const double tol = 2 * std::numeric_limits<double>::epsilon() * (std::fabs(tc) + (t_hi - tc));
      while (b - a > tol) {
        const double mid = a + 0.5 * (b - a);
        if (!(mid > a && mid < b)) break;
        State xm;
        stepper_.calc_state(mid, xm);
        const EventList gm = m.Events(mid, xm);
        if (Model::Triggered(gc, gm)) {
          b = mid;
          xb = xm;
          gb = gm;
        } else {
          a = mid;
        }
      }
      m.Advance(b - tc);
      m.x = xb;
      m.Handle(b, gc, gb);
      if (++events_here > 1000)
        throw std::runtime_error("dopri5: events do not let time advance at t = " + std::to_string(b));
      tc = b;
      if (b >= tb || TooClose(b, tb)) {
        // the event ends the interval: the next one restarts from here
        valid_ = false;
        return;
      }
      Restart(m, b, tb);
      gc = m.Events(tc, m.x);
    }
  }

 private:
  static bool TooClose(double t, double t_next) {
    return t_next - t <= 1e-13 * std::fmax(1.0, std::fabs(t_next));
  }

  // (Re)starts the stepper at (t, m.x) on the current branches; the first
  // start of a run is not counted as a restart.
  void Restart(Model& m, double t, double tb) {
    if (started_) {
      dt_ = stepper_.current_time_step();
      ++m.work.restarts;
    }
    const double dt0 = m.continuous() ? dt_ : std::min(dt_, tb - t);
    stepper_.initialize(m.x, t, dt0);
    started_ = true;
    valid_ = true;
  }

  DenseStepper stepper_;
  double dt_;
  bool started_ = false;  // the stepper has been started in this run
  bool valid_ = false;    // its last step is on the current branches
};

}  // namespace tra::bench
