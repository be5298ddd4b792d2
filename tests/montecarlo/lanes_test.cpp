// `tra montecarlo` with its runs in lanes (sim.lanes, src/sim/lanes): the
// study's files byte for byte those of one run at a time, on the committed
// robustness study, on a stick-slip study with many mass events and on the
// paper's Case 2, with any thread count, and across a resume that changes
// the lanes.
#include <gtest/gtest.h>

#include "helpers.hpp"

namespace tra::montecarlo {
namespace {

using namespace tra::montecarlo::testing;

void ExpectSameStudy(const std::string& a, const std::string& b) {
  EXPECT_EQ(ReadText(a + "/runs.csv"), ReadText(b + "/runs.csv"));
  EXPECT_EQ(SummaryWithoutPerformance(a), SummaryWithoutPerformance(b));
  EXPECT_EQ(ReadText(a + "/envelope.csv"), ReadText(b + "/envelope.csv"));
  EXPECT_EQ(ReadText(a + "/study.ini"), ReadText(b + "/study.ini"));
}

int Lanes(const std::string& dir) {
  return nlohmann::json::parse(ReadText(dir + "/summary.json"))["performance"]["lanes"].get<int>();
}

// Runs `study` (a file) with one run at a time and with the other numbers of lanes `others` (auto on 2
// threads); expects the same files.
void ExpectLanesChangeNothing(const TempDir& tmp, const std::string& study, std::vector<std::string> extra,
                              const std::vector<std::string>& others = {"auto", "2", "4", "8"}) {
  std::vector<std::string> base = {"montecarlo", study, "--no-report", "--no-progress"};
  base.insert(base.end(), extra.begin(), extra.end());
  auto run = [&](const std::string& lanes, const std::string& threads) {
    const std::string out = tmp / ("lanes_" + lanes + "_t" + threads);
    std::vector<std::string> args = base;
    args.insert(args.end(), {"--sim.lanes=" + lanes, "--mc.threads=" + threads, "--out", out});
    const Outcome o = Tra(args);
    EXPECT_EQ(o.code, 0) << o.err;
    return out;
  };
  const std::string one = run("1", "1");
  EXPECT_EQ(Lanes(one), 1);
  for (const std::string& lanes : others) {
    SCOPED_TRACE(lanes);
    const std::string out = run(lanes, lanes == "auto" ? "2" : "1");
    ExpectSameStudy(one, out);
    if (lanes != "auto") {
      EXPECT_EQ(Lanes(out), std::stoi(lanes));
    }
  }
}

// Stick-slip all along: the cosine reference tilts the wing past the break-away angle both ways every
// half period, and the mass sticks again as it swings back: 46 transitions in the nominal 10 s run, over
// 10 per run on average.
const char* kStickSlipStudy = R"(
[reference]
type = cosine
amplitude_deg = 10
omega = 8

[mass]
l_init = 0
mu_s = 0.15
mu_k = 0.12

[mc]
runs = 48
seed = 5

[uncertain]
mass.mu_s = uniform(0.14, 0.16)
mass.mu_k = uniform(0.10, 0.13)
reference.omega = uniform(7, 9)
)";

TEST(MontecarloLanes, ManyMassEvents) {
  TempDir tmp;
  WriteText(tmp / "study.ini", kStickSlipStudy);
  ExpectLanesChangeNothing(tmp, tmp / "study.ini", {});
  std::vector<std::string> header;
  const auto rows = CsvRows(tmp / "lanes_1_t1/runs.csv", &header);
  const size_t events = Column(header, "mass_events");
  double total = 0;
  for (const auto& r : rows) total += std::stod(r[events]);
  EXPECT_GT(total / static_cast<double>(rows.size()), 10.0);
}

TEST(MontecarloLanes, Case2) {
  TempDir tmp;
  ExpectLanesChangeNothing(tmp, std::string(TRA_SOURCE_DIR) + "/studies/case2.ini",
                           {"--mc.runs=40", "--uncertain.mass.mu_k=uniform(0.04, 0.12)",
                            "--uncertain.actuator.u_max=uniform(15, 30)"});
}

// The committed study at its size (4096 samples, requirements, loss of control), with the lanes of auto.
TEST(MontecarloLanes, RobustnessStudy) {
  TempDir tmp;
  ExpectLanesChangeNothing(tmp, std::string(TRA_SOURCE_DIR) + "/studies/robustness.ini", {}, {"auto"});
}

// An interrupted study resumed with other lanes and threads: the files of the uninterrupted one.
TEST(MontecarloLanes, ResumeWithOtherLanes) {
  TempDir tmp;
  WriteText(tmp / "study.ini", kStickSlipStudy);
  const std::string whole = tmp / "whole", cut = tmp / "cut";
  ASSERT_EQ(Tra({"montecarlo", tmp / "study.ini", "--sim.lanes=1", "--out", whole, "--no-report", "--no-progress"}).code, 0);
  const Outcome first = Tra({"montecarlo", tmp / "study.ini", "--sim.lanes=8", "--interrupt-after=29", "--out", cut,
                             "--no-report", "--no-progress"});
  ASSERT_EQ(first.code, 130) << first.err;
  const Outcome last =
      Tra({"montecarlo", "--resume", cut, "--sim.lanes=2", "--mc.threads=2", "--no-report", "--no-progress"});
  ASSERT_EQ(last.code, 0) << last.err;
  ExpectSameStudy(whole, cut);
}

}  // namespace
}  // namespace tra::montecarlo
