// The bits of a double, for tests that compare results bit for bit (a plain
// == takes -0 for 0 and never holds for NaN).
#pragma once

#include <cstdint>
#include <cstring>

namespace tra::testing {

inline std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace tra::testing
