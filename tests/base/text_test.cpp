// Text helpers (src/base/text.cpp).
#include "base/text.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace tra
