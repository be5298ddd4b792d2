// `tra worstcase` on a study whose worst case is known: the RMSE of the PID
// grows with the initial error |phi0 - phi_d| (no noise, the mass stuck), so
// the worst initial angle is the far bound of its range. Also the box of
// every distribution, the replay of the worst inputs and bad input.
#include "worstcase/worstcase.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>
#include <sstream>

#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include "support/cli_runner.hpp"
#include "support/process.hpp"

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
    "design_points = 16\n"
    "global_evals = 40\n"
    "polishes = 2\n"
    "local_evals = 20\n"
    "check_points = 16\n";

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
  // history.csv: one row per evaluation, the design first (the centre, 4 vertices, 16 Sobol points).
  std::stringstream history(Read(dir + "/wc/history.csv"));
  std::string line;
  std::getline(history, line);
  EXPECT_EQ(line, "eval,controller,phase,polish,sim.phi0_deg,plant.l,status,rmse_deg");
  long rows = 0;
  std::vector<std::string> phases;
  while (std::getline(history, line)) {
    ++rows;
    const size_t a = line.find(',', line.find(',') + 1) + 1;
    phases.push_back(line.substr(a, line.find(',', a) - a));
  }
  EXPECT_EQ(rows, pid["evaluations"].get<long>());
  ASSERT_GE(phases.size(), 21u);
  EXPECT_EQ(phases[0], "centre");
  for (size_t i = 1; i <= 4; ++i) EXPECT_EQ(phases[i], "vertex");
  for (size_t i = 5; i < 21; ++i) EXPECT_EQ(phases[i], "design");
  // The evidence and the headline: what was shown, never "the maximum".
  const auto& evidence = pid["evidence"];
  EXPECT_EQ(evidence["evaluations"].get<long>(), rows);
  EXPECT_EQ(evidence["vertices"].get<long>(), 4);
  EXPECT_EQ(evidence["design_points"].get<long>(), 16);
  EXPECT_EQ(evidence["polishes"].get<long>(), 2);
  EXPECT_EQ(evidence["check"]["points"].get<long>(), 16);
  EXPECT_EQ(evidence["check"]["worse_than_found"].get<long>(), 0);
  EXPECT_LE(evidence["check"]["largest"].get<double>(), pid["worst"].get<double>());
  const std::string headline = pid["headline"];
  EXPECT_EQ(headline.rfind("largest found ", 0), 0u) << headline;
  EXPECT_NE(headline.find("none of 16 space-filling check points is worse"), std::string::npos) << headline;
  EXPECT_EQ(summary["study_hash"].get<std::string>().size(), 16u);
  const std::string report = Read(dir + "/wc/report.md");
  EXPECT_NE(report.find("- PID: " + headline + "."), std::string::npos) << report;
  EXPECT_EQ(report.find("maximum of"), std::string::npos);
  EXPECT_NE(o.out.find("pid: " + headline), std::string::npos) << o.out;
  std::filesystem::remove_all(dir);
}

TEST(WorstcaseTest, BoxOfEachDistribution) {
  const std::string dir = Temp("box");
  std::ofstream(dir + "/study.ini") << "[uncertain]\nmass.m = uniform(2, 4)\nplant.l = normal(0.5, 0.01)\n"
                                       "mass.l_init = truncnormal(0, 0.1, -0.2, 0.3)\n"
                                       "sensor.noise_std_deg = lognormal(-2, 0.5)\n";
  const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--worstcase.global_evals=10",
                      "--worstcase.local_evals=0", "--worstcase.design_points=4", "--worstcase.max_vertices=0",
                      "--worstcase.check_points=4", "--sim.t_end=0.05", "--worstcase.sigma_bound=2"});
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string report = Read(dir + "/wc/report.md");
  EXPECT_NE(report.find("| `mass.m` | [2, 4] | support |"), std::string::npos) << report;
  EXPECT_NE(report.find("| `plant.l` | [0.48, 0.52] | mu -+ 2 sigma |"), std::string::npos);
  EXPECT_NE(report.find("| `mass.l_init` | [-0.2, 0.3] | support |"), std::string::npos);
  // exp(-3) = 0.0497871 and exp(-1) = 0.367879 to four significant digits.
  EXPECT_NE(report.find("| `sensor.noise_std_deg` | [0.04979, 0.3679] | exp(mu -+ 2 sigma) |"), std::string::npos)
      << report;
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
           "--worstcase.design_points=8", "--worstcase.check_points=8", "--worstcase.sigma_bound=2.5"});
  ASSERT_EQ(o.code, 0) << o.err;
  o = Tra({"montecarlo", "--report", dir + "/mc"});
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string report = Read(dir + "/mc/report.md");
  EXPECT_NE(report.find("## Worst case"), std::string::npos);
  EXPECT_NE(report.find("normal and lognormal ones within 2.5 sigma), by NLopt's GN_DIRECT_L"), std::string::npos) << report.substr(report.find("## Worst case"), 600);
  // The budget recorded: 1 centre + 2^2 vertices + 8 design + 10 global + 8 polishes x 0 + 8 check + 0.
  EXPECT_EQ(nlohmann::json::parse(Read(dir + "/mc/worstcase/summary.json"))["budget"].get<long>(), 31);

  // The same search at a larger budget in worstcase/double: the report shows how far the largest found moved.
  const std::vector<std::string> twice = {"worstcase", dir + "/study.ini", "--out", dir + "/mc/worstcase/double",
                                          "--sim.t_end=0.1", "--worstcase.global_evals=20", "--worstcase.local_evals=0",
                                          "--worstcase.design_points=16", "--worstcase.check_points=16",
                                          "--worstcase.sigma_bound=2.5"};
  o = Tra(twice);
  ASSERT_EQ(o.code, 0) << o.err;
  const auto once_json = nlohmann::json::parse(Read(dir + "/mc/worstcase/summary.json"));
  const auto twice_json = nlohmann::json::parse(Read(dir + "/mc/worstcase/double/summary.json"));
  EXPECT_EQ(twice_json["budget"].get<long>(), 57);  // 1 + 4 + 16 + 20 + 16
  o = Tra({"montecarlo", "--report", dir + "/mc", "--no-figures"});
  ASSERT_EQ(o.code, 0) << o.err;
  std::string md = Read(dir + "/mc/report.md");
  EXPECT_NE(md.find("with a budget of 57 evaluations per controller against 31 (x1.84"), std::string::npos) << md;
  const double a = once_json["controllers"]["pid"]["worst"].get<double>();
  const double b = twice_json["controllers"]["pid"]["worst"].get<double>();
  const std::string verdict = std::fabs(b - a) <= 0.01 * std::fabs(a) ? "holds" : "moved";
  EXPECT_NE(md.find("| " + std::to_string(twice_json["controllers"]["pid"]["evaluations"].get<long>()) + " |"),
            std::string::npos);
  EXPECT_NE(md.find("% | " + verdict), std::string::npos) << md.substr(md.find("At a larger budget"), 800);
  EXPECT_NE(md.find("**Worst case found**"), std::string::npos);

  // A search at the same budget is refused as the larger one, the report still made.
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/mc/worstcase/double", "--sim.t_end=0.1",
           "--worstcase.global_evals=10", "--worstcase.local_evals=0", "--worstcase.design_points=8",
           "--worstcase.check_points=8", "--worstcase.sigma_bound=2.5"});
  ASSERT_EQ(o.code, 0) << o.err;
  o = Tra({"montecarlo", "--report", dir + "/mc", "--no-figures"});
  ASSERT_EQ(o.code, 0) << o.err;
  md = Read(dir + "/mc/report.md");
  EXPECT_EQ(md.find("At a larger budget"), std::string::npos);
  EXPECT_NE(md.find("`worstcase/double/` is not reported: its evaluation budget (31 per controller) is not larger"),
            std::string::npos);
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
  // exp(709 + 3) overflows: a box with an infinite bound is refused before any run.
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--uncertain.mass.friction=none",
           "--uncertain.sensor.noise_std_deg=lognormal(709, 1)"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("uncertain.sensor.noise_std_deg = lognormal(709, 1) gives the box [4.0917e+306, inf]"),
            std::string::npos)
      << o.err;
  EXPECT_EQ(o.err.find("tra worstcase: error: tra worstcase"), std::string::npos) << o.err;
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--uncertain.mass.friction=none",
           "--uncertain.mass.m=uniform(2, 4)", "--mc.shard=1/2"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("mc.shard: tra worstcase is one search and has no shards"), std::string::npos) << o.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/wc"));
  std::filesystem::remove_all(dir);
}

// Every file of a folder with its bytes, the lock file aside.
std::map<std::string, std::string> Files(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().filename() != ".tra.lock") files[entry.path().filename().string()] = Read(entry.path().string());
  return files;
}

TEST(WorstcaseTest, TheThreadCountDoesNotChangeTheResult) {
  const std::string dir = Temp("threads");
  std::ofstream(dir + "/study.ini") << kStudy;
  for (const char* threads : {"1", "3"}) {
    const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc" + threads,
                        std::string("--worstcase.threads=") + threads});
    ASSERT_EQ(o.code, 0) << o.err;
  }
  EXPECT_EQ(Read(dir + "/wc1/history.csv"), Read(dir + "/wc3/history.csv"));
  EXPECT_EQ(Read(dir + "/wc1/worst_pid.ini"), Read(dir + "/wc3/worst_pid.ini"));
  const auto one = nlohmann::json::parse(Read(dir + "/wc1/summary.json"));
  const auto three = nlohmann::json::parse(Read(dir + "/wc3/summary.json"));
  EXPECT_EQ(one["controllers"], three["controllers"]);
  EXPECT_EQ(one["threads"].get<int>(), 1);
  EXPECT_EQ(three["threads"].get<int>(), 3);
  std::filesystem::remove_all(dir);
}

// A box in which nothing can be simulated: exit 2 naming the inputs and their
// ranges, no crash, and the earlier result in the folder left as it was.
TEST(WorstcaseTest, ABoxWithNoValidPointExitsWithTwoAndKeepsTheEarlierResult) {
  const std::string dir = Temp("invalid");
  std::ofstream(dir + "/study.ini") << kStudy;
  auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto before = Files(dir + "/wc");
  ASSERT_EQ(before.size(), 4u);  // history.csv, report.md, summary.json, worst_pid.ini
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--uncertain.mass.m=uniform(-5, -1)"});
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("no run over the box of the uncertain inputs completes for controller pid"), std::string::npos)
      << o.err;
  EXPECT_NE(o.err.find("mass.m must be >= 0, is -3"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("mass.m in [-5, -1] (support)"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("sim.phi0_deg in [-20, -6] (support)"), std::string::npos) << o.err;
  EXPECT_EQ(Files(dir + "/wc"), before);
  std::filesystem::remove_all(dir);
}

// --compare takes regular files only: a device or a FIFO is refused at once
// (not read for ever, not waited on), before the search.
TEST(WorstcaseTest, CompareRefusesADeviceAndAFifo) {
  const std::string dir = Temp("compare");
  std::ofstream(dir + "/study.ini") << kStudy;
  auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--compare", "/dev/zero"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--compare: /dev/zero: is a device, not a runs.csv"), std::string::npos) << o.err;
  const std::string fifo = dir + "/runs.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--compare", fifo});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("is a FIFO (a named pipe), not a runs.csv"), std::string::npos) << o.err;
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--compare", dir + "/study.ini"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("header does not match the study"), std::string::npos) << o.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/wc/summary.json"));
  std::filesystem::remove_all(dir);
}

// The compared folder is taken for reading: refused while another run writes into it.
TEST(WorstcaseTest, CompareRefusesAFolderBeingWritten) {
  const std::string dir = Temp("busy");
  const std::string study = kStudy;
  std::ofstream(dir + "/study.ini") << study.substr(0, study.find("[worstcase]"));  // not read by tra montecarlo
  const pid_t writer = tra::testing::Spawn({TRA_EXECUTABLE, "montecarlo", dir + "/study.ini", "--mc.runs=100000000",
                                            "--mc.threads=1", "--no-progress", "--no-report", "--out", dir + "/mc"},
                                           {}, dir + "/mc.out", dir + "/mc.err", true);
  ASSERT_GT(writer, 0);
  int status = 0;
  for (int i = 0; i < 600 && !std::filesystem::exists(dir + "/mc/.tra.lock"); ++i) {
    ASSERT_EQ(::waitpid(writer, &status, WNOHANG), 0) << Read(dir + "/mc.err");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--compare", dir + "/mc"});
  ::kill(-writer, SIGKILL);
  tra::testing::Wait(writer);
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--compare: " + dir + "/mc: being written by another tra run (pid " + std::to_string(writer)),
            std::string::npos)
      << o.err;
  std::filesystem::remove_all(dir);
}

// The outputs are one set: when one of them cannot be put in place, no
// summary.json is left to describe a mix of old and new files.
TEST(WorstcaseTest, AFailedWriteLeavesNoSummaryOfAMixedSet) {
  const std::string dir = Temp("mixed");
  std::ofstream(dir + "/study.ini") << kStudy;
  auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc"});
  ASSERT_EQ(o.code, 0) << o.err;
  // worst_pid.ini becomes a folder that holds a file: renaming onto it fails.
  std::filesystem::remove(dir + "/wc/worst_pid.ini");
  std::filesystem::create_directories(dir + "/wc/worst_pid.ini");
  std::ofstream(dir + "/wc/worst_pid.ini/keep") << "x";
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--worstcase.seed=2"});
  EXPECT_NE(o.code, 0);
  EXPECT_FALSE(std::filesystem::exists(dir + "/wc/summary.json"));
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/wc"))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  std::filesystem::remove_all(dir);
}

// Progress on stderr: not a terminal here, so a line at each interval, never a redrawn one.
TEST(WorstcaseTest, ProgressGoesToAFileAsLines) {
  const std::string dir = Temp("progress");
  std::ofstream(dir + "/study.ini") << kStudy;
  const pid_t pid = tra::testing::Spawn({TRA_EXECUTABLE, "worstcase", dir + "/study.ini", "--worstcase.threads=1",
                                         "--out", dir + "/wc"},
                                        {"TRA_PROGRESS_INTERVAL_S=0.01"}, dir + "/out.txt", dir + "/err.txt");
  ASSERT_GT(pid, 0);
  ASSERT_EQ(tra::testing::Wait(pid), 0) << Read(dir + "/err.txt");
  const std::string err = Read(dir + "/err.txt");
  EXPECT_NE(err.find("tra worstcase: ["), std::string::npos) << err;
  EXPECT_NE(err.find("evaluations/s  ETA"), std::string::npos) << err;
  EXPECT_NE(err.find("  pid global, largest "), std::string::npos) << err;
  EXPECT_EQ(err.find('\r'), std::string::npos) << "a terminal's line in a file";
  std::filesystem::remove_all(dir);
}

// The committed robustness study at the search's defaults: for both
// controllers a case at least as bad as every point of the check, and above
// the 50 deg that a grid over the box's corners reaches.
TEST(WorstcaseTest, TheRobustnessStudyAtTheDefaults) {
  const std::string dir = Temp("robustness");
  const auto o = Tra({"worstcase", std::string(TRA_SOURCE_DIR) + "/studies/robustness.ini", "--out", dir + "/wc",
                      "--worstcase.threads=2"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto summary = nlohmann::json::parse(Read(dir + "/wc/summary.json"));
  for (const char* c : {"pid", "aismc"}) {
    SCOPED_TRACE(c);
    const auto& r = summary["controllers"][c];
    EXPECT_EQ(r["evidence"]["vertices"].get<long>(), 256);
    EXPECT_EQ(r["evidence"]["check"]["points"].get<long>(), 512);
    EXPECT_EQ(r["evidence"]["check"]["worse_than_found"].get<long>(), 0);
    EXPECT_GE(r["worst"].get<double>(), r["evidence"]["check"]["largest"].get<double>());
    EXPECT_GT(r["worst"].get<double>(), 50.0);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tra::worstcase
