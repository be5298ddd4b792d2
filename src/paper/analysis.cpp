#include "paper/analysis.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "model/plant.hpp"

namespace tra::paper {
namespace {

// Roots of the monic polynomial s^n + c[n-1] s^(n-1) + ... + c[0], from the
// eigenvalues of its companion matrix, slowest (largest real part) first.
std::vector<std::complex<double>> MonicRoots(const std::vector<double>& c) {
  const int n = static_cast<int>(c.size());
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  for (int i = 0; i < n; ++i) companion(i, n - 1) = -c[i];
  const Eigen::VectorXcd ev = companion.eigenvalues();
  std::vector<std::complex<double>> roots(ev.data(), ev.data() + n);
  std::sort(roots.begin(), roots.end(), [](const auto& a, const auto& b) {
    return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
  });
  return roots;
}

}  // namespace

double MaxRollAcceleration(const Params& p) {
  return p.plant.l * p.actuator.u_max + p.mass.m * p.plant.g * p.mass.l_max / p.mass.J_m;
}

double RmseLowerBound(const Params& p) {
  const ReferenceValue r0 = EvaluateReference(p.reference, 0.0);
  return RmseLowerBound(p, DegToRad(p.sim.phi0_deg) - r0.phi_d, p.sim.phi_dot0 - r0.phi_d_dot);
}

double RmseLowerBound(const Params& p, double e0_signed, double ed0_signed) {
  const double e0 = std::fabs(e0_signed);
  const double ed0 = std::fabs(ed0_signed);
  double ref_acc = 0.0;
  if (p.reference.type == ReferenceType::kCosine)
    ref_acc = DegToRad(std::fabs(p.reference.amplitude_deg)) * p.reference.omega * p.reference.omega;
  const double a = MaxRollAcceleration(p) + ref_acc;
  const long n = p.GridIntervals();
  const double step = p.GridStep();
  double sum = 0.0;
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * step;
    const double bound = e0 - ed0 * t - 0.5 * a * t * t;
    if (bound <= 0) break;  // decreasing in t: zero from here on
    sum += bound * bound;
  }
  return std::sqrt(sum / static_cast<double>(n + 1));
}

double LargestInitialError(const Params& p, double rmse) {
  double lo = 0.0, hi = kPi;
  if (RmseLowerBound(p, hi, 0.0) <= rmse) return hi;
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {  // the bound grows with e0
    const double mid = 0.5 * (lo + hi);
    (RmseLowerBound(p, mid, 0.0) <= rmse ? lo : hi) = mid;
  }
  return lo;
}

double SlidingTransientRmse(const Params& p) {
  const ReferenceValue r0 = EvaluateReference(p.reference, 0.0);
  const double e0 = DegToRad(p.sim.phi0_deg) - r0.phi_d;
  const double ed0 = p.sim.phi_dot0 - r0.phi_d_dot;
  const std::vector<std::complex<double>> poles = SurfacePoles(p);
  const std::complex<double> p1 = poles[0], p2 = poles[1];
  const long n = p.GridIntervals();
  const double step = p.GridStep();
  double sum = 0.0;
  if (std::abs(p1 - p2) < 1e-9 * std::abs(p1)) {  // double root: e = (e0 + (ed0 - p1 e0) t) exp(p1 t)
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * step;
      const double e = ((e0 + (ed0 - p1 * e0) * t) * std::exp(p1 * t)).real();
      sum += e * e;
    }
  } else {  // e = A exp(p1 t) + B exp(p2 t), A + B = e0, p1 A + p2 B = ed0
    const std::complex<double> a = (ed0 - p2 * e0) / (p1 - p2), b = e0 - a;
    for (long k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * step;
      const double e = (a * std::exp(p1 * t) + b * std::exp(p2 * t)).real();
      sum += e * e;
    }
  }
  return std::sqrt(sum / static_cast<double>(n + 1));
}

std::vector<std::complex<double>> PidPoles(const Params& p) {
  const double l = p.plant.l;
  return MonicRoots({l * p.controller.kI, l * p.controller.kP, l * p.controller.kD});
}

std::vector<std::complex<double>> SurfacePoles(const Params& p) {
  return MonicRoots({p.controller.k2, p.controller.k1});
}

double PidStaticDeflection(const Params& p, double f) { return f / (p.plant.l * p.controller.kP); }

double NoiseGain(const Params& p) {
  const ControllerParams& c = p.controller;
  if (c.type == ControllerType::kPid) return c.kP;
  return (c.k2 + c.C * c.k1 / c.Gamma) / p.plant.l;
}

double RateGain(const Params& p) {
  const ControllerParams& c = p.controller;
  if (c.type == ControllerType::kPid) return c.kD;
  return (c.k1 + c.C / c.Gamma) / p.plant.l;
}

double NoiseTotalVariation(const Params& p) {
  const double sigma = DegToRad(p.sensor.noise_std_deg);
  const double b = 1.0 - RateGain(p) * p.plant.l * p.controller.sample_time;
  // (1 - b)^4 / (1 - b^2) written as (1 - b)^3 / (1 + b), finite at b = 1.
  const double energy = 1.0 + (2.0 - b) * (2.0 - b) + std::pow(1.0 - b, 3) / (1.0 + b);
  return static_cast<double>(p.GridIntervals()) * NoiseGain(p) * sigma * std::sqrt(energy) *
         std::sqrt(2.0 / kPi);
}

double DifferencedRateNoise(const Params& p) {
  const ControllerParams& c = p.controller;
  return std::sqrt(2.0) * DegToRad(p.sensor.noise_std_deg) * RateGain(p) / c.sample_time;
}

double AdaptationTimeConstant(const Params& p) {
  return p.controller.C / (p.controller.gamma * p.controller.Gamma);
}

double AlgebraicEstimateFraction(const Params& p) { return 1.0 / (1.0 + p.controller.C / p.controller.Gamma); }

double BreakAwayAngle(const Params& p) { return std::atan(p.mass.mu_s); }

std::vector<double> QuasiSteadyEstimate(const Params& p, const std::vector<TrajectoryRow>& rows) {
  const ControllerParams& c = p.controller;
  std::vector<double> out(rows.size(), 0.0);
  if (rows.empty() || c.adaptation == Adaptation::kNone) return out;
  if (c.adaptation == Adaptation::kAlgebraic) {
    for (size_t k = 0; k < rows.size(); ++k) out[k] = rows[k].f_r * AlgebraicEstimateFraction(p);
    return out;
  }
  const double rate = p.GridStep() / AdaptationTimeConstant(p);
  out[0] = c.f_hat_init;
  for (size_t k = 1; k < rows.size(); ++k) out[k] = out[k - 1] + rate * (rows[k - 1].f_r - out[k - 1]);
  return out;
}

}  // namespace tra::paper
