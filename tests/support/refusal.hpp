// What a reader or validator says when it refuses its input.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace tra::testing {

/// The message of the std::invalid_argument that `fn` throws, or "accepted".
inline std::string RefusalOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace tra::testing
