#include "montecarlo/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <boost/math/distributions/students_t.hpp>

namespace tra::montecarlo {

void Moments::Add(double x, std::uint64_t run) {
  ++n_;
  if (n_ == 1) {
    mean_ = x;
    m2_ = 0;
    min_ = max_ = x;
    argmin_ = argmax_ = run;
    return;
  }
  const double delta = x - mean_;
  mean_ += delta / static_cast<double>(n_);
  m2_ += delta * (x - mean_);
  if (x < min_) {
    min_ = x;
    argmin_ = run;
  }
  if (x > max_) {
    max_ = x;
    argmax_ = run;
  }
}

double Moments::stddev() const {
  const double v = variance();
  return std::isnan(v) ? kNaN : std::sqrt(v);
}

double StudentQuantile(double p, double dof) {
  boost::math::students_t dist(dof);
  return boost::math::quantile(dist, p);
}

void Moments::MeanInterval(double level, double& lo, double& hi) const {
  if (n_ < 2) {
    lo = hi = kNaN;
    return;
  }
  const double t = StudentQuantile(0.5 * (1.0 + level), static_cast<double>(n_ - 1));
  const double half = t * stddev() / std::sqrt(static_cast<double>(n_));
  lo = mean_ - half;
  hi = mean_ + half;
}

void WilsonInterval(std::uint64_t k, std::uint64_t n, double z, double& lo, double& hi) {
  if (n == 0) {
    lo = hi = kNaN;
    return;
  }
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denominator = 1.0 + z2 / nn;
  const double center = (p + z2 / (2 * nn)) / denominator;
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denominator;
  lo = std::fmax(0.0, center - half);
  hi = std::fmin(1.0, center + half);
  if (k == 0) lo = 0.0;
  if (k == n) hi = 1.0;
}

QuantileSketch::QuantileSketch(double alpha) {
  if (!(alpha > 0 && alpha < 1)) throw std::invalid_argument("QuantileSketch: alpha must be in (0, 1)");
  gamma_ = (1 + alpha) / (1 - alpha);
  log_gamma_ = std::log(gamma_);
}

void QuantileSketch::Bin::Add(double x) {
  if (count == 0) {
    lo = hi = x;
  } else {
    lo = std::fmin(lo, x);
    hi = std::fmax(hi, x);
  }
  ++count;
}

long QuantileSketch::Key(double magnitude) const {
  return static_cast<long>(std::ceil(std::log(magnitude) / log_gamma_));
}

double QuantileSketch::Value(long key) const { return 2.0 * std::pow(gamma_, static_cast<double>(key)) / (gamma_ + 1.0); }

std::pair<int, long> QuantileSketch::BinOf(double x) const {
  const double a = std::fabs(x);
  if (a < kMinMagnitude) return {0, 0};
  // Negative values: a larger key is a smaller value, so order by -key.
  return x > 0 ? std::pair<int, long>{1, Key(a)} : std::pair<int, long>{-1, -Key(a)};
}

void QuantileSketch::Add(double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("QuantileSketch::Add: value is not finite");
  ++n_;
  const double a = std::fabs(x);
  if (a < kMinMagnitude) {
    zero_.Add(x);
  } else if (x > 0) {
    positive_[Key(a)].Add(x);
  } else {
    negative_[Key(a)].Add(x);
  }
}

std::vector<QuantileSketch::BinSummary> QuantileSketch::Bins() const {
  std::vector<BinSummary> bins;
  for (auto it = negative_.rbegin(); it != negative_.rend(); ++it)
    bins.push_back({it->second.lo, it->second.hi, it->second.count});
  if (zero_.count) bins.push_back({zero_.lo, zero_.hi, zero_.count});
  for (const auto& [key, bin] : positive_) bins.push_back({bin.lo, bin.hi, bin.count});
  return bins;
}

double QuantileSketch::Quantile(double q) const {
  if (n_ == 0) return kNaN;
  if (!(q >= 0 && q <= 1)) throw std::invalid_argument("QuantileSketch::Quantile: q must be in [0, 1]");
  const auto rank = static_cast<std::uint64_t>(std::floor(q * static_cast<double>(n_ - 1)));
  auto clamp = [](double v, const Bin& b) { return std::fmin(b.hi, std::fmax(b.lo, v)); };
  std::uint64_t seen = 0;
  for (auto it = negative_.rbegin(); it != negative_.rend(); ++it) {
    seen += it->second.count;
    if (seen > rank) return clamp(-Value(it->first), it->second);
  }
  seen += zero_.count;
  if (seen > rank) return clamp(0.0, zero_);
  for (const auto& [key, bin] : positive_) {
    seen += bin.count;
    if (seen > rank) return clamp(Value(key), bin);
  }
  return positive_.rbegin()->second.hi;
}

double QuantileSketch::MidRank(double x) const {
  const std::pair<int, long> target = BinOf(x);
  std::uint64_t below = 0, in_bin = 0;
  for (auto it = negative_.rbegin(); it != negative_.rend(); ++it) {
    const std::pair<int, long> b{-1, -it->first};
    if (b < target) below += it->second.count;
    if (b == target) in_bin = it->second.count;
  }
  if (target.first > 0) below += zero_.count;
  if (target.first == 0) in_bin = zero_.count;
  for (const auto& [key, bin] : positive_) {
    const std::pair<int, long> b{1, key};
    if (b < target) below += bin.count;
    if (b == target) in_bin = bin.count;
  }
  return static_cast<double>(below) + 0.5 * (static_cast<double>(in_bin) + 1.0);
}

namespace {
long long Bits(double v) {
  long long b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
double FromBits(long long b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}
}  // namespace

std::vector<long long> QuantileSketch::Export() const {
  std::vector<long long> s{static_cast<long long>(n_)};
  auto put = [&](long key, const Bin& bin) {
    s.push_back(key);
    s.push_back(static_cast<long long>(bin.count));
    s.push_back(Bits(bin.lo));
    s.push_back(Bits(bin.hi));
  };
  s.push_back(static_cast<long long>(negative_.size()));
  for (const auto& [key, bin] : negative_) put(key, bin);
  s.push_back(zero_.count ? 1 : 0);
  if (zero_.count) put(0, zero_);
  s.push_back(static_cast<long long>(positive_.size()));
  for (const auto& [key, bin] : positive_) put(key, bin);
  return s;
}

void QuantileSketch::Merge(const QuantileSketch& other) {
  if (other.gamma_ != gamma_) throw std::invalid_argument("QuantileSketch::Merge: sketches of different accuracy");
  auto add = [](Bin& to, const Bin& from) {
    if (from.count == 0) return;
    if (to.count == 0) {
      to = from;
      return;
    }
    to.lo = std::fmin(to.lo, from.lo);
    to.hi = std::fmax(to.hi, from.hi);
    to.count += from.count;
  };
  for (const auto& [key, bin] : other.negative_) add(negative_[key], bin);
  add(zero_, other.zero_);
  for (const auto& [key, bin] : other.positive_) add(positive_[key], bin);
  n_ += other.n_;
}

void QuantileSketch::Import(const std::vector<long long>& s) {
  auto bad = [] { throw std::invalid_argument("QuantileSketch::Import: malformed state"); };
  size_t i = 0;
  auto next = [&]() {
    if (i >= s.size()) bad();
    return s[i++];
  };
  const long long n = next();
  std::uint64_t total = 0;
  std::map<long, Bin> stores[3];
  for (auto& store : stores) {
    const long long bins = next();
    if (bins < 0 || static_cast<unsigned long long>(bins) > s.size()) bad();
    for (long long b = 0; b < bins; ++b) {
      const long key = static_cast<long>(next());
      Bin bin;
      const long long count = next();
      if (count <= 0) bad();
      bin.count = static_cast<std::uint64_t>(count);
      bin.lo = FromBits(next());
      bin.hi = FromBits(next());
      if (!(bin.lo <= bin.hi)) bad();
      store[key] = bin;
      total += bin.count;
    }
  }
  if (i != s.size() || n < 0 || total != static_cast<std::uint64_t>(n) || stores[1].size() > 1) bad();
  n_ = total;
  negative_ = std::move(stores[0]);
  zero_ = stores[1].empty() ? Bin() : stores[1].begin()->second;
  positive_ = std::move(stores[2]);
}

void Correlation::Add(double x, double y) {
  ++n_;
  const double n = static_cast<double>(n_);
  const double dx = x - mx_;
  mx_ += dx / n;
  const double dy = y - my_;
  my_ += dy / n;
  sxx_ += dx * (x - mx_);
  syy_ += dy * (y - my_);
  sxy_ += dx * (y - my_);
}

double Correlation::value() const {
  if (n_ < 3 || !(sxx_ > 0) || !(syy_ > 0)) return kNaN;
  const double r = sxy_ / std::sqrt(sxx_ * syy_);
  return std::fmax(-1.0, std::fmin(1.0, r));
}

}  // namespace tra::montecarlo

namespace tra::montecarlo {

RankIndex::RankIndex(const QuantileSketch& sketch) : sketch_(&sketch) {
  // Bins() lists the bins in value order; BinOf of a bin's smallest value names it.
  double below = 0;
  for (const auto& bin : sketch.Bins()) {
    midrank_[sketch.BinOf(bin.lo)] = below + 0.5 * (static_cast<double>(bin.count) + 1.0);
    below += static_cast<double>(bin.count);
  }
}

double RankIndex::MidRank(double x) const {
  const auto it = midrank_.find(sketch_->BinOf(x));
  return it == midrank_.end() ? sketch_->MidRank(x) : it->second;
}

}  // namespace tra::montecarlo
