// Progress lines (src/base/progress.cpp).
#include "base/progress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <thread>

namespace tra {
namespace {

TEST(Progress, OffForAStreamThatIsNotStderr) {
  std::ostringstream err;
  EXPECT_EQ(Progress::Auto(err, Progress::Mode::kLines), Progress::Mode::kOff);
  Progress p(err, Progress::Auto(err), "x", 10, "runs");
  p.Update(5);
  p.Finish();
  EXPECT_EQ(err.str(), "");
}

TEST(Progress, LineModeWritesAtMostOneLinePerInterval) {
  std::ostringstream err;
  {
    Progress p(err, Progress::Mode::kLines, "tra test", 100, "runs", 0, 0.05);
    p.Update(1);  // before the first interval: nothing yet
    EXPECT_EQ(err.str(), "");
    std::this_thread::sleep_for(std::chrono::milliseconds(80));
    p.Update(40, "detail");
    p.Update(41);  // within the interval of the line just written
  }
  const std::string s = err.str();
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1) << s;
  EXPECT_NE(s.find("tra test: ["), std::string::npos) << s;
  EXPECT_NE(s.find("40/100 runs"), std::string::npos) << s;
  EXPECT_NE(s.find("ETA"), std::string::npos) << s;
  EXPECT_NE(s.find("detail"), std::string::npos) << s;
}

TEST(Progress, TerminalModeRedrawsInPlaceAndEndsTheLine) {
  std::ostringstream err;
  {
    Progress p(err, Progress::Mode::kTerminal, "t", 0, "evaluations");
    p.Update(3, "best J 1");
  }
  const std::string s = err.str();
  EXPECT_EQ(s.front(), '\r');
  EXPECT_EQ(s.back(), '\n');
  EXPECT_NE(s.find("3 evaluations"), std::string::npos) << s;
}

TEST(Progress, Durations) {
  EXPECT_EQ(FormatDuration(42.4), "42s");
  EXPECT_EQ(FormatDuration(185), "3m05s");
  EXPECT_EQ(FormatDuration(3720), "1h02m");
  EXPECT_EQ(FormatDuration(-1), "?");
}

}  // namespace
}  // namespace tra
