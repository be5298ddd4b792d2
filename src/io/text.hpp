// Small text helpers shared by the readers of study, noise and option text.
#pragma once

#include <string>

namespace tra {

/// `s` without leading and trailing blanks, tabs and carriage returns.
inline std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

}  // namespace tra
