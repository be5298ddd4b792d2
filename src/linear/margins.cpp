#include "linear/margins.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace tra::linear {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A refined crossing where |L| exceeds this is a pole of L on the unit circle
// (or the imaginary axis), where Im L changes sign through infinity: no crossing.
constexpr double kPoleMagnitude = 1e8;

using Complex = std::complex<double>;

Complex L(const StateSpace& loop, double w) { return loop.FrequencyResponse(w)(0, 0); }

double Top(const StateSpace& loop, const FrequencyRange& r) { return loop.discrete() ? kPi / loop.Ts : r.w_max; }

// Bisection of f on [a, b] (f(a), f(b) of opposite signs) to the resolution of w.
double Bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    if (!(m > a && m < b)) break;
    const double fm = f(m);
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// Golden-section search for the maximum of f on [a, b].
double GoldenMax(const std::function<double(double)>& f, double a, double b) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  for (int i = 0; i < 200 && b - a > 1e-15 * b; ++i) {
    if (fc > fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = f(d);
    }
  }
  return 0.5 * (a + b);
}

// A phase crossover at w with L(w) = re < 0: the gain factor k = -1 / re.
void AddPhaseCrossover(Margins& m, double w, double re) {
  m.phase_crossovers.push_back(w);
  const double k = -1.0 / re;
  const double db = 20.0 * std::log10(k);
  if (k > 1.0 && (!m.upper_gain_margin_db || db < *m.upper_gain_margin_db)) {
    m.upper_gain_margin_db = db;
    m.upper_phase_crossover = w;
  } else if (k < 1.0 && (!m.lower_gain_margin_db || db > *m.lower_gain_margin_db)) {
    m.lower_gain_margin_db = db;
    m.lower_phase_crossover = w;
  }
}

void AddGainCrossover(Margins& m, const StateSpace& loop, double w) {
  m.gain_crossovers.push_back(w);
  double pm = std::arg(L(loop, w)) + kPi;  // in (0, 2 pi]
  if (pm > kPi) pm -= 2 * kPi;             // (-pi, pi]
  const double pm_deg = pm * 180.0 / kPi;
  if (!m.phase_margin_deg || pm_deg < *m.phase_margin_deg) {
    m.phase_margin_deg = pm_deg;
    m.gain_crossover = w;
  }
  const double delay = (pm < 0 ? pm + 2 * kPi : pm) / w;
  if (!m.delay_margin_s || delay < *m.delay_margin_s) {
    m.delay_margin_s = delay;
    m.delay_margin_crossover = w;
  }
}

// The crossings between two neighbouring grid points, refined.
void ScanInterval(Margins& m, const StateSpace& loop, double a, double b, Complex la, Complex lb) {
  auto log_mag = [&](double w) { return std::log(std::abs(L(loop, w))); };
  auto imag = [&](double w) { return L(loop, w).imag(); };
  if ((std::abs(la) < 1.0) != (std::abs(lb) < 1.0)) {
    const double w = Bisect(log_mag, a, b);
    if (std::abs(L(loop, w)) < kPoleMagnitude) AddGainCrossover(m, loop, w);
  }
  if ((la.imag() < 0) != (lb.imag() < 0)) {
    const double w = Bisect(imag, a, b);
    const Complex lw = L(loop, w);
    if (std::abs(lw) < kPoleMagnitude && lw.real() < 0 && std::fabs(lw.imag()) <= 1e-6 * std::abs(lw))
      AddPhaseCrossover(m, w, lw.real());
  }
}

}  // namespace

std::vector<double> FrequencyGrid(const StateSpace& loop, const FrequencyRange& range) {
  const double top = Top(loop, range);
  if (!(range.w_min > 0) || !(top > range.w_min) || range.points < 2)
    throw std::invalid_argument("FrequencyRange: need 0 < w_min < the top frequency and at least 2 points");
  std::vector<double> w(static_cast<size_t>(range.points));
  const double lo = std::log(range.w_min), hi = std::log(top);
  for (int i = 0; i < range.points; ++i) w[static_cast<size_t>(i)] = std::exp(lo + (hi - lo) * i / (range.points - 1));
  // A sampled loop's top point is the Nyquist frequency, taken apart (L is real there).
  if (loop.discrete()) w.back() = top * (1.0 - 1e-9);
  return w;
}

Margins LoopMargins(const StateSpace& loop, const FrequencyRange& range) {
  if (loop.B.cols() != 1 || loop.C.rows() != 1) throw std::invalid_argument("LoopMargins: the loop must be SISO");
  const std::vector<double> w = FrequencyGrid(loop, range);
  Margins m;
  std::vector<Complex> lw(w.size());
  for (size_t i = 0; i < w.size(); ++i) lw[i] = L(loop, w[i]);
  size_t peak = 0;
  auto sensitivity = [&](double f) { return 1.0 / std::abs(1.0 + L(loop, f)); };
  for (size_t i = 0; i < w.size(); ++i) {
    if (i > 0) ScanInterval(m, loop, w[i - 1], w[i], lw[i - 1], lw[i]);
    if (1.0 / std::abs(1.0 + lw[i]) > 1.0 / std::abs(1.0 + lw[peak])) peak = i;
  }
  const double w_peak = GoldenMax(sensitivity, w[peak > 0 ? peak - 1 : 0], w[std::min(peak + 1, w.size() - 1)]);
  m.peak_sensitivity = sensitivity(w_peak);
  m.peak_sensitivity_frequency = w_peak;
  if (loop.discrete()) {
    const double nyquist = kPi / loop.Ts;
    const double l_nyquist = loop.Transfer(Complex(-1.0, 0.0))(0, 0).real();
    if (l_nyquist < 0) AddPhaseCrossover(m, nyquist, l_nyquist);
    const double s_nyquist = 1.0 / std::fabs(1.0 + l_nyquist);
    if (s_nyquist > m.peak_sensitivity) {
      m.peak_sensitivity = s_nyquist;
      m.peak_sensitivity_frequency = nyquist;
    }
    if (m.delay_margin_s) {
      m.delay_margin_samples = *m.delay_margin_s / loop.Ts;
      m.delay_margin_fraction = *m.delay_margin_samples - std::floor(*m.delay_margin_samples);
    }
  }
  return m;
}

bool ClosedLoopStable(const StateSpace& loop, double k) {
  const Eigen::MatrixXd closed = loop.A - k * loop.B * loop.C;
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(closed, false).eigenvalues();
  for (Eigen::Index i = 0; i < eig.size(); ++i)
    if (loop.discrete() ? !(std::abs(eig(i)) < 1.0) : !(eig(i).real() < 0.0)) return false;
  return true;
}

namespace {

constexpr double kSide = 1e-6;  // relative distance from a boundary at which its two sides are tested

// The boundary between a stable gain and an unstable one, by bisection on the eigenvalues (in log k).
double BisectBoundary(const StateSpace& loop, double stable_k, double unstable_k) {
  for (int i = 0; i < 200 && std::fabs(std::log(stable_k / unstable_k)) > 1e-13; ++i) {
    const double m = std::sqrt(stable_k * unstable_k);
    (ClosedLoopStable(loop, m) ? stable_k : unstable_k) = m;
  }
  return std::sqrt(stable_k * unstable_k);
}

// The first gain away from k = 1 (in the direction of `outward`: candidates ordered away from 1) at which
// stability is lost; infinity (or 0) when none. `beyond` is the gain past the last candidate to test.
double FirstBoundary(const StateSpace& loop, const std::vector<double>& outward, double beyond) {
  double stable_k = 1.0;
  for (size_t i = 0; i <= outward.size(); ++i) {
    // Between the last stable gain and this candidate the eigenvalues must agree that nothing changed.
    const double next = i < outward.size() ? outward[i] : beyond;
    const double between = std::sqrt(stable_k * next);
    if (!ClosedLoopStable(loop, between)) return BisectBoundary(loop, stable_k, between);
    if (i == outward.size()) break;
    const double c = outward[i];
    const double past = c < 1.0 ? c * (1.0 - kSide) : c * (1.0 + kSide);
    if (!ClosedLoopStable(loop, past)) return ClosedLoopStable(loop, c) ? c : BisectBoundary(loop, between, past);
    stable_k = past;
  }
  return beyond < 1.0 ? 0.0 : std::numeric_limits<double>::infinity();
}

}  // namespace

std::optional<GainRange> StableGainRange(const StateSpace& loop, const Margins& margins) {
  if (!ClosedLoopStable(loop, 1.0)) return std::nullopt;
  std::vector<double> candidates;
  auto add = [&](Complex l) {
    if (std::isfinite(l.real()) && l.real() < 0 && std::fabs(l.imag()) <= 1e-6 * std::abs(l))
      candidates.push_back(-1.0 / l.real());
  };
  for (double w : margins.phase_crossovers) add(L(loop, w));
  add(loop.Transfer(Complex(loop.discrete() ? 1.0 : 0.0, 0.0))(0, 0));  // w = 0, where L is finite
  std::sort(candidates.begin(), candidates.end());
  std::vector<double> below, above;
  for (double c : candidates) (c < 1.0 ? below : above).push_back(c);
  std::reverse(below.begin(), below.end());
  GainRange range;
  range.lower = FirstBoundary(loop, below, below.empty() ? 1e-6 : below.back() * 1e-3);
  range.upper = FirstBoundary(loop, above, above.empty() ? 1e6 : above.back() * 1e3);
  return range;
}

}  // namespace tra::linear
