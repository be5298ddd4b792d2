// A seeded stream of standard normal (and uniform) deviates that is the same
// on every platform: the one generator type of tra's randomness.
#pragma once

#include <cstdint>
#include <random>

namespace tra {

/// Standard normal deviates from std::mt19937_64 by the Marsaglia polar
/// method, written here (not std::normal_distribution, whose algorithm is
/// the library's choice) so that a seed gives the same stream everywhere.
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : engine_(seed) {}
  /// A standard normal deviate.
  double Next();
  /// 2n deviates in pairs, as 2n calls of Next() give them: first[i] the
  /// (2i)-th, second[i] the (2i+1)-th. For a stream that holds no deviate
  /// back (an even number of Next() so far); the work of the n pairs is done
  /// together (the rejection loop, then the logarithms, then the scaling), so
  /// that the independent libm calls overlap.
  /// @throws std::logic_error if a deviate is held back.
  void NextPairs(int n, double* first, double* second);
  /// A uniform deviate on (0, 1), never 0 or 1: (k + 1/2) / 2^52 with k the
  /// top 52 bits of the engine's next output (with 53 bits the largest value
  /// would round to 1). It does not touch the deviate a Next() may hold
  /// back, so a Next() after it continues the normal stream.
  double Uniform();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace tra
