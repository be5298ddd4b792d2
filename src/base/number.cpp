#include "base/number.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "base/text.hpp"

namespace tra {

std::string FormatDouble(double v) {
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

double ParseDouble(const std::string& what, const std::string& text) {
  const char* begin = text.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  while (end && (*end == ' ' || *end == '\t' || *end == '\r')) ++end;
  if (end == begin || *end != '\0')
    throw std::invalid_argument(what + " must be a number, is '" + text + "'");
  if (!std::isfinite(v)) throw std::invalid_argument(what + " must be a finite number, is '" + text + "'");
  if (errno == ERANGE && std::fabs(v) > 1.0)
    throw std::invalid_argument(what + " is out of the range of a double: '" + text + "'");
  return v;
}

long ParseLong(const std::string& what, const std::string& text) {
  const char* begin = text.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(begin, &end, 10);
  while (end && (*end == ' ' || *end == '\t' || *end == '\r')) ++end;
  if (end == begin || *end != '\0' || errno == ERANGE)
    throw std::invalid_argument(what + " must be an integer, is '" + text + "'");
  return v;
}

std::uint64_t ParseUnsigned(const std::string& what, const std::string& text) {
  const std::string t = Trim(text);
  if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 20)
    throw std::invalid_argument(what + " must be a non-negative integer, is '" + text + "'");
  errno = 0;
  const unsigned long long v = std::strtoull(t.c_str(), nullptr, 10);
  if (errno == ERANGE) throw std::invalid_argument(what + " must be below 2^64, is '" + text + "'");
  return v;
}

}  // namespace tra
