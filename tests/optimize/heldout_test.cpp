// The run-by-run comparison of gain sets on one held-out Monte Carlo set:
// known answers for the paired difference, its bootstrap interval and the
// non-inferiority bound on loss of control, runs.csv files that do not pair refused with the file,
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
#include "montecarlo/stats.hpp"
#include "optimize/heldout_set.hpp"
#include "optimize/readme.hpp"
#include "support/scratch_dir.hpp"

namespace tra::optimize {
namespace {

using tra::testing::ScratchDirTest;

std::vector<HeldOutRun> Runs(const std::vector<double>& rmse, const std::vector<bool>& failed = {}) {
  std::vector<HeldOutRun> out;
  for (size_t i = 0; i < rmse.size(); ++i) {
    const bool f = failed.empty() ? false : bool(failed[i]);
    HeldOutRun r{rmse[i], f, f};
    r.sample = i;  // each run its own sample: an independent bootstrap weight
    out.push_back(r);
  }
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

// The non-inferiority bound of p(set) - p(base) on matched pairs, against
// values worked by hand from the Agresti-Min interval: b' = b + 1/2,
// c' = c + 1/2, n' = n + 2, upper = (b' - c') / n' + 1.645 sqrt(b' + c' - (b' - c')^2 / n') / n'.
TEST(HeldOutTest, LossOfControlNonInferiorityBoundsThePairedDifference) {
  // 5 runs lost with the new gains only, none with the baseline only, of 40:
  // the exact McNemar test cannot reject (p = 2 / 2^5 = 0.0625), yet the
  // difference may be as large as 21 points: not shown non-inferior.
  const LossOfControlBound few = LossOfControlNonInferiority(5, 0, 40);
  EXPECT_DOUBLE_EQ(few.diff, 0.125);
  EXPECT_NEAR(few.upper, 0.21009474681194917, 1e-12);
  EXPECT_NEAR(few.detectable, 0.14859529448447462, 1e-12);
  EXPECT_FALSE(few.non_inferior);
  // The same 5 of 512: the bound is 1.75 points, below the 2-point margin.
  const LossOfControlBound many = LossOfControlNonInferiority(5, 0, 512);
  EXPECT_NEAR(many.upper, 0.017534413217117767, 1e-12);
  EXPECT_TRUE(many.non_inferior);
  // Balanced discordant pairs: no difference, a tight bound.
  const LossOfControlBound even = LossOfControlNonInferiority(10, 10, 2000);
  EXPECT_EQ(even.diff, 0.0);
  EXPECT_NEAR(even.upper, 0.0037650680582556324, 1e-12);
  EXPECT_NEAR(even.detectable, 0.005694383150845677, 1e-12);
  EXPECT_TRUE(even.non_inferior);
  // No discordant pair at all still bounds the difference above zero.
  EXPECT_GT(LossOfControlNonInferiority(0, 0, 100).upper, 0.0);
  EXPECT_THROW(LossOfControlNonInferiority(60, 50, 100), std::invalid_argument);
}

// At a true difference equal to the margin the bound claims non-inferiority
// in at most about 5 % of samples (its one-sided level), checked on matched
// pairs drawn with known probabilities: p(set only) = 3 %, p(base only) = 1 %.
TEST(HeldOutTest, LossOfControlNonInferiorityHoldsItsLevelAtTheMargin) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const long n = 800, trials = 2000;
  long claimed = 0;
  for (long t = 0; t < trials; ++t) {
    long b = 0, c = 0;
    for (long i = 0; i < n; ++i) {
      const double x = u(rng);
      b += x < 0.03;
      c += x >= 0.03 && x < 0.04;
    }
    claimed += LossOfControlNonInferiority(b, c, n).non_inferior;
  }
  EXPECT_LT(static_cast<double>(claimed) / trials, 0.065) << claimed << " of " << trials;
  EXPECT_GT(static_cast<double>(claimed) / trials, 0.02) << "an interval that never claims it is too wide";
}

std::vector<double> Repeated(const std::vector<double>& pattern, size_t n) {
  std::vector<double> out;
  while (out.size() < n) out.push_back(pattern[out.size() % pattern.size()]);
  return out;
}

class HeldOutFilesTest : public ScratchDirTest {
 protected:
  // A tra montecarlo folder of one gain set: runs.csv with two controllers (TV(u) `tv` in every run) and a
  // summary.json naming its gain set, seed and case. `moved_run` moves one sample's input.
  std::string Study(const std::string& name, const std::vector<double>& pid, const std::vector<double>& aismc,
                    int moved_run = -1, const std::string& title = "", long seed = 7,
                    const std::string& reference = "constant", double tv = 100) {
    std::filesystem::create_directories(dir_ / name);
    std::ostringstream csv;
    csv << "run,controller,seed,mass.m,status,failed,rmse_deg,effort,tv_u\n";
    for (size_t i = 0; i < pid.size(); ++i) {
      const std::string m = std::to_string(2.0 + 0.01 * double(i) + (int(i) == moved_run ? 0.5 : 0.0));
      csv << i << ",pid," << seed * 100 + long(i) << "," << m << ",ok," << (pid[i] > 20 ? 1 : 0) << "," << pid[i]
          << ",1," << tv << "\n";
      csv << i << ",aismc," << seed * 100 + long(i) << "," << m << ",ok," << (aismc[i] > 20 ? 1 : 0) << ","
          << aismc[i] << ",1," << tv << "\n";
    }
    std::ofstream((dir_ / name / "runs.csv").string()) << csv.str();
    const nlohmann::json c = {{"metrics", {{"rmse_deg", {{"mean", 0}, {"p50", 0}, {"p95", 0}}},
                                           {"tv_u", {{"mean", 0}}}, {"effort", {{"mean", 0}}}}},
                              {"failure", {{"probability", 0}, {"wilson95", {0, 0}}}}};
    const nlohmann::json summary = {
        {"title", title.empty() ? name : title},
        {"runs", pid.size()},
        {"controllers", {{"pid", c}, {"aismc", c}}},
        {"study",
         {{"study_file", "s.ini"}, {"seed", seed}, {"sampling", "sobol"}, {"fail_if", {"x > 1"}},
          {"uncertain", {{"mass.m", "uniform(2, 3)"}}},
          {"nominal",
           {{"controller", {{"kP", 1.0}}},
            {"reference", {{"type", reference}, {"value_deg", -5.0}, {"amplitude_deg", 5.0}, {"omega", 1.0}}},
            {"sim", {{"phi0_deg", -10.0}}}}}}}};
    std::ofstream((dir_ / name / "summary.json").string()) << summary.dump();
    return (dir_ / name).string();
  }
};

TEST_F(HeldOutFilesTest, EachSetAgainstTheFirstPerController) {
  const std::string base = Study("paper", {1, 2, 3, 25}, {1, 1, 1, 1}, -1, "paper's gains");
  const std::string tuned = Study("tuned", {0.5, 1.5, 2.5, 3}, {2, 2, 2, 25}, -1, "tuned gains");
  const HeldOutSet set = ReadHeldOutSet({base, tuned}, dir_.string(), "--heldout");
  const nlohmann::json j = set.paired;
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
  EXPECT_TRUE(j["sets"][0]["cases"].empty()) << "one case: no per-case comparison";
}

// A gain set's figures pooled over its cases, from runs.csv, against values worked by hand: the RMSE mean,
// median and 95th percentile (type 7) over the runs that completed, loss of control over all runs.
TEST_F(HeldOutFilesTest, TheFiguresArePooledOverTheCases) {
  const std::string c1 = Study("p1", {1, 2, 3, 25}, {1, 1, 1, 1}, -1, "paper's gains", 7, "constant", 100);
  const std::string c2 = Study("p2", {4, 5, 6, 7}, {1, 1, 1, 1}, -1, "paper's gains", 7, "cosine", 300);
  const HeldOutSet set = ReadHeldOutSet({c1, c2}, dir_.string(), "--heldout");
  ASSERT_EQ(set.cases.size(), 2u);
  EXPECT_EQ(set.cases[0], "constant -5 deg reference from -10 deg");
  EXPECT_EQ(set.cases[1], "cosine 5 deg, 1 rad/s reference from -10 deg");
  ASSERT_EQ(set.rows.size(), 2u);
  const HeldOutControllerDoc& pid = set.rows[0].m;
  EXPECT_EQ(set.rows[0].controller, "pid");
  // sorted 1 2 3 4 5 6 7 25: median (4 + 5) / 2; p95 at h = 0.95 * 7 = 6.65: 7 + 0.65 * (25 - 7)
  EXPECT_DOUBLE_EQ(pid.rmse_mean, 53.0 / 8);
  EXPECT_DOUBLE_EQ(pid.rmse_p50, 4.5);
  EXPECT_NEAR(pid.rmse_p95, 7 + 0.65 * 18, 1e-12);
  EXPECT_DOUBLE_EQ(pid.fail_probability, 1.0 / 8);  // run 3 of the first case fails (RMSE above 20)
  EXPECT_DOUBLE_EQ(pid.tv_mean, 200);
  double lo = 0, hi = 0;
  montecarlo::WilsonInterval(1, 8, 1.959963984540054, lo, hi);
  EXPECT_DOUBLE_EQ(pid.fail_lo, lo);
  EXPECT_DOUBLE_EQ(pid.fail_hi, hi);
}

// Runs of one sample in two cases share the plant, so the bootstrap resamples the sample with both: a
// second case identical to the first leaves the interval of the mean difference exactly as it was
// (resampling the runs independently would narrow it by about sqrt(2)).
TEST_F(HeldOutFilesTest, TheBootstrapResamplesASampleWithAllItsCases) {
  const std::vector<double> base = Repeated({2, 3, 1, 4, 2.5}, 60), tuned = Repeated({1, 3.5, 0.2, 2, 2.6}, 60);
  const std::string b1 = Study("b1", base, base, -1, "paper's gains", 7, "constant");
  const std::string t1 = Study("t1", tuned, tuned, -1, "tuned gains", 7, "constant");
  const std::string b2 = Study("b2", base, base, -1, "paper's gains", 7, "cosine");
  const std::string t2 = Study("t2", tuned, tuned, -1, "tuned gains", 7, "cosine");
  const HeldOutSet one = ReadHeldOutSet({b1, t1}, dir_.string(), "--heldout");
  const HeldOutSet two = ReadHeldOutSet({b1, b2, t1, t2}, dir_.string(), "--heldout");
  const PairedComparison& p1 = one.paired.sets.at(0).controllers.at("pid");
  const PairedComparison& p2 = two.paired.sets.at(0).controllers.at("pid");
  EXPECT_EQ(p2.pairs, 2 * p1.pairs);
  EXPECT_DOUBLE_EQ(p2.mean_diff, p1.mean_diff);
  EXPECT_DOUBLE_EQ(p2.lo, p1.lo);
  EXPECT_DOUBLE_EQ(p2.hi, p1.hi);
  EXPECT_LT(p1.lo, p1.hi);
  ASSERT_EQ(two.paired.sets[0].cases.size(), 2u);
  EXPECT_DOUBLE_EQ(two.paired.sets[0].cases[1].at("pid").mean_diff, p1.mean_diff);
}

// Loss of control is the runs.csv column lost_control (the sustained-departure
// rule of the Monte Carlo), not mc.fail_if: a run that fails a requirement but
// keeps control is not lost, and one lost without failing a requirement is.
TEST_F(HeldOutFilesTest, LossOfControlIsTheLostControlColumn) {
  std::filesystem::create_directories(dir_ / "lc");
  std::ofstream((dir_ / "lc/runs.csv").string())
      << "run,controller,seed,mass.m,status,failed,lost_control,rmse_deg,tv_u,effort\n"
         "0,pid,100,2.0,ok,1,0,3.0,1,1\n"    // fails a requirement, keeps control
         "1,pid,101,2.1,ok,0,1,4.0,1,1\n"    // loses control
         "2,pid,102,2.2,fault,1,,nan,,\n"    // did not complete: lost
         "3,pid,103,2.3,ok,0,0,1.0,1,1\n";
  const HeldOutRuns r = ReadHeldOutRuns((dir_ / "lc").string());
  ASSERT_EQ(r.runs.size(), 1u);
  ASSERT_EQ(r.runs[0].size(), 4u);
  EXPECT_TRUE(r.runs[0][0].failed);
  EXPECT_FALSE(r.runs[0][0].lost);
  EXPECT_FALSE(r.runs[0][1].failed);
  EXPECT_TRUE(r.runs[0][1].lost);
  EXPECT_TRUE(r.runs[0][2].lost);
  EXPECT_TRUE(std::isnan(r.runs[0][2].tv_u));
  EXPECT_FALSE(r.runs[0][3].lost);
  EXPECT_EQ(r.runs[0][3].sample, 3u);
}

// The message of the UsageError `f` throws, or a failure.
template <class F>
std::string Refusal(F f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return {};
}

TEST_F(HeldOutFilesTest, FoldersOfOtherSamplesAreRefusedWithFileAndLine) {
  const std::string base = Study("paper", {1, 2, 3}, {1, 1, 1}, -1, "a");
  const std::string other = Study("other", {1, 2, 3}, {1, 1, 1}, 1, "b");
  EXPECT_NE(Refusal([&] { ReadHeldOutSet({base, other}, dir_.string(), "--heldout"); })
                .find("--heldout: " + other + "/runs.csv:4: run 1 is not the sample of " + base + "/runs.csv:4"),
            std::string::npos);
  const std::string shorter = Study("short", {1, 2}, {1, 1}, -1, "c");
  EXPECT_NE(Refusal([&] { ReadHeldOutSet({base, shorter}, dir_.string(), "--heldout"); }).find("not the same held-out set"),
            std::string::npos);
  std::filesystem::create_directories(dir_ / "bad");
  Write("bad/runs.csv", "run,controller,seed,status,failed,rmse_deg,tv_u,effort\n0,pid,1,ok,0\n");
  EXPECT_NE(Refusal([&] { ReadHeldOutRuns((dir_ / "bad").string()); }).find("bad/runs.csv:2: has 5 fields, the header 8"),
            std::string::npos);
  Write("bad/runs.csv", "run,controller,status\n");
  EXPECT_NE(Refusal([&] { ReadHeldOutRuns((dir_ / "bad").string(), "--confirm"); }).find("--confirm: "),
            std::string::npos);
  EXPECT_NE(Refusal([&] { ReadHeldOutRuns((dir_ / "nowhere").string()); }).find("--heldout: "), std::string::npos);
}

// Each gain set needs one folder per case, in the baseline's order of cases, all of one mc.seed.
TEST_F(HeldOutFilesTest, GainSetsOfOtherCasesOrSeedsAreRefused) {
  const std::string b1 = Study("b1", {1, 2}, {1, 1}, -1, "paper", 7, "constant");
  const std::string b2 = Study("b2", {1, 2}, {1, 1}, -1, "paper", 7, "cosine");
  const std::string t1 = Study("t1", {1, 2}, {1, 1}, -1, "tuned", 7, "constant");
  const std::string t2 = Study("t2", {1, 2}, {1, 1}, -1, "tuned", 7, "cosine");
  const std::string t1bis = Study("t1bis", {1, 2}, {1, 1}, -1, "tuned", 7, "constant");
  const std::string s8 = Study("s8", {1, 2}, {1, 1}, -1, "tuned", 8, "constant");
  EXPECT_NE(Refusal([&] { ReadHeldOutSet({b1, b2, t2, t1}, dir_.string(), "--heldout"); })
                .find("give each gain set's folders in the baseline's order of cases"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { ReadHeldOutSet({b1, b2, t1, t1bis}, dir_.string(), "--heldout"); })
                .find("is the same case (constant -5 deg reference from -10 deg) of the tuned as"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { ReadHeldOutSet({b1, b2, t1}, dir_.string(), "--heldout"); })
                .find("each gain set needs one folder per case"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { ReadHeldOutSet({b1, s8}, dir_.string(), "--heldout"); }).find("ran mc.seed 8"),
            std::string::npos);
  EXPECT_NO_THROW(ReadHeldOutSet({b1, b2, t1, t2}, dir_.string(), "--heldout"));
}

// A confirmation set must hold the same gain sets and cases on other samples: the same seed is refused.
TEST_F(HeldOutFilesTest, AConfirmationSetOfTheSameSamplesIsRefused) {
  const HeldOutSet selection = ReadHeldOutSet(
      {Study("b", {1, 2}, {1, 1}, -1, "paper"), Study("t", {1, 2}, {1, 1}, -1, "tuned")}, dir_.string(), "--heldout");
  const HeldOutSet same = ReadHeldOutSet(
      {Study("b7", {1, 2}, {1, 1}, -1, "paper"), Study("t7", {1, 2}, {1, 1}, -1, "tuned")}, dir_.string(), "--confirm");
  EXPECT_NE(Refusal([&] { CheckConfirmation(selection, same); }).find("--confirm: its folders ran mc.seed 7, as the --heldout"),
            std::string::npos);
  const HeldOutSet others = ReadHeldOutSet({Study("b8", {1, 2}, {1, 1}, -1, "paper", 8),
                                            Study("o8", {1, 2}, {1, 1}, -1, "other", 8)},
                                           dir_.string(), "--confirm");
  EXPECT_NE(Refusal([&] { CheckConfirmation(selection, others); }).find("are not those of --heldout"), std::string::npos);
  const HeldOutSet cosine = ReadHeldOutSet({Study("c8", {1, 2}, {1, 1}, -1, "paper", 8, "cosine"),
                                            Study("d8", {1, 2}, {1, 1}, -1, "tuned", 8, "cosine")},
                                           dir_.string(), "--confirm");
  EXPECT_NE(Refusal([&] { CheckConfirmation(selection, cosine); }).find("its cases"), std::string::npos);
  const HeldOutSet good = ReadHeldOutSet({Study("b9", {1, 2}, {1, 1}, -1, "paper", 9),
                                          Study("t9", {1, 2}, {1, 1}, -1, "tuned", 9)},
                                         dir_.string(), "--confirm");
  EXPECT_NO_THROW(CheckConfirmation(selection, good));
}

ReadmeInputs Inputs() {
  ReadmeInputs in;
  std::ifstream pareto(std::string(TRA_SOURCE_DIR) + "/reports/optimisation/pareto.json");
  in.pareto = nlohmann::json::parse(pareto).get<ParetoDoc>();  // the rest of the README, from the committed fronts
  return in;
}

// The README takes a gain set over the baseline only when the numbers it
// prints say so: an interval below zero, no more loss of control, TV(u) at
// most twice the baseline's; otherwise it keeps the baseline and says why.
TEST_F(HeldOutFilesTest, TheReadmeTakesASetOnlyWhenItsIntervalExcludesZero) {
  // 120 runs: enough to bound the loss-of-control change below 2 points when no run is lost.
  const std::string base = Study("paper", Repeated({2}, 120), Repeated({2}, 120), -1, "paper's gains");
  // PID: lower in every run; AISMC: lower on average but not in every run.
  const std::string tuned = Study("tuned", Repeated({1.25}, 120), Repeated({0.1, 3.9, 0.1, 3.5}, 120), -1, "tuned gains");
  ReadmeInputs in = Inputs();
  in.selection = ReadHeldOutSet({base, tuned}, dir_.string(), "--heldout");
  const PairedComparison& aismc = in.selection->paired.sets[0].controllers.at("aismc");
  ASSERT_LE(aismc.lo, 0);
  ASSERT_GE(aismc.hi, 0) << "the AISMC's interval must straddle zero here";
  const std::string md = OptimisationReadme(in);
  EXPECT_NE(md.find("- **PID: take the tuned gains**: against the paper's gains, run by run on the 120 held-out runs, "
                    "RMSE -0.750 deg [-0.750, -0.750]"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("loss-of-control change 0.0 points, one-sided 95 % upper bound +1.3 points (margin +2.0 points, "
                    "detectable at 80 % power +2.1 points)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("These runs also picked the gains (no confirmation set), so the improvement is optimistic."),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- **AISMC: take the paper's gains**: no other gain set improves on them"), std::string::npos) << md;
  EXPECT_NE(md.find("Not taken: the tuned gains: its RMSE change"), std::string::npos) << md;

  // The same PID improvement with 3x the baseline's TV(u): refused for chattering.
  const std::string chatter =
      Study("chatter", Repeated({1.25}, 120), Repeated({0.1, 3.9, 0.1, 3.5}, 120), -1, "tuned gains", 7, "constant", 300);
  in.selection = ReadHeldOutSet({base, chatter}, dir_.string(), "--heldout");
  const std::string md2 = OptimisationReadme(in);
  EXPECT_NE(md2.find("- **PID: take the paper's gains**"), std::string::npos) << md2;
  EXPECT_NE(md2.find("its mean TV(u) is 3.00 x the paper's gains' (chattering)"), std::string::npos) << md2;

  // 40 runs, 5 lost with the tuned PID only: McNemar could not reject (p = 0.0625), the bound refuses them.
  std::vector<double> lost = Repeated({1.25}, 40);
  for (size_t i = 0; i < 5; ++i) lost[i] = 20.5;  // above 20: failed
  const std::string base40 = Study("paper40", Repeated({19}, 40), Repeated({2}, 40), -1, "paper's gains");
  const std::string lost40 = Study("lost40", lost, Repeated({2}, 40), -1, "tuned gains");
  in.selection = ReadHeldOutSet({base40, lost40}, dir_.string(), "--heldout");
  const PairedComparison& pid40 = in.selection->paired.sets[0].controllers.at("pid");
  EXPECT_EQ(pid40.fail_only_set, 5);
  EXPECT_EQ(pid40.fail_only_base, 0);
  EXPECT_NEAR(pid40.loss.upper, 0.21009474681194917, 1e-12);
  const std::string md3 = OptimisationReadme(in);
  EXPECT_NE(md3.find("- **PID: take the paper's gains**"), std::string::npos) << md3;
  EXPECT_NE(md3.find("the tuned gains: it loses control in 5 runs the paper's gains hold, they in 0 it holds, and "
                     "loss-of-control change +12 points, one-sided 95 % upper bound +21 points"),
            std::string::npos)
      << md3;
}

// The gains are picked on the selection set and their improvement stated on the confirmation set alone:
// a set that wins on the selection set by luck is taken there and shown "not confirmed" on the other.
TEST_F(HeldOutFilesTest, TheImprovementIsStatedOnTheConfirmationSetOnly) {
  const std::vector<double> two = Repeated({2}, 120);
  ReadmeInputs in = Inputs();
  in.selection = ReadHeldOutSet({Study("s/paper", two, two, -1, "paper's gains"),
                                 Study("s/tuned", Repeated({1.25}, 120), Repeated({1.5}, 120), -1, "tuned gains")},
                                dir_.string(), "--heldout");
  // On the confirmation set the PID's gain vanishes (higher in half the runs), the AISMC's holds.
  in.confirmation = ReadHeldOutSet({Study("c/paper", two, two, -1, "paper's gains", 8),
                                    Study("c/tuned", Repeated({1.0, 3.2}, 120), Repeated({1.5}, 120), -1,
                                          "tuned gains", 8)},
                                   dir_.string(), "--confirm");
  CheckConfirmation(*in.selection, *in.confirmation);
  const std::string md = OptimisationReadme(in);
  EXPECT_NE(md.find("- **PID: take the tuned gains** (picked on the selection set); on the confirmation set, against "
                    "the paper's gains run by run on 120 runs, RMSE +0.100 deg"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("**not confirmed**: its RMSE change +0.100 deg"), std::string::npos) << md;
  EXPECT_NE(md.find("- **AISMC: take the tuned gains** (picked on the selection set); on the confirmation set, against "
                    "the paper's gains run by run on 120 runs, RMSE -0.500 deg [-0.500, -0.500]"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("**confirmed**: the rule holds there too"), std::string::npos) << md;
  EXPECT_EQ(md.find("held-out runs, RMSE -0.750"), std::string::npos) << "the selection set's improvement is not stated";
  EXPECT_NE(md.find("### The selection set (mc.seed 7, 120 runs per gain set)"), std::string::npos) << md;
  EXPECT_NE(md.find("### The confirmation set (mc.seed 8, 120 runs per gain set)"), std::string::npos) << md;
}

}  // namespace
}  // namespace tra::optimize
