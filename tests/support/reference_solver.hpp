// An independent reference solution of the model of docs/model.md, written
// from that page alone (it shares only the data types of src/model and
// src/sim with the simulator), to check the CVODE simulator against.
//
// Method: a fixed-step explicit Runge-Kutta scheme of order 8 (the 8th-order
// solution of Dormand-Prince 8(5,3), 12 stages, "DOP853") with `substeps`
// equal steps per grid interval, and exact event location. (The model and
// the event machinery are in hybrid_model.hpp, shared with the benchmark's
// baselines, which build their integrators on it directly, e.g. the
// fixed-step RK4 as hybrid::FixedStepRk<Rk4Tableau>: tests/bench/methods.cpp.)
// Every discontinuity of the right-hand side is an event: the mass
// transitions of docs/model.md section 1 and, with the continuous controller, the
// kinks of the actuator clamp (|u_cmd| = u_max) and of the boundary layer
// (|s| = Gamma).
// Between events the right-hand side is evaluated with the current branch
// locked (the clamp, the boundary layer and the mass mode do not change
// inside a step), so every step integrates a smooth field and the scheme
// keeps its order. An event function g is "triggered" in a step when
// g <= 0 at the step start and g > 0 at its end; its time is found by
// bisection on the length of the step (each trial re-integrates the step
// from its start with the shortened length) down to the resolution of t,
// the transition is applied at the right end of the final bracket (where g
// is already > 0, so the function of the new mode that undoes the
// transition starts strictly negative), and the step goes on from there.
#pragma once

#include <vector>

#include "model/events.hpp"
#include "model/noise.hpp"
#include "model/params.hpp"
#include "support/hybrid_model.hpp"

namespace tra::testing {

/// Order of the Runge-Kutta scheme ReferenceSimulate uses.
inline constexpr int kReferenceOrder = 8;

struct ReferenceOptions {
  /// Runge-Kutta steps per sample interval (sampled controller) or per
  /// output interval (continuous controller). At least 1.
  int substeps = 20;
};

struct ReferenceSolution {
  /// One row per grid instant k = 0..N (N = llround(t_end / step), t_k = k * step),
  /// step = Ts (sampled) or sim.output_dt (continuous).
  std::vector<tra::TrajectoryRow> rows;
  /// Mass events in time order (several may share one time, e.g. stop+ then
  /// break- when the mass hits a stop while pushed back inward).
  std::vector<tra::MassEvent> events;
  /// integral of u_a^2 over [0, t_N] (sampled: sum_{k<N} u_k^2 Ts; with a lagged
  /// actuator, docs/model.md 7, the integral of the lagged u_a).
  double effort = 0;
  /// Time in [0, t_N] with |u_cmd| >= u_max (sampled: Ts * #{k < N : |u_cmd_k| >= u_max}).
  double saturated_time = 0;
};

/// Simulates `p` (docs/model.md) with the sensor noise `noise` (sample k used at
/// sample k; missing samples are zero; ignored with the continuous controller).
/// Params::Validate is not called: the caller passes a valid set.
/// @throws std::invalid_argument for a continuous controller with sign
///         switching (ill-posed, docs/model.md 3), substeps < 1, Coulomb friction
///         with mu_k > mu_s, or a non-positive grid step.
/// @throws std::runtime_error if the events do not let time advance (Zeno).
ReferenceSolution ReferenceSimulate(const tra::Params& p,
                                    const std::vector<tra::NoiseSample>& noise,
                                    const ReferenceOptions& opt = {});

}  // namespace tra::testing
