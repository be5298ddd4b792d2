// Numbers in the JSON files of the studies (summary.json, the cross-check, the
// worst case's summary): null where a value is not finite, read back as NaN.
#pragma once

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

namespace tra::montecarlo {

/// `v`, or null when it is not finite.
inline nlohmann::ordered_json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

/// A number written by JsonNumber: NaN for null.
/// @throws nlohmann::json::type_error for anything but a number or null.
inline double ReadJsonNumber(const nlohmann::ordered_json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

}  // namespace tra::montecarlo
