#include "montecarlo/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "montecarlo/random.hpp"

namespace tra::montecarlo {

int PoissonOne(double u) {
  // P(K = k) = e^-1 / k!; the CDF is summed until it passes u (k <= 20 for every double u < 1).
  double p = std::exp(-1.0), cdf = p;
  int k = 0;
  while (u > cdf && k < 40) {
    ++k;
    p /= k;
    cdf += p;
  }
  return k;
}

PoissonBootstrap::PoissonBootstrap(std::uint64_t seed, int replicates, std::size_t groups)
    : key_(Derive(seed, kTagBootstrap)), replicates_(replicates) {
  if (replicates < 2) throw std::invalid_argument("PoissonBootstrap: replicates must be >= 2");
  const auto r = static_cast<std::size_t>(replicates);
  weights_.assign(r, 0.0);
  sum_wx_.assign(groups * r, 0.0);
  sum_w_.assign(groups * r, 0.0);
}

void PoissonBootstrap::Begin(std::uint64_t run) {
  const std::uint64_t key = Derive(key_, run);
  for (std::size_t b = 0; b < weights_.size(); ++b) weights_[b] = PoissonOne(Unit(Derive(key, b)));
}

void PoissonBootstrap::Add(std::size_t group, double x) {
  const std::size_t r = weights_.size();
  double* wx = &sum_wx_[group * r];
  double* w = &sum_w_[group * r];
  for (std::size_t b = 0; b < r; ++b) {
    wx[b] += weights_[b] * x;
    w[b] += weights_[b];
  }
}

void PoissonBootstrap::Interval(std::size_t group, double level, double& lo, double& hi) const {
  const std::size_t r = weights_.size();
  std::vector<double> means;
  means.reserve(r);
  for (std::size_t b = 0; b < r; ++b)
    if (sum_w_[group * r + b] > 0) means.push_back(sum_wx_[group * r + b] / sum_w_[group * r + b]);
  if (means.empty()) {
    lo = hi = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  std::sort(means.begin(), means.end());
  auto quantile = [&](double q) {
    const double h = q * static_cast<double>(means.size() - 1);
    const auto k = static_cast<std::size_t>(std::floor(h));
    if (k + 1 >= means.size()) return means.back();
    return means[k] + (h - static_cast<double>(k)) * (means[k + 1] - means[k]);
  };
  lo = quantile(0.5 * (1.0 - level));
  hi = quantile(0.5 * (1.0 + level));
}

}  // namespace tra::montecarlo
