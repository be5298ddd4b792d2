// Counter-based randomness of a Monte Carlo study: every random number of
// run i is a pure function of (mc.seed, i) and of what it is used for, so the
// results cannot depend on the thread count, the rank count, the scheduling
// or on which runs were done before (a resumed or replayed run draws the same
// numbers as in the original study).
//
// The mixing function is Steele, Lea and Flood's splitmix64 finaliser
// ("Fast splittable pseudorandom number generators", OOPSLA 2014), the
// generator Java's SplittableRandom and the xoshiro authors use to seed.
// Derivations, with kTag* the constants below:
//
//   Derive(a, b)           = Mix(Mix(a) ^ b)
//   noise seed of run i    = Derive(Derive(mc.seed, kTagNoise), i)
//   random: u_ij           = Unit(Derive(Derive(Derive(mc.seed, kTagSample), i), j))
//   lhs: stratum of run i  = Permutation_j(i) on [0, runs), keyed by Derive(Derive(mc.seed, kTagLhs), j)
//        position in it    = Unit(Derive(Derive(Derive(mc.seed, kTagLhsJitter), i), j))
//   sobol: digital shift   = Derive(Derive(mc.seed, kTagSobol), j)   (XORed into all 64 bits)
//   subset simulation of controller c: NormalStream(Derive(Derive(mc.seed, kTagSubset), c))
//
// Unit(w) = (floor(w / 2^12) + 1/2) / 2^52 lies in [2^-53, 1 - 2^-53]: never
// 0 or 1, so an inverse CDF is always finite. (With 53 bits the largest
// value, 1 - 2^-54, would round to 1.)
#pragma once

#include <cstdint>

namespace tra::montecarlo {

constexpr std::uint64_t kTagNoise = 0x6e6f697365000001ULL;      // "noise"
constexpr std::uint64_t kTagSample = 0x73616d706c650002ULL;     // "sample"
constexpr std::uint64_t kTagLhs = 0x6c68730000000003ULL;        // "lhs"
constexpr std::uint64_t kTagLhsJitter = 0x6c68736a00000004ULL;  // "lhsj"
constexpr std::uint64_t kTagSobol = 0x736f626f6c000005ULL;      // "sobol"
constexpr std::uint64_t kTagSubset = 0x7375627365740006ULL;     // "subset"

/// splitmix64's output function applied to x + golden gamma: a bijection of
/// 64-bit words whose outputs pass BigCrush for consecutive inputs.
constexpr std::uint64_t Mix(std::uint64_t x) {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// A new key from a key and a counter.
constexpr std::uint64_t Derive(std::uint64_t key, std::uint64_t counter) { return Mix(Mix(key) ^ counter); }

/// A double in (0, 1) from the top 52 bits of w: the midpoints of 2^52 equal cells.
constexpr double Unit(std::uint64_t w) {
  return (static_cast<double>(w >> 12) + 0.5) * (1.0 / 4503599627370496.0);
}

/// The sensor.seed of run i of a study with seed `study_seed`.
constexpr std::uint64_t RunNoiseSeed(std::uint64_t study_seed, std::uint64_t run) {
  return Derive(Derive(study_seed, kTagNoise), run);
}

/// A pseudo-random permutation of [0, n), evaluated one index at a time with
/// no storage: a 6-round balanced Feistel network on the smallest domain of
/// 2^(2h) >= n elements, restricted to [0, n) by cycle walking (Black and
/// Rogaway, "Ciphers with arbitrary finite domains", 2002). Bijective for
/// every key, so each of the n values is hit exactly once.
class Permutation {
 public:
  /// @pre n >= 1
  Permutation(std::uint64_t n, std::uint64_t key);
  std::uint64_t operator()(std::uint64_t i) const;
  std::uint64_t size() const { return n_; }

 private:
  std::uint64_t Encrypt(std::uint64_t x) const;
  std::uint64_t n_;
  int half_bits_;
  std::uint64_t half_mask_;
  std::uint64_t round_keys_[6];
};

}  // namespace tra::montecarlo
