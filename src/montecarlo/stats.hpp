// Streaming statistics of a Monte Carlo study: each accumulator takes one
// value at a time, keeps O(1) memory (the quantile sketch: one counter per
// occupied logarithmic bin, bounded by the range of the values, not their
// number), and is fed in run-index order so that its result does not depend
// on threads, ranks or scheduling.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <vector>

namespace tra::montecarlo {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Mean and variance by Welford's update (numerically stable in one pass),
/// with the smallest and largest value and the run that gave each (the
/// first such run on ties).
class Moments {
 public:
  void Add(double x, std::uint64_t run);
  std::uint64_t count() const { return n_; }
  double mean() const { return n_ ? mean_ : kNaN; }
  /// Sample variance (n - 1 in the denominator); NaN for n < 2.
  double variance() const { return n_ > 1 ? m2_ / static_cast<double>(n_ - 1) : kNaN; }
  double stddev() const;
  double min() const { return n_ ? min_ : kNaN; }
  double max() const { return n_ ? max_ : kNaN; }
  std::uint64_t argmin() const { return argmin_; }
  std::uint64_t argmax() const { return argmax_; }
  /// Two-sided confidence interval of the mean at level `level`:
  /// mean -+ t_{(1+level)/2, n-1} s / sqrt(n) (Student's t; exact for normal
  /// data, asymptotically right for any finite variance). NaN for n < 2.
  void MeanInterval(double level, double& lo, double& hi) const;

 private:
  std::uint64_t n_ = 0;
  double mean_ = 0, m2_ = 0;
  double min_ = 0, max_ = 0;
  std::uint64_t argmin_ = 0, argmax_ = 0;
};

/// Wilson score interval for a binomial proportion k / n at the normal
/// quantile z (1.96 for 95 %): (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n).
/// Unlike p -+ z sqrt(p(1-p)/n) it stays in [0, 1] and keeps near-nominal
/// coverage for p near 0 or 1 (Brown, Cai and DasGupta 2001). NaN for n = 0.
void WilsonInterval(std::uint64_t k, std::uint64_t n, double z, double& lo, double& hi);
constexpr double kZ95 = 1.959963984540054;

/// Quantiles with a guaranteed relative accuracy, in one pass and bounded
/// memory: DDSketch (Masson, Rim and Lee, VLDB 2019). A value x != 0 goes to
/// bin ceil(log_gamma |x|) with gamma = (1 + alpha) / (1 - alpha), kept
/// separately for each sign; |x| < kMinMagnitude counts as zero. The
/// estimate of the q-quantile is the bin value 2 gamma^k / (gamma + 1) of the
/// bin holding the order statistic of 0-based rank floor(q (n - 1)), which is
/// within relative error alpha of that order statistic, clamped to the
/// smallest and largest value seen in that bin (so a bin of equal values,
/// e.g. integers, reports them exactly, and the estimate never leaves the
/// data). The counts are exact integers and min/max are order-free, so the
/// sketch is the same whatever order the values come in.
/// Memory: one bin per occupied key, at most ln(max/min) / ln(gamma) + 1 per
/// sign (about 1150 bins per decade of range at alpha = 0.1 %).
class QuantileSketch {
 public:
  static constexpr double kMinMagnitude = 1e-12;
  explicit QuantileSketch(double alpha = 1e-3);

  void Add(double x);
  std::uint64_t count() const { return n_; }
  /// q in [0, 1]; NaN if empty.
  double Quantile(double q) const;
  /// The mid-rank (1-based, ties averaged) of x among the values added, where
  /// every value in x's bin counts as tied with x: below + (in_bin + 1) / 2.
  double MidRank(double x) const;
  /// Occupied bins in increasing order of value: (smallest value, largest
  /// value, count) of each.
  struct BinSummary {
    double lo, hi;
    std::uint64_t count;
  };
  std::vector<BinSummary> Bins() const;
  /// Which bin x falls in: (sign, key), ordered like the values.
  std::pair<int, long> BinOf(double x) const;
  /// Number of occupied bins (the memory in use).
  std::size_t size() const { return negative_.size() + positive_.size() + (zero_.count ? 1 : 0); }

  /// The exact state as integers (checkpoints): n, then for the negative,
  /// zero and positive stores the number of bins and (key, count, bits of
  /// lo, bits of hi) of each.
  std::vector<long long> Export() const;
  /// @throws std::invalid_argument if `state` is not from Export().
  void Import(const std::vector<long long>& state);
  /// Adds the values of `other` (a sketch of the same alpha): the state is
  /// that of one sketch given both sets of values, in any order.
  /// @throws std::invalid_argument if the alphas differ.
  void Merge(const QuantileSketch& other);

 private:
  struct Bin {
    std::uint64_t count = 0;
    double lo = 0, hi = 0;
    void Add(double x);
  };
  long Key(double magnitude) const;
  double Value(long key) const;
  double gamma_, log_gamma_;
  std::uint64_t n_ = 0;
  Bin zero_;
  std::map<long, Bin> negative_;  // key of |x| for x < 0: a larger key is a more negative value
  std::map<long, Bin> positive_;  // key of x for x > 0
};

/// Mid-ranks of a finished sketch by table lookup (O(log bins) a value), for
/// the second pass behind Spearman's rho.
class RankIndex {
 public:
  explicit RankIndex(const QuantileSketch& sketch);
  /// Same as sketch.MidRank(x).
  double MidRank(double x) const;

 private:
  const QuantileSketch* sketch_;
  std::map<std::pair<int, long>, double> midrank_;
};

/// Pearson correlation of pairs in one pass (co-moment update); with ranks
/// as inputs it is Spearman's rho.
class Correlation {
 public:
  void Add(double x, double y);
  std::uint64_t count() const { return n_; }
  /// NaN if fewer than 3 pairs or a variable is constant.
  double value() const;

 private:
  std::uint64_t n_ = 0;
  double mx_ = 0, my_ = 0, sxx_ = 0, syy_ = 0, sxy_ = 0;
};

/// The Student-t quantile t_{p, dof}: the x with P(T <= x) = p for T with
/// `dof` degrees of freedom (Boost.Math); a two-sided level L needs p = (1 + L) / 2.
double StudentQuantile(double p, double dof);

}  // namespace tra::montecarlo
