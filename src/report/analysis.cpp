#include "report/analysis.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "model/plant.hpp"

namespace tra::report {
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
  const double e0 = std::fabs(DegToRad(p.sim.phi0_deg) - r0.phi_d);
  const double ed0 = std::fabs(p.sim.phi_dot0 - r0.phi_d_dot);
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

double NoiseTotalVariation(const Params& p) {
  const double sigma = DegToRad(p.sensor.noise_std_deg);
  return static_cast<double>(p.GridIntervals()) * NoiseGain(p) * sigma * 2.0 / std::sqrt(kPi);
}

double AdaptationTimeConstant(const Params& p) {
  return p.controller.C / (p.controller.gamma * p.controller.Gamma);
}

double AlgebraicEstimateFraction(const Params& p) { return 1.0 / (1.0 + p.controller.C / p.controller.Gamma); }

double BreakAwayAngle(const Params& p) { return std::atan(p.mass.mu_s); }

}  // namespace tra::report
