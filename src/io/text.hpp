// Small text helpers: trimming for the readers of study, noise and option text, and the
// number format of the terminal tables.
#pragma once

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace tra {

/// `s` without leading and trailing blanks, tabs and carriage returns.
inline std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

/// `v` to `digits` significant digits for tables on a terminal; "-" if not finite.
inline std::string Significant(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  os << std::setprecision(digits) << v;
  return os.str();
}

}  // namespace tra
