// Variance-based sensitivity (Sobol indices) of a study's metrics: the
// Saltelli design that maps run indices onto points, and the estimators, a
// pure function of the metric values (testable without a simulation).
//
// Design (Saltelli et al. 2010, "Variance based sensitivity analysis of model
// output. Design and estimator for the total sensitivity index"): with k
// inputs and N base samples, base point n is a point of (0, 1)^(2k) (from the
// study's sampling, e.g. digitally shifted Sobol points); its first k
// coordinates are row n of the matrix A, the last k row n of B, and A_B^i is A
// with column i taken from B. Run r = n (k + 2) + s evaluates A (s = 0), B
// (s = 1) or A_B^i (s = 2 + i): N (k + 2) runs, each a pure function of
// (mc.seed, r), so the design is the same for any thread or rank count.
//
// Estimators, with V the variance of the 2N values f(A), f(B):
//   first order  S_i  = (1/N) sum_n f(B)_n (f(A_B^i)_n - f(A)_n) / V      (Saltelli 2010)
//   first order  S_i  = 1 - (1/2N) sum_n (f(B)_n - f(A_B^i)_n)^2 / V      (Jansen 1999; a second
//                estimate from the same runs: f(B) and f(A_B^i) share only input i)
//   total        ST_i = (1/2N) sum_n (f(A)_n - f(A_B^i)_n)^2 / V          (Jansen 1999)
// Confidence intervals: percentiles of the estimates over bootstrap
// resamples of the N base rows (drawn with replacement from a fixed seed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tra::montecarlo {

constexpr std::uint64_t kTagSobolBootstrap = 0x73626f6f74000007ULL;  // "sboot"

/// The design and its noise as summary.json's sobol.design states them
/// (StudyNoiseSeed in study.hpp: one noise seed per base row).
inline constexpr const char* kSaltelliDesign =
    "Saltelli: run n (k + 2) + s is A (s = 0), B (s = 1) or A_B^i (s = 2 + i) of base point n";
inline constexpr const char* kCommonNoise =
    "the sensor noise is common within each base row (its A, B and A_B^i runs share the noise seed of (mc.seed, n))";

/// The point of slot `slot` (0: A, 1: B, 2 + i: A_B^i) from base point
/// `base` (2k coordinates) into u[0..k).
void SaltelliPoint(const double* base, std::size_t k, std::size_t slot, double* u);

/// The Sobol indices of one output and their bootstrap intervals.
struct SobolIndices {
  std::size_t n = 0;          ///< base rows used (rows with a missing value dropped)
  double variance = 0;        ///< V, of the 2n values f(A), f(B)
  std::vector<double> first, total;                    ///< per input
  std::vector<double> first_lo, first_hi, total_lo, total_hi;  ///< percentile interval at `level`
  std::vector<double> first_jansen, first_jansen_lo, first_jansen_hi;  ///< Jansen's first order, its interval
};

/// Estimates S_i (both estimators) and ST_i from f(A), f(B) (n values each) and f(A_B^i)
/// (k vectors of n values). A base row with a NaN anywhere is dropped.
/// Indices are NaN if fewer than 2 rows remain or V = 0.
/// @param replicates bootstrap resamples (0: no intervals, they stay NaN).
/// @throws std::invalid_argument if the sizes do not match.
SobolIndices EstimateSobol(const std::vector<double>& f_a, const std::vector<double>& f_b,
                           const std::vector<std::vector<double>>& f_ab, int replicates, std::uint64_t seed,
                           double level = 0.95);

/// The ranks an index can take when two indices are ordered only where their
/// intervals separate (rank 1 is the largest): lo is 1 + the number of indices
/// whose interval lies wholly above its own, hi is the number of finite
/// indices less those whose interval lies wholly below. lo == hi: its rank is
/// resolved; lo < hi: it is tied with the indices whose intervals it overlaps.
/// An index with a non-finite interval end has {0, 0} and is not counted.
struct RankRange {
  int lo = 0, hi = 0;
};
std::vector<RankRange> RankRanges(const std::vector<double>& lo, const std::vector<double>& hi);

/// The base samples at which the intervals of two indices, estimated from n
/// base samples, would separate if each interval's width shrinks as 1/sqrt(N)
/// around its estimate: n ((upper - upper_lo + lower_hi - lower) / (upper - lower))^2,
/// at most n when they already separate; +inf when upper <= lower (no N
/// separates them by this extrapolation) or a value is not finite.
double SeparatingSamples(double upper, double upper_lo, double lower, double lower_hi, double n);

}  // namespace tra::montecarlo
