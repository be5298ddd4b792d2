#include "config/option.hpp"

namespace tra::config {

void Fail(const std::string& name, const std::string& rule, const std::string& value) {
  throw InvalidOption(name, name + " must " + rule + ", is " + value);
}

void Fail(const std::string& name, const std::string& rule, double value) { Fail(name, rule, FormatDouble(value)); }

std::string Bounds::Text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + FormatDouble(lo) + ", " + FormatDouble(hi) + (hi_open ? ")" : "]");
  if (has_lo) return (lo_open ? "> " : ">= ") + FormatDouble(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + FormatDouble(hi);
  return "";
}

std::string Bounds::Broken(double v) const {
  if (std::isfinite(lo) && (lo_open ? !(v > lo) : !(v >= lo))) return std::string("be ") + (lo_open ? "> " : ">= ") + FormatDouble(lo);
  if (std::isfinite(hi) && (hi_open ? !(v < hi) : !(v <= hi))) return std::string("be ") + (hi_open ? "< " : "<= ") + FormatDouble(hi);
  return "";
}

}  // namespace tra::config
