// Strict number readers and the shortest round-trip format (src/base/number.cpp).
#include "base/number.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tra {
namespace {

std::string ErrorOf(double (*parse)(const std::string&, const std::string&), const std::string& text) {
  try {
    parse("x.y", text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Number, FormatDoubleIsTheShortestTextThatReadsBack) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(0.1 + 0.2), "0.30000000000000004");  // 17 digits are needed here
  EXPECT_EQ(FormatDouble(1e-300), "1e-300");
  EXPECT_EQ(FormatDouble(-0.0), "-0");
  for (double v : {1.0 / 3.0, std::nextafter(1.0, 2.0), 6.02214076e23, -2.5e-17})
    EXPECT_EQ(std::stod(FormatDouble(v)), v) << FormatDouble(v);
}

TEST(Number, ParseDoubleTakesFiniteDecimalsWithBlanksAround) {
  EXPECT_EQ(ParseDouble("x.y", " 2.5e1\t"), 25.0);
  EXPECT_EQ(ParseDouble("x.y", "-0.125"), -0.125);
  EXPECT_EQ(ErrorOf(ParseDouble, "abc"), "x.y must be a number, is 'abc'");
  EXPECT_EQ(ErrorOf(ParseDouble, "1.5x"), "x.y must be a number, is '1.5x'");
  EXPECT_EQ(ErrorOf(ParseDouble, ""), "x.y must be a number, is ''");
  EXPECT_EQ(ErrorOf(ParseDouble, "nan"), "x.y must be a finite number, is 'nan'");
  EXPECT_EQ(ErrorOf(ParseDouble, "1e999"), "x.y must be a finite number, is '1e999'");
}

TEST(Number, ParseLongTakesWholeNumbersOnly) {
  EXPECT_EQ(ParseLong("n", " -42 "), -42);
  for (const char* bad : {"4.5", "x", "", "99999999999999999999"}) {
    try {
      ParseLong("n", bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), std::string("n must be an integer, is '") + bad + "'");
    }
  }
}

TEST(Number, ParseUnsignedTakesDigitsBelowTwoToTheSixtyFour) {
  EXPECT_EQ(ParseUnsigned("s", "18446744073709551615"), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(ParseUnsigned("s", " 7 "), 7u);
  EXPECT_THROW(ParseUnsigned("s", "-1"), std::invalid_argument);
  EXPECT_THROW(ParseUnsigned("s", "+1"), std::invalid_argument);
  EXPECT_THROW(ParseUnsigned("s", "1e3"), std::invalid_argument);
  try {
    ParseUnsigned("s", "18446744073709551616");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "s must be below 2^64, is '18446744073709551616'");
  }
}

TEST(Number, HexadecimalAndNulCutNumbersAreRefused) {
  // strtod reads 0x10 as 16 and 0x1p-3 as 0.125; a C string ends at a NUL.
  EXPECT_EQ(ErrorOf(ParseDouble, "0x10"), "x.y must be a decimal number (no hexadecimal), is '0x10'");
  EXPECT_EQ(ErrorOf(ParseDouble, " 0x1p-3"), "x.y must be a decimal number (no hexadecimal), is ' 0x1p-3'");
  EXPECT_EQ(ErrorOf(ParseDouble, std::string("2.5\0junk", 8)), "x.y must be a number without NUL bytes, is '2.5\\0junk'");
  auto long_error = [](const std::string& text) {
    try {
      ParseLong("n", text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(long_error("0x10"), "n must be a decimal integer (no hexadecimal), is '0x10'");
  EXPECT_EQ(long_error(std::string("7\0", 2)), "n must be an integer without NUL bytes, is '7\\0'");
  EXPECT_THROW(ParseUnsigned("s", std::string("7\0", 2)), std::invalid_argument);
  EXPECT_THROW(ParseUnsigned("s", "0x10"), std::invalid_argument);
}

}  // namespace
}  // namespace tra
