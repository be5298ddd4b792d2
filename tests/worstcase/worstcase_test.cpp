// `tra worstcase` on a study whose worst case is known: the RMSE of the PID
// grows with the initial error |phi0 - phi_d| (no noise, the mass stuck), so
// the worst initial angle is the far bound of its range. Also the box of
// every distribution, the replay of the worst inputs and bad input.
#include "worstcase/worstcase.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"

namespace tra::worstcase {
namespace {

using tra::testing::Tra;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string Temp(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/tra_wc_" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

const char* kStudy =
    "[sim]\n"
    "t_end = 1\n"
    "[sensor]\n"
    "noise_std_deg = 0\n"
    "[mass]\n"
    "mu_s = 0.5\n"
    "mu_k = 0.5\n"
    "[mc]\n"
    "controllers = pid\n"
    "[uncertain]\n"
    "sim.phi0_deg = uniform(-20, -6)\n"
    "plant.l = normal(0.5, 0.001)\n"
    "[worstcase]\n"
    "global_evals = 40\n"
    "local_evals = 20\n";

TEST(WorstcaseTest, FindsTheWorstCaseOnTheBound) {
  const std::string dir = Temp("bound");
  std::ofstream(dir + "/study.ini") << kStudy;
  const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--worstcase.samples=8"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto summary = nlohmann::json::parse(Read(dir + "/wc/summary.json"));
  const auto& pid = summary["controllers"]["pid"];
  EXPECT_NEAR(pid["inputs"]["sim.phi0_deg"].get<double>(), -20.0, 1e-3);
  EXPECT_GT(pid["worst"].get<double>(), pid["nominal"].get<double>());
  EXPECT_GE(pid["worst"].get<double>(), pid["worst_sample"]["value"].get<double>());
  // The worst inputs replay through tra simulate to the same RMSE.
  const auto sim = Tra({"simulate", dir + "/wc/worst_pid.ini", "--out", dir + "/replay"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto replay = nlohmann::json::parse(Read(dir + "/replay/summary.json"));
  EXPECT_DOUBLE_EQ(replay["metrics"]["rmse_deg"].get<double>(), pid["worst"].get<double>());
  // history.csv: one row per evaluation, the global phase first.
  std::stringstream history(Read(dir + "/wc/history.csv"));
  std::string line;
  std::getline(history, line);
  EXPECT_EQ(line, "eval,controller,phase,sim.phi0_deg,plant.l,status,rmse_deg");
  long rows = 0;
  while (std::getline(history, line)) ++rows;
  EXPECT_EQ(rows, pid["evaluations"].get<long>());
  std::filesystem::remove_all(dir);
}

TEST(WorstcaseTest, BoxOfEachDistribution) {
  const std::string dir = Temp("box");
  std::ofstream(dir + "/study.ini") << "[uncertain]\nmass.m = uniform(2, 4)\nplant.l = normal(0.5, 0.01)\n"
                                       "mass.l_init = truncnormal(0, 0.1, -0.2, 0.3)\n"
                                       "sensor.noise_std_deg = lognormal(-2, 0.5)\n";
  const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--worstcase.global_evals=10",
                      "--worstcase.local_evals=0", "--sim.t_end=0.05", "--worstcase.sigma_bound=2"});
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string report = Read(dir + "/wc/report.md");
  EXPECT_NE(report.find("| `mass.m` | [2, 4] | support |"), std::string::npos) << report;
  EXPECT_NE(report.find("| `plant.l` | [0.48, 0.52] | mu -+ 2 sigma |"), std::string::npos);
  EXPECT_NE(report.find("| `mass.l_init` | [-0.2, 0.3] | support |"), std::string::npos);
  EXPECT_NE(report.find("| `sensor.noise_std_deg` | [" + FormatDouble(std::exp(-3.0)) + ", " +
                        FormatDouble(std::exp(-1.0)) + "]"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

// The Monte Carlo report of a study reads its worst case from DIR/worstcase:
// the search's settings as they were, the worst case beside the worst sample.
TEST(WorstcaseTest, TheMonteCarloReportShowsTheWorstCase) {
  const std::string dir = Temp("report");
  // Without its [worstcase] section, which tra montecarlo does not read.
  const std::string study = kStudy;
  std::ofstream(dir + "/study.ini") << study.substr(0, study.find("[worstcase]"));
  auto o = Tra({"montecarlo", dir + "/study.ini", "--out", dir + "/mc", "--mc.runs=8", "--sim.t_end=0.1",
                "--no-report", "--no-progress"});
  ASSERT_EQ(o.code, 0) << o.err;
  o = Tra({"worstcase", dir + "/study.ini", "--compare", dir + "/mc", "--out", dir + "/mc/worstcase",
           "--sim.t_end=0.1", "--worstcase.global_evals=10", "--worstcase.local_evals=0",
           "--worstcase.sigma_bound=2.5"});
  ASSERT_EQ(o.code, 0) << o.err;
  o = Tra({"montecarlo", "--report", dir + "/mc"});
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string report = Read(dir + "/mc/report.md");
  EXPECT_NE(report.find("## Worst case"), std::string::npos);
  EXPECT_NE(report.find("normal and lognormal ones within 2.5 sigma), by NLopt's GN_DIRECT_L"), std::string::npos)
      << report.substr(report.find("## Worst case"), 600);
  std::filesystem::remove_all(dir);
}

TEST(WorstcaseTest, BadInputExitsWithTwo) {
  const std::string dir = Temp("bad");
  std::ofstream(dir + "/study.ini") << "[uncertain]\nmass.friction = choice(coulomb, paper)\n";
  auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("is a choice"), std::string::npos) << o.err;
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--worstcase.metric=speed"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("worstcase.metric must name a metric"), std::string::npos) << o.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tra::worstcase
