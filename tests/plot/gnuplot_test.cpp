// The gnuplot driver: a real plot into PNG and SVG, a missing program, a
// failing script, and the quoting of strings and data blocks.
#include "plot/gnuplot.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace tra::plot {
namespace {

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class GnuplotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tra-gnuplot-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(GnuplotTest, DrawsASmallPlotAsPngAndSvg) {
  // A path with a quote and a space, to exercise GnuplotQuote end to end.
  const fs::path sub = dir_ / "it's a dir";
  fs::create_directories(sub);
  const std::string png = (sub / "plot.png").string(), svg = (sub / "plot.svg").string();
  const std::string data = DataBlock("d", {{"0", "1"}, {"1", "3"}, {"2", "2"}});
  const std::string body = "set datafile separator comma\nset xlabel 'time t [s]'\nplot $d using 1:2 with lines title 'φ'\n";
  RunGnuplot(data + "set encoding utf8\nset terminal pngcairo size 400,300\nset output " + GnuplotQuote(png) + "\n" +
             body + "unset output\nset terminal svg size 400,300\nset output " + GnuplotQuote(svg) + "\n" + body +
             "unset output\n");
  const std::string png_bytes = ReadFile(png);
  ASSERT_GT(png_bytes.size(), 1000u);
  EXPECT_EQ(png_bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const std::string svg_text = ReadFile(svg);
  EXPECT_NE(svg_text.find("<svg"), std::string::npos);
  EXPECT_NE(svg_text.find("time t [s]"), std::string::npos);
  EXPECT_NE(svg_text.find("</svg>"), std::string::npos);
}

TEST_F(GnuplotTest, SameScriptGivesSameBytes) {
  const std::string svg1 = (dir_ / "a.svg").string(), svg2 = (dir_ / "b.svg").string();
  for (const auto& path : {svg1, svg2})
    RunGnuplot("set terminal svg size 300,200\nset output " + GnuplotQuote(path) + "\nplot sin(x)\nunset output\n");
  EXPECT_EQ(ReadFile(svg1), ReadFile(svg2));
}

TEST(Gnuplot, MissingProgramIsReportedClearly) {
  try {
    RunGnuplot("plot sin(x)\n", "tra-no-such-gnuplot-program");
    FAIL() << "expected GnuplotNotFound";
  } catch (const GnuplotNotFound& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cannot run 'tra-no-such-gnuplot-program'"), std::string::npos) << what;
    EXPECT_NE(what.find("gnuplot-nox"), std::string::npos) << what;
  }
  EXPECT_THROW(CheckGnuplot("/nonexistent/gnuplot"), GnuplotNotFound);
}

TEST(Gnuplot, FailingScriptReportsTheExitStatusAndGnuplotsMessage) {
  try {
    RunGnuplot("set terminal svg\nset output '/dev/null'\nthis_is_not_a_command\n");
    FAIL() << "expected GnuplotError";
  } catch (const GnuplotNotFound&) {
    FAIL() << "gnuplot is installed (packages.txt)";
  } catch (const GnuplotError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("exit status 1"), std::string::npos) << what;
    EXPECT_NE(what.find("invalid command"), std::string::npos) << what;
  }
}

TEST(Gnuplot, ProgramThatIsNotGnuplotFailsTheCheck) {
  // `false` runs and exits 1: a clear error, not a hang or a crash.
  EXPECT_THROW(CheckGnuplot("false"), GnuplotError);
  EXPECT_NO_THROW(CheckGnuplot());
}

TEST(Gnuplot, QuoteDoublesSingleQuotes) {
  EXPECT_EQ(GnuplotQuote("a.png"), "'a.png'");
  EXPECT_EQ(GnuplotQuote("it's"), "'it''s'");
  EXPECT_EQ(GnuplotQuote(""), "''");
  EXPECT_THROW(GnuplotQuote("a\nb"), std::invalid_argument);
}

TEST(Gnuplot, DataBlockFormatAndRules) {
  EXPECT_EQ(DataBlock("d_1", {{"1", "2"}, {"3", ""}}), "$d_1 << EOD\n1,2\n3,\nEOD\n");
  EXPECT_THROW(DataBlock("1d", {{"1"}}), std::invalid_argument);
  EXPECT_THROW(DataBlock("d e", {{"1"}}), std::invalid_argument);
  EXPECT_THROW(DataBlock("d", {{"EOD"}}), std::invalid_argument);
  EXPECT_THROW(DataBlock("d", {{"1,2"}}), std::invalid_argument);
  EXPECT_THROW(DataBlock("d", {{"a\nb"}}), std::invalid_argument);
  EXPECT_THROW(DataBlock("d", {{"\"x\""}}), std::invalid_argument);
  EXPECT_THROW(DataBlock("d", {{}}), std::invalid_argument);
}

}  // namespace
}  // namespace tra::plot
