// The pareto figure's script: both quantities it draws (effort or TV(u), and
// RMSE) are non-negative, so no axis range reaches below zero, while every
// point and error bar stays inside the ranges; a point off the front carries
// its label. A constructed front with an end at zero cost, where padding the
// range would otherwise go negative, checks both.
#include "optimize/figures.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

namespace tra::optimize {
namespace {

struct Range {
  double lo, hi;
};

// Every "set AXISrange [lo:hi]" of the script, in order.
std::vector<Range> Ranges(const std::string& body, const std::string& axis) {
  std::vector<Range> out;
  const std::regex set("set " + axis + "range \\[([^:\\]]+):([^\\]]+)\\]");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), set); it != std::sregex_iterator(); ++it)
    out.push_back({std::stod((*it)[1].str()), std::stod((*it)[2].str())});
  return out;
}

FrontSeries ConstructedSeries() {
  FrontSeries s;
  s.label = "AISMC";
  s.color = "#c0392b";
  // The least-cost end at 120 with an RMSE of 31.6 deg, a knee far out, a start between.
  s.front = {{120, 31.6, 31.5, 31.7, ""},
             {15000, 1.03, 1.02, 1.04, ""},
             {135000, 1.008, 1.006, 1.009, "0 min_rmse (extra)"}};
  s.others = {{59500, 1.009, 1.008, 1.010, "1 knee: dominated by 2"}};
  s.start = {22700, 1.53, 1.52, 1.54, ""};
  s.start_label = "paper's gains";
  return s;
}

TEST(ParetoFigure, NoAxisOfTheFrontReachesBelowZeroAndEveryPointIsInside) {
  const FrontSeries s = ConstructedSeries();
  const plot::FigureSpec f = ParetoFigure({s}, "RMSE against TV(u)", "mean TV(u)");
  const auto xs = Ranges(f.body, "x"), ys = Ranges(f.body, "y");
  ASSERT_EQ(xs.size(), 2u) << "one x range per panel: " << f.body;
  ASSERT_EQ(ys.size(), 2u) << f.body;
  for (const Range& r : xs) EXPECT_GE(r.lo, 0.0) << f.body;
  for (const Range& r : ys) EXPECT_GE(r.lo, 0.0) << f.body;
  // Panel (a) holds every point and the ends of every error bar.
  std::vector<FrontPoint> all = s.front;
  all.insert(all.end(), s.others.begin(), s.others.end());
  all.push_back(s.start);
  for (const FrontPoint& p : all) {
    EXPECT_LE(xs[0].lo, p.effort);
    EXPECT_GE(xs[0].hi, p.effort);
    EXPECT_LE(ys[0].lo, p.seed_lo_deg);
    EXPECT_GE(ys[0].hi, p.seed_hi_deg);
  }
  // Padded from the least cost 120 by 4 % of the span: 120 - 5395 < 0, so from zero.
  EXPECT_EQ(xs[0].lo, 0.0);
  EXPECT_GT(xs[0].hi, 135000.0);
}

TEST(ParetoFigure, APointOffTheFrontAndTheExtraPointAreLabelledWithWhatTheyAre) {
  const plot::FigureSpec f = ParetoFigure({ConstructedSeries()}, "RMSE against TV(u)", "mean TV(u)");
  EXPECT_NE(f.data.find("\n59500,1.009,1 knee: dominated by 2\n"), std::string::npos) << f.data;
  EXPECT_NE(f.data.find("\n135000,1.008,0 min_rmse (extra)\n"), std::string::npos) << f.data;
  EXPECT_NE(f.body.find("$otherlabel0 using 1:2:3 with labels"), std::string::npos) << f.body;
  EXPECT_NE(f.body.find("$frontlabel0 using 1:2:3 with labels"), std::string::npos) << f.body;
  const std::string unlabelled = "\n120,31.6,";  // its data row only: an unlabelled point has no label row
  EXPECT_EQ(f.data.find(unlabelled), f.data.rfind(unlabelled)) << f.data;
}

}  // namespace
}  // namespace tra::optimize
