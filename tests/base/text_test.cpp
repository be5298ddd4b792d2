// Text helpers (src/base/text.cpp).
#include "base/text.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace tra {
namespace {

TEST(Text, TrimRemovesBlanksTabsAndCarriageReturnsAtBothEnds) {
  EXPECT_EQ(Trim("  a b \t\r"), "a b");
  EXPECT_EQ(Trim("\t\r "), "");
  EXPECT_EQ(Trim(""), "");
  EXPECT_EQ(Trim("x"), "x");
  EXPECT_EQ(Trim("\nx\n"), "\nx\n") << "line breaks are not blanks: a reader splits lines first";
}

TEST(Text, SplitListDropsBlanksAndEmptyItems) {
  EXPECT_EQ(SplitList(" a, b ,,c ,"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_TRUE(SplitList("").empty());
  EXPECT_TRUE(SplitList(" , ").empty());
  EXPECT_EQ(SplitList("a;b", ';'), (std::vector<std::string>{"a", "b"}));
}

TEST(Text, JoinIsTheInverseOfSplitList) {
  const std::vector<std::string> items = {"kP", "kI", "kD"};
  EXPECT_EQ(Join(items), "kP, kI, kD");
  EXPECT_EQ(SplitList(Join(items)), items);
  EXPECT_EQ(Join(items, ","), "kP,kI,kD");
  EXPECT_EQ(Join({}), "");
}

TEST(Text, CommentedPrefixesEveryLine) {
  EXPECT_EQ(Commented("one\ntwo"), "# one\n# two\n");
  EXPECT_EQ(Commented("one\n"), "# one\n");
  EXPECT_EQ(Commented(""), "");
}

TEST(Text, SignificantRoundsAndMarksNonFinite) {
  EXPECT_EQ(Significant(3.14159265, 3), "3.14");
  EXPECT_EQ(Significant(1234567.0, 3), "1.23e+06");
  EXPECT_EQ(Significant(std::numeric_limits<double>::quiet_NaN(), 4), "-");
  EXPECT_EQ(Significant(std::numeric_limits<double>::infinity(), 4), "-");
}

}  // namespace
}  // namespace tra
