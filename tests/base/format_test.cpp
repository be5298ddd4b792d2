// Numbers as text (src/base/format.cpp): every formatter of the family against
// hand-written texts, its treatment of NaN, infinities and negative zero, and
// the Markdown/CSV table builders.
#include "base/format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace tra {
namespace {

TEST(Format, SigGivesSignificantDigitsInFixedNotation) {
  EXPECT_EQ(Sig(0.0140691, 4), "0.01407");
  EXPECT_EQ(Sig(5035.62, 4), "5036");
  EXPECT_EQ(Sig(23192.6, 4), "23193");  // never an exponent: all integer digits kept
  EXPECT_EQ(Sig(2.5932, 4), "2.593");
  EXPECT_EQ(Sig(-0.2294, 4), "-0.2294");
  EXPECT_EQ(Sig(9.99996, 4), "10.00");  // the rounding carries into a new digit
  EXPECT_EQ(Sig(0.0, 3), "0.00");
  EXPECT_EQ(Sig(-1e-20, 3), "-0.0000000000000000000100");
  EXPECT_EQ(Sig(std::nan(""), 4), "n/a");
  EXPECT_THROW(Sig(1.0, 0), std::invalid_argument);
}

TEST(Format, FixedHasNoNegativeZero) {
  EXPECT_EQ(Fixed(1.8312, 2), "1.83");
  EXPECT_EQ(Fixed(-0.0001, 2), "0.00");
  EXPECT_EQ(Fixed(-0.0, 0), "0");
  EXPECT_EQ(Fixed(-1.5, 1), "-1.5");
  EXPECT_EQ(Fixed(std::numeric_limits<double>::infinity(), 1), "inf");
}

TEST(Format, CsvNumberIsSixSignificantDigits) {
  EXPECT_EQ(CsvNumber(2.5932043701191425), "2.5932");
  EXPECT_EQ(CsvNumber(0.045259954435684695), "0.04526");
  EXPECT_EQ(CsvNumber(23192.557650888673), "23192.6");
  EXPECT_EQ(CsvNumber(1.2345678e-7), "1.23457e-07");
  EXPECT_EQ(CsvNumber(-0.0), "0");
  EXPECT_EQ(CsvNumber(std::nan("")), "");
}

TEST(Format, SigWithATextForNonFiniteValues) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Sig(kInf, 4), "inf");
  EXPECT_EQ(Sig(-kInf, 4), "-inf");
  EXPECT_EQ(Sig(kInf, 4, "n/a"), "n/a");
  EXPECT_EQ(Sig(-kInf, 4, "n/a"), "n/a");
  EXPECT_EQ(Sig(std::nan(""), 4, "-"), "-");
  EXPECT_EQ(Sig(2.5932, 4, "n/a"), "2.593");
  EXPECT_EQ(Sig(-0.0, 3, "n/a"), "0.00");
}

TEST(Format, GeneralIsPrintfsShortestOfFixedAndExponent) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(General(0.123456789, 7, ""), "0.1234568");
  EXPECT_EQ(General(1234567.8, 3, ""), "1.23e+06");
  EXPECT_EQ(General(1234567.8, 7, ""), "1234568");
  EXPECT_EQ(General(0.0001, 3, ""), "0.0001");
  EXPECT_EQ(General(0.00001, 3, ""), "1e-05");
  EXPECT_EQ(General(2.5, 8, ""), "2.5");  // trailing zeros dropped
  EXPECT_EQ(General(-0.0, 7, ""), "-0");  // the sign of zero is kept
  EXPECT_EQ(General(std::nan(""), 7, ""), "");
  EXPECT_EQ(General(kInf, 8, "x"), "x");
  EXPECT_EQ(General(-kInf, 8, "x"), "x");
  EXPECT_EQ(General(0.1, 17), "0.10000000000000001");
  EXPECT_EQ(General(kInf, 17), "inf");  // without a text: as printf writes them
  EXPECT_EQ(General(-kInf, 17), "-inf");
  EXPECT_EQ(General(std::numeric_limits<double>::quiet_NaN(), 17), "nan");
}

TEST(Format, SignificantRoundsAndMarksNonFinite) {
  EXPECT_EQ(Significant(3.14159265, 3), "3.14");
  EXPECT_EQ(Significant(1234567.0, 3), "1.23e+06");
  EXPECT_EQ(Significant(std::numeric_limits<double>::quiet_NaN(), 4), "-");
  EXPECT_EQ(Significant(std::numeric_limits<double>::infinity(), 4), "-");
}

// A stream at precision p in its default notation prints what printf's "%.{p}g"
// does (the C++ standard defines it so): a second printer of the same text.
TEST(Format, SignificantIsWhatAStreamPrintsAtThatPrecision) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-10, 10);
  std::uniform_int_distribution<int> exponent(-320, 307);  // |v| < 1e308: finite
  std::vector<double> values = {0.0, -0.0, 0.5, 1.5, 2.5, 0.125, 9.9995, 99999.5, 1e-5, 1e-4, 123456789.0,
                                std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::min()};
  for (int i = 0; i < 2000; ++i) values.push_back(mantissa(rng) * std::pow(10.0, exponent(rng)));
  for (const double v : values) {
    for (int digits = 1; digits <= 17; ++digits) {
      std::ostringstream os;
      os << std::setprecision(digits) << v;
      ASSERT_EQ(Significant(v, digits), os.str()) << "digits " << digits;
    }
  }
}

TEST(Format, ScientificIsPrintfE) {
  EXPECT_EQ(Scientific(0.000123456, 2), "1.23e-04");
  EXPECT_EQ(Scientific(-98766.0, 3), "-9.877e+04");
  EXPECT_EQ(Scientific(0.0, 2), "0.00e+00");
  EXPECT_EQ(Scientific(std::numeric_limits<double>::quiet_NaN(), 2), "nan");
  EXPECT_EQ(Scientific(-std::numeric_limits<double>::infinity(), 2), "-inf");
}

TEST(Format, CsvNumberWritesAnInfinity) {
  EXPECT_EQ(CsvNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(CsvNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(CsvNumber(-1e-7), "-1e-07");
}

TEST(Format, ExactCellReadsBackAndIsEmptyWhenNotFinite) {
  EXPECT_EQ(ExactCell(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(ExactCell(-0.0), "-0");
  EXPECT_EQ(ExactCell(std::nan("")), "");
  EXPECT_EQ(ExactCell(std::numeric_limits<double>::infinity()), "");
  EXPECT_EQ(ExactCell(-std::numeric_limits<double>::infinity()), "");
}

TEST(Format, MarkdownTable) {
  EXPECT_EQ(MarkdownTable({"a", "b", "c"}, "lrc", {{"1", "2", "3"}}),
            "| a | b | c |\n|---|---:|:---:|\n| 1 | 2 | 3 |\n");
  EXPECT_THROW(MarkdownTable({"a"}, "lr", {}), std::invalid_argument);
  EXPECT_THROW(MarkdownTable({"a", "b"}, "lr", {{"1"}}), std::invalid_argument);
}

TEST(Format, CsvText) { EXPECT_EQ(CsvText({"x,y"}, {{"1", "2"}, {"3", ""}}), "x,y\n1,2\n3,\n"); }

}  // namespace
}  // namespace tra
