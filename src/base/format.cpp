#include "base/format.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <stdexcept>

#include "base/number.hpp"

namespace tra {
namespace {

// Removes the sign of a printed zero ("-0.000" -> "0.000").
std::string Unsigned0(std::string s) {
  if (!s.empty() && s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

// snprintf of one double into a string of the length it needs.
std::string Printf(const char* format, int precision, double v) {
  const int n = std::snprintf(nullptr, 0, format, precision, v);
  std::string s(static_cast<size_t>(n), '\0');
  std::snprintf(s.data(), s.size() + 1, format, precision, v);
  return s;
}

}  // namespace

std::string Fixed(double v, int decimals) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return Unsigned0(buf);
}

std::string Sig(double v, int digits) {
  if (digits < 1 || digits > 17) throw std::invalid_argument("Sig: digits must be in 1..17");
  if (std::isnan(v) || std::isinf(v)) return Fixed(v, 0);
  if (v == 0) return Fixed(0.0, digits - 1);
  // The exponent of the value as printed with `digits` digits ("%.*e" rounds
  // exactly once, so 9.9996 with 4 digits is 1.000e+01, exponent 1).
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
  const int exponent = std::atoi(std::strchr(buf, 'e') + 1);
  const int decimals = std::max(0, digits - 1 - exponent);
  return Fixed(v, decimals);
}

std::string Sig(double v, int digits, const std::string& non_finite) {
  return std::isfinite(v) ? Sig(v, digits) : non_finite;
}

std::string General(double v, int digits) { return Printf("%.*g", digits, v); }

std::string General(double v, int digits, const std::string& non_finite) {
  return std::isfinite(v) ? General(v, digits) : non_finite;
}

std::string Significant(double v, int digits) { return General(v, digits, "-"); }

std::string Scientific(double v, int decimals) { return Printf("%.*e", decimals, v); }

std::string CsvNumber(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return Unsigned0(buf);
}

std::string ExactCell(double v) { return std::isfinite(v) ? FormatDouble(v) : std::string(); }

std::string MarkdownCell(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '|' && (i == 0 || text[i - 1] != '\\')) out += '\\';
    out += text[i];
  }
  return out;
}

std::string MarkdownTable(const std::vector<std::string>& header, const std::string& align,
                          const std::vector<std::vector<std::string>>& rows) {
  if (align.size() != header.size()) throw std::invalid_argument("MarkdownTable: one alignment per column");
  auto line = [](const std::vector<std::string>& cells) {
    std::string out = "|";
    for (const auto& c : cells) out += " " + MarkdownCell(c) + " |";
    return out + "\n";
  };
  std::string out = line(header);
  out += "|";
  for (const char a : align) out += a == 'r' ? "---:|" : a == 'c' ? ":---:|" : "---|";
  out += "\n";
  for (const auto& row : rows) {
    if (row.size() != header.size()) throw std::invalid_argument("MarkdownTable: a row has the wrong width");
    out += line(row);
  }
  return out;
}

std::string CsvText(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (size_t i = 0; i < header.size(); ++i) out += (i ? "," : "") + header[i];
  out += "\n";
  for (const auto& row : rows) {
    for (size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + row[i];
    out += "\n";
  }
  return out;
}

}  // namespace tra
