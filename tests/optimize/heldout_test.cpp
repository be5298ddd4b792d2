// The run-by-run comparison of gain sets on one held-out Monte Carlo set:
// known answers for the paired difference, its bootstrap interval and the
// exact McNemar test, runs.csv files that do not pair refused with the file,
// line and rule, and the README's rule for the gain set to take following
// the numbers it states.
#include "optimize/heldout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "base/errors.hpp"
#include "optimize/readme.hpp"
#include "support/scratch_dir.hpp"

namespace tra::optimize {
namespace {

using tra::testing::ScratchDirTest;

std::vector<HeldOutRun> Runs(const std::vector<double>& rmse, const std::vector<bool>& failed = {}) {
  std::vector<HeldOutRun> out;
  for (size_t i = 0; i < rmse.size(); ++i) out.push_back({rmse[i], failed.empty() ? false : bool(failed[i])});
  return out;
}

TEST(HeldOutTest, AConstantDifferenceHasItselfAsMeanAndInterval) {
  const auto base = Runs({1.0, 2.0, 5.0, 0.5, 3.0});
  const auto set = Runs({0.75, 1.75, 4.75, 0.25, 2.75});
  const PairedComparison p = ComparePaired(base, set, 1);
  EXPECT_EQ(p.pairs, 5);
  EXPECT_DOUBLE_EQ(p.mean_diff, -0.25);
  EXPECT_DOUBLE_EQ(p.lo, -0.25);
  EXPECT_DOUBLE_EQ(p.hi, -0.25);
  EXPECT_EQ(p.better, 5);
  EXPECT_EQ(p.worse, 0);
}

// d ~ N(mu, sigma^2), n = 4000: the bootstrap interval of the mean is
// mean -+ 1.96 sigma / sqrt(n) within a few per cent of its width, and holds mu.
TEST(HeldOutTest, TheBootstrapIntervalOfALargeSampleIsTheNormalOne) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> d(-0.3, 2.0);
  std::vector<double> base, set;
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double b = 10 + 3 * std::sin(i), x = d(rng);
    base.push_back(b);
    set.push_back(b + x);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n, sd = std::sqrt((sum2 - n * mean * mean) / (n - 1));
  const PairedComparison p = ComparePaired(Runs(base), Runs(set), 11);
  EXPECT_NEAR(p.mean_diff, mean, 1e-12);
  const double half = 1.96 * sd / std::sqrt(double(n));
  EXPECT_NEAR(p.lo, mean - half, 0.06 * half);
  EXPECT_NEAR(p.hi, mean + half, 0.06 * half);
  EXPECT_LT(p.lo, -0.3);
  EXPECT_GT(p.hi, -0.3);
}

TEST(HeldOutTest, RunsThatDidNotCompleteArePairedOutAndCountAsFailed) {
  const double nan = std::nan("");
  const auto base = Runs({1.0, nan, 2.0, 3.0}, {false, true, false, true});
  const auto set = Runs({2.0, 1.0, nan, 1.0}, {false, false, true, false});
  const PairedComparison p = ComparePaired(base, set, 1);
  EXPECT_EQ(p.pairs, 2);  // runs 0 and 3
  EXPECT_DOUBLE_EQ(p.mean_diff, (1.0 - 2.0) / 2);
  EXPECT_EQ(p.fail_only_set, 1);   // run 2
  EXPECT_EQ(p.fail_only_base, 2);  // runs 1 and 3
}

TEST(HeldOutTest, McNemarExactIsTheTwoSidedBinomialTail) {
  EXPECT_DOUBLE_EQ(McNemarExact(0, 0), 1.0);
  EXPECT_NEAR(McNemarExact(0, 6), 2 * std::pow(0.5, 6), 1e-14);  // 0.03125
  EXPECT_NEAR(McNemarExact(6, 0), 0.03125, 1e-14);
  EXPECT_NEAR(McNemarExact(3, 3), 1.0, 1e-12);
  // b = 1, c = 9: 2 (1 + 10) / 1024.
  EXPECT_NEAR(McNemarExact(1, 9), 22.0 / 1024, 1e-14);
  // A large, balanced-ish count stays finite and in (0, 1].
  const double p = McNemarExact(480, 520);
  EXPECT_GT(p, 0.2);
  EXPECT_LE(p, 1.0);
}

class HeldOutFilesTest : public ScratchDirTest {
 protected:
  // A runs.csv with two controllers; `shift` moves one sample's input.
  std::string Study(const std::string& name, const std::vector<double>& pid, const std::vector<double>& aismc,
                    int moved_run = -1) {
    std::filesystem::create_directories(dir_ / name);
    std::ostringstream csv;
    csv << "run,controller,seed,mass.m,status,failed,rmse_deg,effort\n";
    for (size_t i = 0; i < pid.size(); ++i) {
      const std::string m = std::to_string(2.0 + 0.01 * double(i) + (int(i) == moved_run ? 0.5 : 0.0));
      csv << i << ",pid," << 100 + i << "," << m << ",ok," << (pid[i] > 20 ? 1 : 0) << "," << pid[i] << ",1\n";
      csv << i << ",aismc," << 100 + i << "," << m << ",ok," << (aismc[i] > 20 ? 1 : 0) << "," << aismc[i] << ",1\n";
    }
    std::ofstream((dir_ / name / "runs.csv").string()) << csv.str();
    return (dir_ / name).string();
  }
};

TEST_F(HeldOutFilesTest, EachSetAgainstTheFirstPerController) {
  const std::string base = Study("paper", {1, 2, 3, 25}, {1, 1, 1, 1});
  const std::string tuned = Study("tuned", {0.5, 1.5, 2.5, 3}, {2, 2, 2, 25});
  const nlohmann::json j = CompareHeldOut({base, tuned}, {"paper", "tuned"}, {"paper's gains", "tuned gains"});
  EXPECT_EQ(j["baseline"], "paper");
  EXPECT_EQ(j["baseline_title"], "paper's gains");
  ASSERT_EQ(j["sets"].size(), 1u);
  const auto& pid = j["sets"][0]["controllers"]["pid"];
  EXPECT_EQ(pid["pairs"], 4);
  EXPECT_DOUBLE_EQ(pid["rmse_diff_mean_deg"].get<double>(), (-0.5 - 0.5 - 0.5 - 22) / 4);
  EXPECT_EQ(pid["fail_only_baseline"], 1);
  EXPECT_EQ(pid["fail_only_set"], 0);
  const auto& aismc = j["sets"][0]["controllers"]["aismc"];
  EXPECT_DOUBLE_EQ(aismc["rmse_diff_mean_deg"].get<double>(), (1 + 1 + 1 + 24) / 4.0);
  EXPECT_FALSE(aismc["rmse_improved"].get<bool>());
  EXPECT_EQ(aismc["fail_only_set"], 1);
}

TEST_F(HeldOutFilesTest, FoldersOfOtherSamplesAreRefusedWithFileAndLine) {
  const std::string base = Study("paper", {1, 2, 3}, {1, 1, 1});
  const std::string other = Study("other", {1, 2, 3}, {1, 1, 1}, 1);
  try {
    CompareHeldOut({base, other}, {"paper", "other"}, {"a", "b"});
    FAIL() << "accepted another sample set";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(other + "/runs.csv:4: run 1 is not the sample of " + base + "/runs.csv:4"),
              std::string::npos)
        << e.what();
  }
  const std::string shorter = Study("short", {1, 2}, {1, 1});
  EXPECT_THROW(CompareHeldOut({base, shorter}, {"paper", "short"}, {"a", "b"}), UsageError);
  std::filesystem::create_directories(dir_ / "bad");
  Write("bad/runs.csv", "run,controller,seed,status,failed,rmse_deg\n0,pid,1,ok,0\n");
  try {
    ReadHeldOutRuns((dir_ / "bad").string());
    FAIL() << "accepted a short line";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("bad/runs.csv:2: has 5 fields, the header 6"), std::string::npos) << e.what();
  }
  Write("bad/runs.csv", "run,controller,status\n");
  EXPECT_THROW(ReadHeldOutRuns((dir_ / "bad").string()), UsageError);
  EXPECT_THROW(ReadHeldOutRuns((dir_ / "nowhere").string()), UsageError);
}

// The README takes a gain set over the baseline only when the numbers it
// prints say so: an interval below zero, no more loss of control, TV(u) at
// most twice the baseline's; otherwise it keeps the baseline and says why.
HeldOutSummaryDoc Summary(const std::string& title, double p50, double tv) {
  nlohmann::json c = {{"metrics",
                       {{"rmse_deg", {{"mean", p50}, {"p50", p50}, {"p95", p50}}},
                        {"tv_u", {{"mean", tv}}},
                        {"effort", {{"mean", 1.0}}}}},
                      {"failure", {{"probability", 0.1}, {"wilson95", {0.05, 0.2}}}}};
  const nlohmann::json j = {{"title", title},
                            {"runs", 4},
                            {"study", {{"study_file", "s.ini"}, {"seed", 7}, {"sampling", "sobol"}, {"fail_if", {"x > 1"}}}},
                            {"controllers", {{"pid", c}, {"aismc", c}}}};
  return j.get<HeldOutSummaryDoc>();
}

TEST_F(HeldOutFilesTest, TheReadmeTakesASetOnlyWhenItsIntervalExcludesZero) {
  const std::string base = Study("paper", {2, 2, 2, 2}, {2, 2, 2, 2});
  // PID: lower in every run; AISMC: lower on average but not in every run.
  const std::string tuned = Study("tuned", {1.25, 1.25, 1.25, 1.25}, {0.1, 3.5, 0.1, 3.0});
  ReadmeInputs in;
  in.heldout = {{"paper", Summary("paper's gains", 2, 100)}, {"tuned", Summary("tuned gains", 1.2, 150)}};
  in.heldout_paired = CompareHeldOut({base, tuned}, {"paper", "tuned"}, {"paper's gains", "tuned gains"});
  std::ifstream pareto(std::string(TRA_SOURCE_DIR) + "/reports/optimisation/pareto.json");
  in.pareto = nlohmann::json::parse(pareto).get<ParetoDoc>();  // the rest of the README, from the committed fronts
  const PairedComparison& aismc = in.heldout_paired->sets[0].controllers.at("aismc");
  ASSERT_LE(aismc.lo, 0);
  ASSERT_GE(aismc.hi, 0) << "the AISMC's interval must straddle zero here";
  const std::string md = OptimisationReadme(in);
  EXPECT_NE(md.find("- **PID: take the tuned gains**: against the paper's gains, run by run on the 4 held-out runs, "
                    "RMSE -0.750 deg [-0.750, -0.750]"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- **AISMC: take the paper's gains**: no other gain set improves on them"), std::string::npos) << md;
  EXPECT_NE(md.find("Not taken: the tuned gains: its RMSE change"), std::string::npos) << md;

  // The same PID improvement with 3x the baseline's TV(u): refused for chattering.
  in.heldout[1].second.controllers["pid"].tv_mean = 300;
  const std::string md2 = OptimisationReadme(in);
  EXPECT_NE(md2.find("- **PID: take the paper's gains**"), std::string::npos) << md2;
  EXPECT_NE(md2.find("its mean TV(u) is 3.00 x the paper's gains' (chattering)"), std::string::npos) << md2;
}

}  // namespace
}  // namespace tra::optimize
