// The figures' data (decimation, the u band, the events) and every figure's
// script through gnuplot on short runs.
#include "paper/figures.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "plot/figure.hpp"

namespace fs = std::filesystem;

namespace tra::paper {
namespace {

std::vector<Run> ShortPaperRuns(const char* t_end) {
  const Cases cases = LoadCases(std::string(TRA_SOURCE_DIR) + "/studies");
  std::vector<Run> runs;
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      Run run;
      run.case_index = c;
      run.controller_index = k;
      run.params = RunParams(cases, c, k, {{"sim.t_end", t_end}});
      runs.push_back(run);
    }
  }
  ExecuteRuns(runs, std::vector<bool>(runs.size(), true), 2);
  return runs;
}

PaperRuns Pointers(const std::vector<Run>& runs) {
  PaperRuns p{};
  for (int c = 0; c < kCaseCount; ++c)
    for (int k = 0; k < kControllerCount; ++k) p[c][k] = &runs[2 * c + k];
  return p;
}

TEST(Figures, PlotRowsDecimateAndBandTheCommand) {
  const std::vector<paper::Run> runs = ShortPaperRuns("1");
  const paper::Run& run = runs[1];  // Case 1, AISMC
  const auto rows = PlotRows(run);
  ASSERT_EQ(run.rows.size(), 1001u);
  ASSERT_EQ(rows.size(), 101u);  // k = 0, 10, ..., 1000
  size_t columns = 1;
  for (const char* c = kPlotColumns; *c; ++c) columns += *c == ',';
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), columns);
    const double mean = std::stod(row[5]), lo = std::stod(row[6]), hi = std::stod(row[7]);
    EXPECT_LE(lo, mean + 1e-4 * std::fabs(mean));
    EXPECT_LE(mean, hi + 1e-4 * std::fabs(mean));
    EXPECT_FALSE(row[12].empty()) << "AISMC rows carry the quasi-steady estimate";
  }
  // Bin 3: the commands held on [30 ms, 40 ms) are rows 30..39.
  double sum = 0, lo = 1e300, hi = -1e300;
  for (int j = 30; j < 40; ++j) {
    sum += run.rows[j].u;
    lo = std::fmin(lo, run.rows[j].u);
    hi = std::fmax(hi, run.rows[j].u);
  }
  EXPECT_NEAR(std::stod(rows[3][5]), sum / 10, 1e-5 * std::fabs(sum / 10));
  EXPECT_NEAR(std::stod(rows[3][6]), lo, 1e-5 * std::fabs(lo));
  EXPECT_NEAR(std::stod(rows[3][7]), hi, 1e-5 * std::fabs(hi));
  EXPECT_NEAR(std::stod(rows[3][0]), 0.03, 1e-12);
  // The last row's command acts after the end: its bin is itself.
  EXPECT_EQ(rows.back()[5], rows.back()[4]);
  EXPECT_TRUE(PlotRows(runs[0])[0][12].empty()) << "the PID has no estimate";
}

TEST(Figures, EventRowsPlaceTheMassAtTheStop) {
  const std::vector<paper::Run> runs = ShortPaperRuns("2");
  const auto events = EventRows(runs[0]);  // Case 1 PID: the stop near 1.09 s
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0][1], "stop-");
  EXPECT_EQ(std::stod(events[0][2]), -runs[0].params.mass.l_max);
  EXPECT_NEAR(std::stod(events[0][0]), runs[0].result.events[0].t, 1e-5);
  // Case 2 PID: the mass sticks; its position then is the next sample's.
  const auto case2 = EventRows(runs[2]);
  ASSERT_FALSE(case2.empty());
  EXPECT_EQ(case2[0][1], "stick");
  const double t = runs[2].result.events[0].t;
  const size_t k = static_cast<size_t>(std::floor(t / 0.001)) + 1;
  EXPECT_NEAR(std::stod(case2[0][2]), runs[2].rows[k].l_m, 1e-5);
}

TEST(Figures, EveryFigureIsDrawnByGnuplot) {
  const std::vector<paper::Run> runs = ShortPaperRuns("2");
  const std::vector<plot::FigureSpec> figures = PaperFigures(Pointers(runs));
  ASSERT_EQ(figures.size(), 7u);
  const fs::path dir = fs::temp_directory_path() / ("tra-figures-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const plot::FigureSpec& f : figures) {
    ASSERT_NO_THROW(plot::DrawFigure(f, dir.string())) << f.stem;
    EXPECT_GT(fs::file_size(dir / (f.stem + ".png")), 10000u) << f.stem;
    EXPECT_GT(fs::file_size(dir / (f.stem + ".svg")), 10000u) << f.stem;
    EXPECT_GE(f.width, 900);
    EXPECT_GE(f.height, 600);
  }
  fs::remove_all(dir);
  EXPECT_EQ(figures[0].stem, "fig4_case1_pid");
  EXPECT_EQ(figures[3].stem, "fig7_case2_aismc");
}

}  // namespace
}  // namespace tra::paper
