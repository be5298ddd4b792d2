#include "montecarlo/sobol.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "montecarlo/random.hpp"

namespace tra::montecarlo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// S_i and ST_i of the rows `rows` (indices into the complete rows).
void Estimate(const std::vector<double>& a, const std::vector<double>& b, const std::vector<std::vector<double>>& ab,
              const std::vector<std::size_t>& rows, std::vector<double>& first, std::vector<double>& first_jansen,
              std::vector<double>& total, double* variance_out = nullptr) {
  const std::size_t k = ab.size();
  const double n = static_cast<double>(rows.size());
  double mean = 0;
  for (std::size_t r : rows) mean += a[r] + b[r];
  mean /= 2 * n;
  double v = 0;
  for (std::size_t r : rows) v += (a[r] - mean) * (a[r] - mean) + (b[r] - mean) * (b[r] - mean);
  v /= 2 * n - 1;
  if (variance_out) *variance_out = v;
  first.assign(k, kNaN);
  first_jansen.assign(k, kNaN);
  total.assign(k, kNaN);
  if (!(v > 0)) return;
  for (std::size_t i = 0; i < k; ++i) {
    double s1 = 0, sj = 0, st = 0;
    for (std::size_t r : rows) {
      s1 += b[r] * (ab[i][r] - a[r]);
      sj += (b[r] - ab[i][r]) * (b[r] - ab[i][r]);
      st += (a[r] - ab[i][r]) * (a[r] - ab[i][r]);
    }
    first[i] = s1 / n / v;
    first_jansen[i] = 1 - sj / (2 * n) / v;
    total[i] = st / (2 * n) / v;
  }
}

double Percentile(std::vector<double> values, double q) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double x) { return std::isnan(x); }), values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double h = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= values.size()) return values.back();
  return values[lo] + (h - static_cast<double>(lo)) * (values[lo + 1] - values[lo]);
}

}  // namespace

void SaltelliPoint(const double* base, std::size_t k, std::size_t slot, double* u) {
  const double* a = base;
  const double* b = base + k;
  for (std::size_t j = 0; j < k; ++j) u[j] = slot == 1 ? b[j] : a[j];
  if (slot >= 2) u[slot - 2] = b[slot - 2];
}

SobolIndices EstimateSobol(const std::vector<double>& f_a, const std::vector<double>& f_b,
                           const std::vector<std::vector<double>>& f_ab, int replicates, std::uint64_t seed,
                           double level) {
  const std::size_t k = f_ab.size(), n_all = f_a.size();
  if (f_b.size() != n_all) throw std::invalid_argument("EstimateSobol: f(A) and f(B) differ in size");
  for (const auto& v : f_ab)
    if (v.size() != n_all) throw std::invalid_argument("EstimateSobol: f(A_B^i) differs in size from f(A)");
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < n_all; ++r) {
    bool complete = !std::isnan(f_a[r]) && !std::isnan(f_b[r]);
    for (const auto& v : f_ab) complete = complete && !std::isnan(v[r]);
    if (complete) rows.push_back(r);
  }
  SobolIndices out;
  out.n = rows.size();
  const std::vector<double> none(k, kNaN);
  out.first = out.total = out.first_lo = out.first_hi = out.total_lo = out.total_hi = none;
  out.first_jansen = out.first_jansen_lo = out.first_jansen_hi = none;
  if (rows.size() < 2) return out;
  Estimate(f_a, f_b, f_ab, rows, out.first, out.first_jansen, out.total, &out.variance);
  if (replicates <= 0) return out;
  std::vector<std::vector<double>> s1(k), sj(k), st(k);
  std::vector<std::size_t> resample(rows.size());
  std::vector<double> first, first_jansen, total;
  const std::uint64_t key = Derive(seed, kTagSobolBootstrap);
  for (int b = 0; b < replicates; ++b) {
    const std::uint64_t rkey = Derive(key, static_cast<std::uint64_t>(b));
    for (std::size_t t = 0; t < rows.size(); ++t) {
      const auto pick = static_cast<std::size_t>(Unit(Derive(rkey, t)) * static_cast<double>(rows.size()));
      resample[t] = rows[std::min(pick, rows.size() - 1)];
    }
    Estimate(f_a, f_b, f_ab, resample, first, first_jansen, total);
    for (std::size_t i = 0; i < k; ++i) {
      s1[i].push_back(first[i]);
      sj[i].push_back(first_jansen[i]);
      st[i].push_back(total[i]);
    }
  }
  for (std::size_t i = 0; i < k; ++i) {
    out.first_lo[i] = Percentile(s1[i], 0.5 * (1 - level));
    out.first_hi[i] = Percentile(s1[i], 0.5 * (1 + level));
    out.first_jansen_lo[i] = Percentile(sj[i], 0.5 * (1 - level));
    out.first_jansen_hi[i] = Percentile(sj[i], 0.5 * (1 + level));
    out.total_lo[i] = Percentile(st[i], 0.5 * (1 - level));
    out.total_hi[i] = Percentile(st[i], 0.5 * (1 + level));
  }
  return out;
}

std::vector<RankRange> RankRanges(const std::vector<double>& lo, const std::vector<double>& hi) {
  const std::size_t k = lo.size();
  auto finite = [&](std::size_t i) { return std::isfinite(lo[i]) && std::isfinite(hi[i]); };
  int count = 0;
  for (std::size_t i = 0; i < k; ++i) count += finite(i) ? 1 : 0;
  std::vector<RankRange> ranks(k);
  for (std::size_t i = 0; i < k; ++i) {
    if (!finite(i)) continue;
    int above = 0, below = 0;
    for (std::size_t j = 0; j < k; ++j) {
      if (j == i || !finite(j)) continue;
      above += lo[j] > hi[i] ? 1 : 0;
      below += hi[j] < lo[i] ? 1 : 0;
    }
    ranks[i] = {1 + above, count - below};
  }
  return ranks;
}

double SeparatingSamples(double upper, double upper_lo, double lower, double lower_hi, double n) {
  const double gap = upper - lower, width = (upper - upper_lo) + (lower_hi - lower);
  if (!std::isfinite(gap) || !std::isfinite(width) || !(gap > 0)) return std::numeric_limits<double>::infinity();
  if (upper_lo > lower_hi) return std::min(n, n * (width / gap) * (width / gap));
  return n * (width / gap) * (width / gap);
}

}  // namespace tra::montecarlo
