// The figure script (terminals, quoting, PNG only) and DrawFigure: the files
// it leaves after success and after a failure of gnuplot.
#include "plot/figure.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "plot/gnuplot.hpp"

namespace fs = std::filesystem;

namespace tra::plot {
namespace {

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The names in `dir`, sorted.
std::vector<std::string> Names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

FigureSpec SmallFigure() {
  FigureSpec f;
  f.stem = "small";
  f.width = 400;
  f.height = 300;
  f.data = DataBlock("d", {{"0", "1"}, {"1", "3"}, {"2", "2"}});
  f.body = "set xlabel 'time t [s]'\nplot $d using 1:2 with lines title 'φ'\n";
  return f;
}

class DrawFigureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tra-figure-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(FigureScript, DrawsBothTerminalsAndQuotesPaths) {
  FigureSpec f;
  f.stem = "x";
  f.data = "$d << EOD\n1,2\nEOD\n";
  f.body = "plot $d using 1:2 with lines\n";
  const std::string s = FigureScript(f, "/tmp/a'b.png", "/tmp/c.svg");
  EXPECT_NE(s.find("set terminal pngcairo size 1000,750 font 'DejaVu Sans,12'"), std::string::npos);
  EXPECT_NE(s.find("set terminal svg size 1000,750 font 'DejaVu Sans,12'"), std::string::npos);
  EXPECT_NE(s.find("set output '/tmp/a''b.png'"), std::string::npos);
  EXPECT_NE(s.find("set output '/tmp/c.svg'"), std::string::npos);
  EXPECT_EQ(s.find("$d << EOD"), s.rfind("$d << EOD")) << "the data are defined once";
  EXPECT_NE(s.find(f.body), s.rfind(f.body)) << "the body is drawn twice";
}

TEST(FigureScript, PngOnlyHasOneTerminalWithItsFontSize) {
  FigureSpec f;
  f.stem = "x";
  f.height = 600;
  f.font_size = 11;
  f.formats = Formats::kPng;
  f.body = "plot sin(x)\n";
  EXPECT_EQ(FigureScript(f, "/tmp/x.png", "/tmp/ignored.svg"),
            "set encoding utf8\nset datafile separator comma\n"
            "set terminal pngcairo size 1000,600 font 'DejaVu Sans,11' linewidth 1.2 background '#ffffff'\n"
            "set output '/tmp/x.png'\nplot sin(x)\nunset output\n");
}

TEST_F(DrawFigureTest, WritesPngAndSvgAsTheScriptDoesAndNothingElse) {
  const FigureSpec f = SmallFigure();
  DrawFigure(f, dir_.string());
  EXPECT_EQ(Names(dir_), (std::vector<std::string>{"small.png", "small.svg"}));
  const std::string png = ReadBytes(dir_ / "small.png");
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_NE(ReadBytes(dir_ / "small.svg").find("time t [s]"), std::string::npos);
  // The temporary names do not reach the files: the same bytes as drawn directly.
  const fs::path direct = dir_ / "direct";
  fs::create_directories(direct);
  RunGnuplot(FigureScript(f, (direct / "a.png").string(), (direct / "a.svg").string()));
  EXPECT_EQ(png, ReadBytes(direct / "a.png"));
  EXPECT_EQ(ReadBytes(dir_ / "small.svg"), ReadBytes(direct / "a.svg"));
}

TEST_F(DrawFigureTest, PngOnlyWritesNoSvg) {
  FigureSpec f = SmallFigure();
  f.formats = Formats::kPng;
  DrawFigure(f, dir_.string());
  EXPECT_EQ(Names(dir_), std::vector<std::string>{"small.png"});
}

TEST_F(DrawFigureTest, FailureLeavesNoTemporaryFileAndKeepsTheEarlierFigure) {
  FigureSpec f = SmallFigure();
  DrawFigure(f, dir_.string());
  const std::string png = ReadBytes(dir_ / "small.png"), svg = ReadBytes(dir_ / "small.svg");
  // gnuplot fails after it has begun the PNG: the earlier files stay as they were.
  f.body += "this_is_not_a_command\n";
  EXPECT_THROW(DrawFigure(f, dir_.string()), GnuplotError);
  EXPECT_EQ(Names(dir_), (std::vector<std::string>{"small.png", "small.svg"}));
  EXPECT_EQ(ReadBytes(dir_ / "small.png"), png);
  EXPECT_EQ(ReadBytes(dir_ / "small.svg"), svg);
  // A program that cannot be started: nothing is written.
  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  EXPECT_THROW(DrawFigure(SmallFigure(), empty.string(), "tra-no-such-gnuplot-program"), GnuplotNotFound);
  EXPECT_TRUE(Names(empty).empty());
}

}  // namespace
}  // namespace tra::plot
