#include "base/normal_stream.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tra {

namespace {
constexpr double kTwoToMinus52 = 1.0 / 4503599627370496.0;
constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
}  // namespace

double NormalStream::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Uniform on (-1, 1) from the top 53 bits of the engine's output.
  double u, v, q;
  do {
    u = 2.0 * static_cast<double>(engine_() >> 11) * kTwoToMinus53 - 1.0;
    v = 2.0 * static_cast<double>(engine_() >> 11) * kTwoToMinus53 - 1.0;
    q = u * u + v * v;
  } while (q >= 1.0 || q == 0.0);
  const double f = std::sqrt(-2.0 * std::log(q) / q);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

void NormalStream::NextPairs(int n, double* first, double* second) {
  if (has_spare_) throw std::logic_error("NormalStream::NextPairs: a deviate is held back");
  // In chunks: first and second hold u and v, then u f and v f; q the squared radii.
  constexpr int kChunk = 64;
  double q[kChunk];
  for (int from = 0; from < n; from += kChunk) {
    const int m = std::min(kChunk, n - from);
    double* a = first + from;
    double* b = second + from;
    for (int i = 0; i < m; ++i) {
      double u, v, r;
      do {
        u = 2.0 * static_cast<double>(engine_() >> 11) * kTwoToMinus53 - 1.0;
        v = 2.0 * static_cast<double>(engine_() >> 11) * kTwoToMinus53 - 1.0;
        r = u * u + v * v;
      } while (r >= 1.0 || r == 0.0);
      a[i] = u;
      b[i] = v;
      q[i] = r;
    }
    for (int i = 0; i < m; ++i) {
      const double f = std::sqrt(-2.0 * std::log(q[i]) / q[i]);
      a[i] = a[i] * f;
      b[i] = b[i] * f;
    }
  }
}

double NormalStream::Uniform() { return (static_cast<double>(engine_() >> 12) + 0.5) * kTwoToMinus52; }

}  // namespace tra
