// The --help text of the options (src/cli/help.cpp): every option of the
// [fit] table and every open-ended [fit] family is listed; every command's
// help fits 80 columns off a terminal and states each default once.
#include "cli/help.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "cli/commands.hpp"
#include "fit/options.hpp"
#include "support/cli_runner.hpp"

namespace tra::cli {
namespace {

using fit::Family;
using fit::FitFamilyHelp;
using fit::FitTable;

TEST(FitOptions, HelpListsTheTableAndTheFamilies) {
  std::ostringstream s;
  s << DescribeFitOptions();
  for (const auto& opt : FitTable().options()) EXPECT_NE(s.str().find("--" + opt.name), std::string::npos) << opt.name;
  for (const Family& f : FitFamilyHelp()) EXPECT_NE(s.str().find("--" + f.pattern), std::string::npos) << f.pattern;
  EXPECT_NE(s.str().find("peak_error_pct"), std::string::npos);
}

// Columns of a line of UTF-8 text (its code points).
size_t Columns(const std::string& line) {
  size_t n = 0;
  for (unsigned char c : line) n += (c & 0xC0) != 0x80;
  return n;
}

TEST(HelpText, EveryCommandsHelpFitsEightyColumnsOffATerminal) {
  ASSERT_EQ(HelpWidth(), 80u) << "the tests' standard output is not a terminal";
  for (const Command& c : Commands()) {
    const auto r = tra::testing::Tra({c.name, "--help"});
    ASSERT_EQ(r.code, 0) << c.name;
    std::istringstream in(r.out);
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      EXPECT_LE(Columns(line), 80u) << "tra " << c.name << " --help, line " << line_no << ": " << line;
    }
  }
}

TEST(HelpText, ADefaultIsStatedOnce) {
  EXPECT_EQ(HelpText("-", "the file (default: the study file given)", "", "", ""), "[-] the file (default: the study file given)");
  EXPECT_EQ(HelpText("s", "end time", "", "> 0", "10"), "[s] end time (> 0) (default: 10)");
  for (const Command& c : Commands()) {
    const auto r = tra::testing::Tra({c.name, "--help"});
    // An option's text runs from its "--name" to the next; each states "(default:" at most once.
    const std::string& text = r.out;
    for (size_t at = text.find("\n  --"); at != std::string::npos;) {
      const size_t next = text.find("\n  --", at + 1);
      const std::string option = text.substr(at, next == std::string::npos ? std::string::npos : next - at);
      const size_t first = option.find("(default:");
      EXPECT_TRUE(first == std::string::npos || option.find("(default:", first + 1) == std::string::npos)
          << "tra " << c.name << ":" << option;
      at = next;
    }
  }
}

}  // namespace
}  // namespace tra::cli

// A flag that exists for the tests (its help starts "testing: ") is taken but not shown.
TEST(HelpText, TestingFlagsAreHidden) {
  for (const auto& c : tra::cli::Commands()) {
    const auto r = tra::testing::Tra({c.name, "--help"});
    EXPECT_EQ(r.out.find("--interrupt-after"), std::string::npos) << c.name;
    EXPECT_EQ(r.out.find("testing:"), std::string::npos) << c.name;
  }
  const auto r = tra::testing::Tra({"montecarlo", "--interrupt-after=0", "--out", "/nonexistent/x"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--interrupt-after must be >= 1"), std::string::npos) << r.err;
}
