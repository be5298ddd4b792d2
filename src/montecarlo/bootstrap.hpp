// Bootstrap intervals of means in one streaming pass: the Poisson bootstrap
// (Hanley and MacGibbon 2006; Chamandy et al. 2012, "Estimating uncertainty
// for massive data streams"). Each run i gets, in replicate b, the weight
// w_ib ~ Poisson(1) (the large-n limit of the multinomial counts of the
// classical bootstrap); replicate b's mean of a quantity is
// sum_i w_ib x_i / sum_i w_ib. The 95 % interval is the 2.5 % and 97.5 %
// percentiles of the replicate means: a weighted mean of non-negative values
// is non-negative, so the interval stays in the metric's support (unlike
// mean -+ t s / sqrt(n), which gave negative bounds for skewed metrics).
// The weights are functions of (seed, run, replicate) alone, so the result
// does not depend on threads, ranks or the order of the groups.
#pragma once

#include <cstdint>
#include <vector>

namespace tra::montecarlo {

constexpr std::uint64_t kTagBootstrap = 0x626f6f7400000006ULL;  // "boot"

/// Poisson(1) from a uniform u in (0, 1) by its inverse CDF.
int PoissonOne(double u);

class PoissonBootstrap {
 public:
  /// @param groups independent quantities (e.g. controller x metric), each with its own sums.
  /// @throws std::invalid_argument if replicates < 2.
  PoissonBootstrap(std::uint64_t seed, int replicates, std::size_t groups);

  /// Draws run `run`'s weights (call before its Add()s; any run order).
  void Begin(std::uint64_t run);
  /// Adds x (of the run of the last Begin) to `group`.
  void Add(std::size_t group, double x);
  /// The percentile interval of group's mean at `level` (0.95): the
  /// (1 - level)/2 and (1 + level)/2 quantiles (type 7) of the replicate means.
  /// NaN if the group has no value.
  void Interval(std::size_t group, double level, double& lo, double& hi) const;
  int replicates() const { return replicates_; }

 private:
  std::uint64_t key_;
  int replicates_;
  std::vector<double> weights_;  // of the current run
  std::vector<double> sum_wx_, sum_w_;  // [group * replicates + b]
};

}  // namespace tra::montecarlo
