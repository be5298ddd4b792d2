// Points of the unit hypercube (0, 1)^d for the runs of a study: independent
// (random), Latin hypercube (lhs) or a randomly digit-shifted Sobol sequence
// (sobol). Point i is computed from (seed, i) alone (lhs: also from the
// number of runs, which fixes the strata); nothing is stored per run.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "montecarlo/random.hpp"

namespace tra::montecarlo {

enum class Sampling {
  kRandom,  ///< u_ij independent uniforms (random.hpp)
  kLhs,     ///< Latin hypercube: in each dimension the runs fall one per stratum [k/n, (k+1)/n)
  kSobol,   ///< Sobol points (Boost.Random, Joe-Kuo directions) with a random digital shift
};

/// How run indices map onto points.
enum class Design {
  kPlain,     ///< run i is point i of the sampling
  kSaltelli,  ///< the Saltelli design of sobol.hpp: run n (k + 2) + s is slot s of base point n (2k dimensions)
};

/// The samplings by their option names (mc.sampling, optimize.uncertain_sampling): random, lhs, sobol.
const std::vector<std::pair<std::string, Sampling>>& SamplingChoices();

/// "random", "lhs", "sobol".
const char* SamplingName(Sampling sampling);
/// @throws std::invalid_argument for another name.
Sampling ParseSampling(const std::string& name);

/// The unshifted Sobol point number i in the textbook (Antonov-Saleev
/// Gray-code) order, which starts at the origin, as 64-bit fractions of 2^64
/// in `out[0..d)`. Boost.Random's engine skips the origin (its first vector
/// is textbook point 1), so point i >= 1 is the engine's vector after
/// seed(i - 1). Starting at the origin keeps the net property: for
/// n = 2^m, points 0..n-1 put one point in each interval [k/n, (k+1)/n) of
/// every coordinate.
void SobolPoint(std::uint64_t i, std::size_t d, std::uint64_t* out);

/// Maps run indices to points. Every method gives points whose coordinates
/// are each exactly uniform on (0, 1) (to 2^-52), so the sample mean of any
/// function of the inputs is an unbiased estimate of its expectation:
/// - random: independent, from splitmix64 counters;
/// - lhs: coordinate j of run i is (P_j(i) + v_ij) / n with P_j a
///   pseudo-random permutation of [0, n) and v_ij uniform in (0, 1), so each
///   stratum is hit exactly once per dimension (McKay, Beckman and Conover 1979);
/// - sobol: the Sobol point x_i XOR a uniformly random 64-bit shift per
///   dimension (a random digital shift, Owen 2003 / Dick and Pillichshammer
///   2010); it keeps the net structure (for n = 2^m every dyadic stratum of
///   size 2^-m holds one point in each coordinate) and makes each point
///   uniform on the cube.
/// Thread-safe: Point() is const and keeps no state.
class Sampler {
 public:
  /// @param runs the number of runs (fixes the LHS strata).
  /// @param dimensions the number of uncertain inputs (0 allowed).
  /// @param design kSaltelli: `runs` must be a multiple of dimensions + 2; the
  ///        base points (runs / (dimensions + 2) of them, 2 dimensions each input)
  ///        come from `sampling`.
  /// @throws std::invalid_argument if sobol is asked for more than Boost's 3667
  ///         dimensions, or runs do not fit the Saltelli design.
  Sampler(Sampling sampling, std::uint64_t seed, std::uint64_t runs, std::size_t dimensions,
          Design design = Design::kPlain);

  /// The point of run i in `u[0..dimensions)`.
  /// @pre i < runs
  void Point(std::uint64_t i, double* u) const;
  std::vector<double> Point(std::uint64_t i) const;

  std::size_t dimensions() const { return dimensions_; }

 private:
  Sampling sampling_;
  std::uint64_t seed_, runs_;
  std::size_t dimensions_;
  std::vector<Permutation> permutations_;  // lhs, one per dimension
  std::vector<std::uint64_t> shifts_;      // sobol, one per dimension
  std::shared_ptr<const Sampler> base_;    // Saltelli: the sampler of the 2k-dimensional base points
};

}  // namespace tra::montecarlo
