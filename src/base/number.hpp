// Numbers as text: the strict readers every option and file uses, and the
// shortest text that reads back to the same double.
#pragma once

#include <cstdint>
#include <string>

namespace tra {

/// Shortest text that reads back to the same double ("%.17g" if need be).
std::string FormatDouble(double v);

/// A finite decimal number, blanks around it allowed.
/// @throws std::invalid_argument "WHAT must be a number, is 'TEXT'" (or "a finite number", or out of range).
double ParseDouble(const std::string& what, const std::string& text);

/// A decimal integer that fits a long.
/// @throws std::invalid_argument "WHAT must be an integer, is 'TEXT'".
long ParseLong(const std::string& what, const std::string& text);

/// A non-negative decimal integer below 2^64 (digits only).
/// @throws std::invalid_argument "WHAT must be a non-negative integer, is 'TEXT'" or "WHAT must be below 2^64".
std::uint64_t ParseUnsigned(const std::string& what, const std::string& text);

}  // namespace tra
