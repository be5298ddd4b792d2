// Deterministic number formatting and Markdown/CSV tables of the report.
#include "paper/format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace tra::paper {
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

TEST(Format, MarkdownTable) {
  EXPECT_EQ(MarkdownTable({"a", "b", "c"}, "lrc", {{"1", "2", "3"}}),
            "| a | b | c |\n|---|---:|:---:|\n| 1 | 2 | 3 |\n");
  EXPECT_THROW(MarkdownTable({"a"}, "lr", {}), std::invalid_argument);
  EXPECT_THROW(MarkdownTable({"a", "b"}, "lr", {{"1"}}), std::invalid_argument);
}

TEST(Format, CsvText) { EXPECT_EQ(CsvText({"x,y"}, {{"1", "2"}, {"3", ""}}), "x,y\n1,2\n3,\n"); }

}  // namespace
}  // namespace tra::paper
