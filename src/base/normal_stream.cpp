#include "base/normal_stream.hpp"

#include <cmath>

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

double NormalStream::Uniform() { return (static_cast<double>(engine_() >> 12) + 0.5) * kTwoToMinus52; }

}  // namespace tra
