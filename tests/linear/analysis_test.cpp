// The linear analysis (src/linear/analysis.cpp) against the nonlinear
// simulator, about operating points where the loop is at rest:
//   (a) the small-signal response decays and oscillates at the rate and the
//       frequency of the dominant closed-loop poles (within 2 %);
//   (b) raising actuator.effectiveness turns the simulated loop unstable
//       between 0.98 and 1.02 times the predicted upper gain margin;
//   (c) the smallest controller.delay_samples that destabilises the simulated
//       loop is the first integer at or above the predicted delay margin;
//   (d) lowering actuator.effectiveness turns a conditionally stable loop
//       unstable between 0.9 and 1.1 times the lower end of its stable range;
// and the controller's linear form against the control law itself.
#include "linear/analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <vector>

#include "base/errors.hpp"
#include "control/controller.hpp"
#include "model/options.hpp"
#include "model/plant.hpp"
#include "sim/simulator.hpp"

namespace tra::linear {
namespace {

Params With(const std::vector<std::pair<std::string, std::string>>& options) {
  Params p;
  for (const auto& [k, v] : options) SetOption(p, k, v);
  return p;
}

// A study that starts at rest at phi0 with the mass stuck at l_init, the
// AISMC's estimate at the disturbance there (f_hat = f_r / eta), no noise,
// and a small reference step of `step_deg`.
Params AtRest(Params p, double phi0_deg, double l_init, double step_deg) {
  p.sim.phi0_deg = phi0_deg;
  p.mass.l_init = l_init;
  p.reference.value_deg = phi0_deg + step_deg;
  p.sensor.noise_std_deg = 0;
  p.controller.f_hat_init = Disturbance(p, DegToRad(phi0_deg), l_init) / p.actuator.effectiveness;
  return p;
}

std::vector<TrajectoryRow> Rows(const Params& p) {
  std::vector<TrajectoryRow> rows;
  const SimResult r = Simulate(p, [&](const TrajectoryRow& row) { rows.push_back(row); });
  EXPECT_TRUE(r.ok()) << r.message;
  return rows;
}

// Largest |rate| over [t0, t1): the oscillation's envelope (the slow modes
// hardly show in the rate).
double MaxRate(const std::vector<TrajectoryRow>& rows, double t0, double t1) {
  double m = 0;
  for (const auto& r : rows)
    if (r.t >= t0 && r.t < t1) m = std::fmax(m, std::fabs(r.phi_dot));
  return m;
}

// The oscillation at the Nyquist frequency: |u_k - (u_{k-1} + u_{k+1}) / 2|, largest over [t0, t1).
double MaxAlternating(const std::vector<TrajectoryRow>& rows, double t0, double t1) {
  double m = 0;
  for (size_t k = 1; k + 1 < rows.size(); ++k)
    if (rows[k].t >= t0 && rows[k].t < t1)
      m = std::fmax(m, std::fabs(rows[k].u - 0.5 * (rows[k - 1].u + rows[k + 1].u)));
  return m;
}

TEST(LinearVsSimulator, SmallSignalResponseHasTheDominantPoles) {
  // Gains with a lightly damped dominant pair (e'' + k1 e' + k2 e = s', and a
  // fast sliding dynamics s'' + (C / Gamma) s' + gamma s = a ed).
  const Params p = AtRest(With({{"controller.k1", "2"}, {"controller.k2", "40"}, {"controller.gamma", "400"},
                                {"sim.t_end", "6"}}),
                          -2.0, -0.1, 0.05);
  const LinearResult lin = Analyse(p, 0.0);
  ASSERT_TRUE(lin.stable);
  const Pole& dominant = lin.poles.front();
  ASSERT_TRUE(dominant.s);
  const double sigma = -dominant.s->real(), wd = std::fabs(dominant.s->imag());
  ASSERT_GT(wd, 1.0) << "the dominant pole must oscillate";
  ASSERT_GT(-lin.poles[2].s->real(), 3 * sigma) << "the next pole must be well separated";

  const std::vector<TrajectoryRow> rows = Rows(p);
  const double target = DegToRad(p.reference.value_deg);
  // Zero crossings of the deviation (linear interpolation) and the extrema between them, after 1.5 s.
  std::vector<double> crossings, peaks, peak_times;
  double peak = 0, peak_t = 0;
  for (size_t k = 1; k < rows.size(); ++k) {
    const double x0 = rows[k - 1].phi - target, x1 = rows[k].phi - target;
    if (rows[k].t < 1.5) continue;
    if (std::fabs(x1) > peak) {
      peak = std::fabs(x1);
      peak_t = rows[k].t;
    }
    if ((x0 < 0) != (x1 < 0)) {
      crossings.push_back(rows[k - 1].t + (rows[k].t - rows[k - 1].t) * x0 / (x0 - x1));
      if (crossings.size() > 1) {
        peaks.push_back(peak);
        peak_times.push_back(peak_t);
      }
      peak = 0;
    }
  }
  ASSERT_GE(crossings.size(), 5u);
  const double half_period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  EXPECT_NEAR(3.14159265358979 / half_period, wd, 0.02 * wd);
  const double rate = std::log(peaks.front() / peaks.back()) / (peak_times.back() - peak_times.front());
  EXPECT_NEAR(rate, sigma, 0.02 * sigma);
}

TEST(LinearVsSimulator, EffectivenessBeyondTheUpperGainMarginDestabilises) {
  // The paper's AISMC at the Case 1 operating point: phi* = -5 deg, mass at the -l_max stop.
  const Params base = AtRest(With({{"sim.t_end", "2"}}), -5.0, -0.5, 0.05);
  const LinearResult lin = Analyse(base, 0.0);
  ASSERT_TRUE(lin.stable);
  ASSERT_TRUE(lin.margins.upper_gain_margin_db);
  const double k = std::pow(10.0, *lin.margins.upper_gain_margin_db / 20.0);
  for (double factor : {0.98, 1.02}) {
    Params p = base;
    p.actuator.effectiveness = factor * k;
    p = AtRest(p, -5.0, -0.5, 0.05);
    const std::vector<TrajectoryRow> rows = Rows(p);
    // The oscillation at the Nyquist frequency after the step, against the same at the end (where an
    // unstable loop has grown into the actuator limit, and a stable one has decayed).
    const double early = MaxAlternating(rows, 0.02, 0.04), late = MaxAlternating(rows, 1.9, 2.0);
    std::cout << "eta = " << p.actuator.effectiveness << ": alternating part of u " << early << " -> " << late << "\n";
    if (factor < 1) {
      EXPECT_LT(late, 0.1 * early) << "eta = " << p.actuator.effectiveness << " should be stable";
    } else {
      EXPECT_GT(late, 10 * early) << "eta = " << p.actuator.effectiveness << " should be unstable";
    }
  }
}

TEST(LinearStableRange, IsTheIntervalOfStableGainsAScanOfTheEigenvaluesFinds) {
  // The paper's PID and AISMC at the end of Case 1: the range from the Nyquist candidates against a plain
  // scan of the closed-loop eigenvalues over 4000 log-spaced gains, and its ends against the gain margins.
  for (const char* type : {"pid", "aismc"}) {
    const Params p = With({{"controller.type", type}});
    const LinearResult r = Analyse(p);
    ASSERT_TRUE(r.stable_gain_range) << type;
    double lo = 0, hi = std::numeric_limits<double>::infinity();
    const int n = 4000;
    for (int i = 0; i <= n; ++i) {
      const double k = std::pow(10.0, -4.0 + 8.0 * i / n);
      if (ClosedLoopStable(r.model.loop, k)) continue;
      if (k < 1) lo = k;
      if (k > 1 && std::isinf(hi)) hi = k;
    }
    const double step = std::pow(10.0, 8.0 / n);  // the scan's resolution, a factor 1.0046
    EXPECT_GE(r.stable_gain_range->lower, lo) << type;
    EXPECT_LE(r.stable_gain_range->lower, lo * step) << type;
    EXPECT_LE(r.stable_gain_range->upper, hi) << type;
    EXPECT_GE(r.stable_gain_range->upper, hi / step) << type;
    ASSERT_TRUE(r.margins.upper_gain_margin_db) << type;
    EXPECT_NEAR(20 * std::log10(r.stable_gain_range->upper), *r.margins.upper_gain_margin_db, 1e-6) << type;
    if (r.margins.lower_gain_margin_db) {
      EXPECT_NEAR(20 * std::log10(r.stable_gain_range->lower), *r.margins.lower_gain_margin_db, 1e-6) << type;
    } else {
      EXPECT_EQ(r.stable_gain_range->lower, 0) << type;
      EXPECT_EQ(lo, 0) << type;
    }
    const auto eta = StableEffectiveness(With({{"controller.type", type}, {"actuator.effectiveness", "0.5"}}), r);
    EXPECT_DOUBLE_EQ(eta->lower, 0.5 * r.stable_gain_range->lower);
  }
}

TEST(LinearLag, AVanishingLagGivesTheLoopWithoutOne) {
  // The margins are continuous in actuator.tau down to 0: a lag far below the sample time changes the loop
  // by O(tau / Ts), down to lags whose e^(-Ts / tau) underflows.
  const LinearResult none = Analyse(With({}));
  ASSERT_TRUE(none.margins.upper_gain_margin_db && none.margins.lower_gain_margin_db && none.noise_to_input_gain);
  for (const char* tau : {"1e-9", "1e-12", "1e-15", "1e-17", "1e-20", "1e-30", "1e-300"}) {
    const LinearResult r = Analyse(With({{"actuator.tau", tau}}));
    ASSERT_TRUE(r.stable) << tau;
    ASSERT_TRUE(r.margins.upper_gain_margin_db && r.margins.lower_gain_margin_db && r.margins.phase_margin_deg)
        << tau;
    EXPECT_NEAR(*r.margins.upper_gain_margin_db, *none.margins.upper_gain_margin_db, 1e-4) << tau;
    EXPECT_NEAR(*r.margins.lower_gain_margin_db, *none.margins.lower_gain_margin_db, 1e-4) << tau;
    EXPECT_NEAR(*r.margins.phase_margin_deg, *none.margins.phase_margin_deg, 1e-4) << tau;
    ASSERT_TRUE(r.noise_to_input_gain) << tau;
    EXPECT_NEAR(*r.noise_to_input_gain / *none.noise_to_input_gain, 1, 1e-6) << tau;
  }
}

TEST(LinearVsSimulator, EffectivenessBelowTheStableRangeDestabilises) {
  // The paper's AISMC at rest at -2 deg with the mass stuck at the centre (f_r = 0, so no input is needed to
  // hold it, whatever the actuator's effectiveness) is conditionally stable: a weaker actuator makes it
  // unstable at the low-frequency crossover. The simulated small-signal oscillation grows just below the
  // predicted lower end and decays just above it.
  const Params base = AtRest(With({{"sim.t_end", "40"}}), -2.0, 0.0, 0.05);
  const LinearResult lin = Analyse(base, 0.0);
  ASSERT_TRUE(lin.stable_gain_range);
  const double k = lin.stable_gain_range->lower;
  ASSERT_GT(k, 0);
  for (double factor : {0.9, 1.1}) {
    Params p = base;
    p.actuator.effectiveness = factor * k;
    p = AtRest(p, -2.0, 0.0, 0.05);
    const std::vector<TrajectoryRow> rows = Rows(p);
    const double early = MaxRate(rows, 5, 10), late = MaxRate(rows, 35, 40);
    std::cout << "eta = " << p.actuator.effectiveness << ": rate envelope " << early << " -> " << late << "\n";
    if (factor < 1) {
      EXPECT_GT(late, 2 * early) << "eta = " << p.actuator.effectiveness << " should be unstable";
    } else {
      EXPECT_LT(late, 0.5 * early) << "eta = " << p.actuator.effectiveness << " should be stable";
    }
  }
}

TEST(LinearVsSimulator, SmallestDestabilisingDelayIsTheDelayMarginRoundedUp) {
  // The paper's PID with the mass stuck at the centre (f_r = 0, at rest at once).
  const Params base = AtRest(With({{"controller.type", "pid"}, {"sim.t_end", "6"}}), -2.0, 0.0, 0.5);
  const LinearResult lin = Analyse(base, 0.0);
  ASSERT_TRUE(lin.stable);
  ASSERT_TRUE(lin.margins.delay_margin_samples);
  const long d = static_cast<long>(std::ceil(*lin.margins.delay_margin_samples));
  for (long delay : {d - 1, d}) {
    Params p = base;
    p.controller.delay_samples = delay;
    const std::vector<TrajectoryRow> rows = Rows(p);
    // The rate's envelope over the step response against the same at the end: a stable loop has decayed,
    // an unstable one has grown (into the actuator limit).
    const double early = MaxRate(rows, 0.0, 1.0), late = MaxRate(rows, 5.0, 6.0);
    std::cout << "d = " << delay << ": max |rate| " << early << " -> " << late << "\n";
    if (delay < d) {
      EXPECT_LT(late, 0.1 * early) << "d = " << delay << " should be stable (margin " << *lin.margins.delay_margin_samples << ")";
    } else {
      EXPECT_GT(late, 0.5 * early) << "d = " << delay << " should be unstable (margin " << *lin.margins.delay_margin_samples << ")";
    }
  }
  // The analysis of the delayed loop agrees: stable at d - 1, not at d.
  Params p = base;
  const FrequencyRange coarse{1e-3, 1e5, 2000};  // only the poles are used here
  p.controller.delay_samples = d - 1;
  EXPECT_TRUE(Analyse(p, 0.0, coarse).stable);
  p.controller.delay_samples = d;
  EXPECT_FALSE(Analyse(p, 0.0, coarse).stable);
}

TEST(LinearController, IsTheControlLawInsideTheBoundaryLayer) {
  // The sampled law driven by a small measurement sequence about a reference,
  // against the linear model's x_{k+1} = A x + B y, v = C x + D y.
  for (const char* type : {"pid", "aismc"}) {
    for (const char* adaptation : {"gradient", "algebraic", "none"}) {
      Params p = With({{"controller.type", type}, {"controller.adaptation", adaptation}});
      SampledController law(p);
      const StateSpace k = ControllerModel(p);
      const ReferenceValue ref{0.1, 0.0, 0.0};
      Eigen::VectorXd x = Eigen::VectorXd::Zero(k.states());
      for (int i = 0; i < 50; ++i) {
        // Zero error at k = 0, so that the AISMC's offset ed_0 + k1 e_0 of s is 0.
        const Eigen::Vector2d y = i == 0 ? Eigen::Vector2d(0, 0) : Eigen::Vector2d(1e-3 * std::sin(0.3 * i), 1e-3 * std::cos(0.7 * i));
        const Command c = law.Step(ref.phi_d + y(0), y(1), ref);
        EXPECT_NEAR(c.u_cmd, (k.C * x + k.D * y)(0), 1e-10) << type << " " << adaptation << " k = " << i;
        x = k.A * x + k.B * y;
      }
    }
  }
}

TEST(LinearPlant, IsTheDerivativeOfTheNonlinearPlant) {
  // a = d f_r / d phi at phi*, by a central difference of the plant's own f_r; the input's gain l eta.
  Params p = With({{"actuator.effectiveness", "0.7"}});
  for (double phi_deg : {-30.0, -5.0, 12.0}) {
    for (double l_m : {-0.5, 0.2}) {
      OperatingPoint op;
      op.phi = DegToRad(phi_deg);
      op.l_m = l_m;
      const LinearModel m = BuildModel(p, op);
      const double h = 1e-6;
      const double diff = (Disturbance(p, op.phi + h, l_m) - Disturbance(p, op.phi - h, l_m)) / (2 * h);
      EXPECT_NEAR(m.a, diff, 1e-8 * std::fmax(1.0, std::fabs(diff))) << phi_deg << " " << l_m;
      EXPECT_EQ(m.plant.A(1, 0), m.a);
      EXPECT_DOUBLE_EQ(m.plant.B(1, 0), p.plant.l * 0.7);
    }
  }
}

TEST(Linearisable, RefusesWhatHasNoLinearisation) {
  OperatingPoint op;
  op.u_cmd = 1.0;
  EXPECT_THROW(CheckLinearisable(With({{"controller.switching", "sign"}}), op), UsageError);
  op.s = 0.6;
  EXPECT_THROW(CheckLinearisable(Params{}, op), UsageError);
  EXPECT_NO_THROW(CheckLinearisable(With({{"controller.type", "pid"}}), op));  // s means nothing to the PID
  op.s = 0.1;
  EXPECT_NO_THROW(CheckLinearisable(Params{}, op));
  op.u_cmd = 30.0;
  EXPECT_THROW(CheckLinearisable(Params{}, op), UsageError);
}

}  // namespace
}  // namespace tra::linear
