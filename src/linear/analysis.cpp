#include "linear/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "base/errors.hpp"
#include "base/format.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "io/noise_file.hpp"
#include "sim/simulator.hpp"

namespace tra::linear {
namespace {

using Eigen::MatrixXd;

// Continuous plant about phi* with the mass held at l_m (docs/model.md section 8), without
// the actuator's lag: states (dphi, domega), input u_a.
StateSpace PlantWithoutLag(const Params& p, double a) {
  StateSpace g;
  g.A = MatrixXd::Zero(2, 2);
  g.B = MatrixXd::Zero(2, 1);
  g.C = MatrixXd::Identity(2, 2);
  g.D = MatrixXd::Zero(2, 1);
  g.A(0, 1) = 1.0;
  g.A(1, 0) = a;
  g.B(1, 0) = p.plant.l * p.actuator.effectiveness;
  return g;
}

// The same behind the lag u_a' = (u - u_a) / tau when actuator.tau > 0: states (dphi, domega, u_a).
StateSpace PlantModel(const Params& p, double a) {
  const StateSpace g = PlantWithoutLag(p, a);
  return p.actuator.lagged() ? BehindLag(g, p.actuator.tau) : g;
}

// The loop's pieces joined, state (plant, controller, delay line): the open
// loop L from u_in to -u (u the applied input), and the closed loop from the
// angle noise n to u.
void Assemble(const StateSpace& plant, const StateSpace& ctrl, long delay, StateSpace& loop,
              StateSpace& noise_to_input) {
  const Eigen::Index np = plant.states(), nc = ctrl.states(), d = delay, n = np + nc + d;
  const MatrixXd& Cp = plant.C;
  MatrixXd A = MatrixXd::Zero(n, n), B = MatrixXd::Zero(n, 1), Bn = MatrixXd::Zero(n, 1);
  Eigen::RowVectorXd V = Eigen::RowVectorXd::Zero(n);  // the command v = Cc xc + Dc Cp xp (+ Dc e1 n)
  V.head(np) = ctrl.D * Cp;
  V.segment(np, nc) = ctrl.C;
  const double vn = ctrl.D(0, 0);  // v's part of the angle noise
  A.topLeftCorner(np, np) = plant.A;
  B.topRows(np) = plant.B;
  A.block(np, 0, nc, np) = ctrl.B * Cp;
  A.block(np, np, nc, nc) = ctrl.A;
  Bn.block(np, 0, nc, 1) = ctrl.B.col(0);
  Eigen::RowVectorXd U = V;  // the applied input
  double un = vn;
  if (d > 0) {
    A.row(np + nc) = V;  // w_1 <- v
    Bn(np + nc, 0) = vn;
    for (Eigen::Index i = 1; i < d; ++i) A(np + nc + i, np + nc + i - 1) = 1.0;
    U = Eigen::RowVectorXd::Zero(n);
    U(n - 1) = 1.0;
    un = 0.0;
  }
  loop = StateSpace{A, B, -U, MatrixXd::Zero(1, 1), plant.Ts};
  noise_to_input = StateSpace{A + B * U, Bn + B * un, U, MatrixXd::Constant(1, 1, un), plant.Ts};
}

// sqrt(C P C^T + D^2), P = sum_k A^k B B^T (A^T)^k, by doubling (2^60 terms).
std::optional<double> RmsGain(const StateSpace& g) {
  MatrixXd P = g.B * g.B.transpose(), Ak = g.A;
  for (int i = 0; i < 60; ++i) {
    P += Ak * P * Ak.transpose();
    Ak = Ak * Ak;
    if (Ak.cwiseAbs().maxCoeff() < 1e-300) break;
  }
  const double var = (g.C * P * g.C.transpose())(0, 0) + g.D(0, 0) * g.D(0, 0);
  if (!std::isfinite(var)) return std::nullopt;
  return std::sqrt(var);
}

std::vector<Pole> Poles(const StateSpace& closed) {
  const Eigen::VectorXcd eig = Eigen::EigenSolver<MatrixXd>(closed.A, false).eigenvalues();
  std::vector<Pole> poles;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    Pole pole;
    pole.z = eig(i);
    if (!closed.discrete()) {
      pole.s = pole.z;
    } else if (std::abs(pole.z) > 0) {
      pole.s = std::log(pole.z) / closed.Ts;
    }
    if (pole.s) {
      pole.natural_frequency = std::abs(*pole.s);
      pole.damping = pole.natural_frequency > 0 ? -pole.s->real() / pole.natural_frequency : 1.0;
    }
    poles.push_back(pole);
  }
  // Slowest first: the largest |z| (the largest Re s); conjugates together, Im >= 0 first.
  auto key = [&](const Pole& q) { return closed.discrete() ? std::abs(q.z) : q.z.real(); };
  std::stable_sort(poles.begin(), poles.end(), [&](const Pole& x, const Pole& y) {
    if (std::fabs(key(x) - key(y)) > 1e-12) return key(x) > key(y);
    return x.z.imag() > y.z.imag();
  });
  return poles;
}

}  // namespace

StateSpace ControllerModel(const Params& p) {
  const ControllerParams& c = p.controller;
  StateSpace k;
  const bool gradient = c.type == ControllerType::kAismc && c.adaptation == Adaptation::kGradient;
  const int n = gradient ? 2 : 1;
  k.A = MatrixXd::Zero(n, n);
  k.B = MatrixXd::Zero(n, 2);
  k.C = MatrixXd::Zero(1, n);
  k.D = MatrixXd::Zero(1, 2);
  k.B(0, 0) = 1.0;  // I' = e
  if (c.type == ControllerType::kPid) {
    k.C(0, 0) = -c.kI;
    k.D << -c.kP, -c.kD;
  } else {
    // u = (-k2 e - f_hat - k1 ed - (C / Gamma) s) / l, s = k1 e + ed + k2 I;
    // f_hat = s (algebraic), 0 (none) or a state with f_hat' = gamma s.
    const double q = c.C / c.Gamma + (c.adaptation == Adaptation::kAlgebraic ? 1.0 : 0.0);
    const double l = p.plant.l;
    k.C(0, 0) = -q * c.k2 / l;
    k.D << -(c.k2 + q * c.k1) / l, -(c.k1 + q) / l;
    if (gradient) {
      k.A(1, 0) = c.gamma * c.k2;
      k.B(1, 0) = c.gamma * c.k1;
      k.B(1, 1) = c.gamma;
      k.C(0, 1) = -1.0 / l;
    }
  }
  if (p.continuous()) return k;
  const double ts = p.controller.sample_time;
  k.A = MatrixXd::Identity(n, n) + ts * k.A;
  k.B *= ts;
  k.Ts = ts;
  return k;
}

OperatingPoint FindOperatingPoint(const Params& p, std::optional<double> t_op) {
  if (t_op && !(*t_op >= 0 && *t_op <= p.sim.t_end))
    throw UsageError("linearize.t_op must lie in [0, sim.t_end = " + FormatDouble(p.sim.t_end) + "], is " +
                     FormatDouble(*t_op));
  const double target = t_op ? *t_op : p.sim.t_end;
  const auto noise = AsUsage("", [&] { return ReadRunNoise(p); });
  OperatingPoint op;
  double best = -1;
  auto observe = [&](const TrajectoryRow& r) {
    const double dist = std::fabs(r.t - target);
    if (best >= 0 && dist >= best) return;
    best = dist;
    op = OperatingPoint{r.t, r.phi, r.phi_dot, r.l_m, r.u_cmd, r.s, r.mass_mode};
  };
  const SimResult result = Simulate(p, observe, noise ? &*noise : nullptr);
  if (!result.ok() && (best < 0 || op.t < target - 0.5 * p.GridStep()))
    throw SimulationFailure("the simulation for the operating point failed: " + result.message);
  return op;
}

void CheckLinearisable(const Params& p, const OperatingPoint& op) {
  const ControllerParams& c = p.controller;
  const std::string at = " at the operating point t = " + FormatDouble(op.t) + " s";
  if (p.continuous() && c.delay_samples != 0)
    throw UsageError("controller.delay_samples must be 0 with the continuous controller: no linearisation");
  if (c.type == ControllerType::kAismc && c.switching == Switching::kSign)
    throw UsageError("controller.switching=sign has no linearisation (sign(s) is not differentiable at s = 0); "
                     "use controller.switching=sat");
  if (c.type == ControllerType::kAismc && !(std::fabs(op.s) < c.Gamma))
    throw UsageError("the AISMC is outside its boundary layer" + at + ": |s| = " + Significant(std::fabs(op.s), 6) +
                     " >= controller.Gamma = " + FormatDouble(c.Gamma) + ", so sat(s) has no linearisation there");
  if (!(std::fabs(op.u_cmd) < p.actuator.u_max))
    throw UsageError("the input is limited" + at + ": |u_cmd| = " + Significant(std::fabs(op.u_cmd), 6) +
                     " >= actuator.u_max = " + FormatDouble(p.actuator.u_max) + ", so the loop has no linearisation there");
}

LinearModel BuildModel(const Params& p, const OperatingPoint& op) {
  CheckLinearisable(p, op);
  LinearModel m;
  m.op = op;
  m.a = -op.l_m * p.mass.m * p.plant.g * std::sin(op.phi) / p.mass.J_m;
  m.plant = PlantModel(p, m.a);
  m.controller = ControllerModel(p);
  if (!p.continuous())
    m.plant_sampled = p.actuator.lagged()
                          ? DiscretiseZohLagged(PlantWithoutLag(p, m.a), p.actuator.tau, p.controller.sample_time)
                          : DiscretiseZoh(m.plant, p.controller.sample_time);
  Assemble(p.continuous() ? m.plant : m.plant_sampled, m.controller, p.controller.delay_samples, m.loop,
           m.noise_to_input);
  return m;
}

LinearResult AnalyseAt(const Params& p, const OperatingPoint& op, const FrequencyRange& range) {
  LinearResult r;
  r.model = BuildModel(p, op);
  r.poles = Poles(r.model.noise_to_input);
  r.stable = std::all_of(r.poles.begin(), r.poles.end(), [&](const Pole& q) {
    return p.continuous() ? q.z.real() < 0 : std::abs(q.z) < 1.0;
  });
  r.margins = LoopMargins(r.model.loop, range);
  if (r.stable) r.stable_gain_range = StableGainRange(r.model.loop, r.margins);
  if (!p.continuous() && r.stable) r.noise_to_input_gain = RmsGain(r.model.noise_to_input);
  return r;
}

std::optional<GainRange> StableEffectiveness(const Params& p, const LinearResult& r) {
  if (!r.stable_gain_range) return std::nullopt;
  const double eta = p.actuator.effectiveness;
  return GainRange{eta * r.stable_gain_range->lower, eta * r.stable_gain_range->upper};
}

LinearResult Analyse(const Params& p, std::optional<double> t_op, const FrequencyRange& range) {
  return AnalyseAt(p, FindOperatingPoint(p, t_op), range);
}

}  // namespace tra::linear
