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

namespace {

// The text as a message shows it: a NUL byte as \0.
std::string Shown(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '\0' ? std::string("\\0") : std::string(1, c);
  return out;
}

// Refuses what strtod/strtol would read but a decimal reader must not: a
// number cut by a NUL byte (the C string ends there, the text does not) and
// hexadecimal forms (0x10, 0x1p-3).
void CheckDecimal(const std::string& what, const std::string& text, const std::string& noun) {
  const std::string article = noun == "integer" ? "an " : "a ";
  if (text.find('\0') != std::string::npos)
    throw std::invalid_argument(what + " must be " + article + noun + " without NUL bytes, is '" + Shown(text) + "'");
  if (text.find("0x") != std::string::npos || text.find("0X") != std::string::npos)
    throw std::invalid_argument(what + " must be a decimal " + noun + " (no hexadecimal), is '" + text + "'");
}

}  // namespace

double ParseDouble(const std::string& what, const std::string& text) {
  CheckDecimal(what, text, "number");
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
  CheckDecimal(what, text, "integer");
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
    throw std::invalid_argument(what + " must be a non-negative integer, is '" + Shown(text) + "'");
  errno = 0;
  const unsigned long long v = std::strtoull(t.c_str(), nullptr, 10);
  if (errno == ERANGE) throw std::invalid_argument(what + " must be below 2^64, is '" + text + "'");
  return v;
}

}  // namespace tra
