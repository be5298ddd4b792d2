// The sentinel of a value that was never computed.
#pragma once

#include <limits>

namespace tra {

/// NaN: a field that starts as kUnset is never reported as a number unless it
/// was computed.
constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

}  // namespace tra
