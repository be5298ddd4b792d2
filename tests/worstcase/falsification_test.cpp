// `tra worstcase --worstcase.requirement=NAME` (falsification) on
// studies/falsification.ini, whose violation lies in a small corner of the
// box, found by scanning the box with tra montecarlo first: the AISMC from
// -10 deg to -5 deg with the payload sliding from the start; after 2 s its
// error stays below 0.228 deg except where the mass ends its slide late. Of
// 8192 Sobol points over mu_k in [0.02, 0.17] x m in [2.5, 3.1], 6 violate
// the requirement (0.07 % of the box), all with mu_k in [0.0978, 0.0988] and
// m >= 3.04. Random sampling with the search's budget misses it (mc.seed = 1
// of the study); the search finds it, and tra simulate replays the case
// found with the same rho. Also the stop at the first violation, a run that
// does not complete, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"
#include "support/scratch_dir.hpp"

namespace tra::worstcase {
namespace {

using tra::testing::Tra;

// The search's budget: 1 centre + 4 vertices + 32 design + 60 global + 3 x 30 polishes + 16 check + 30.
constexpr long kBudget = 233;

// Each test in a fresh folder of its own (dir_), removed afterwards; Read(path) gives a file's bytes.
class Falsification : public tra::testing::ScratchDirTest {
 protected:
  // studies/falsification.ini with a small search and a second requirement
  // that is met everywhere (|e| starts at 5 deg and stays below 10 deg).
  static std::string Study() {
    return Read(std::string(TRA_SOURCE_DIR) + "/studies/falsification.ini") +
           "peak = always[0,] abs(e_deg) < 10\n"
           "[worstcase]\n"
           "requirement = track\n"
           "design_points = 32\n"
           "global_evals = 60\n"
           "polishes = 3\n"
           "local_evals = 30\n"
           "check_points = 16\n";
  }

  // The rows of history.csv after its header, each split at the commas.
  static std::vector<std::vector<std::string>> HistoryRows(const std::string& path) {
    std::stringstream in(Read(path));
    std::string line;
    std::getline(in, line);
    std::vector<std::vector<std::string>> rows;
    while (std::getline(in, line)) {
      std::vector<std::string> cells;
      std::stringstream cell(line);
      std::string c;
      while (std::getline(cell, c, ',')) cells.push_back(c);
      rows.push_back(cells);
    }
    return rows;
  }
};

TEST_F(Falsification, TheSearchFindsAViolationThatRandomSamplingWithItsBudgetMisses) {
  const std::string dir = dir_.string();
  std::ofstream(dir + "/study.ini") << Study();
  // worstcase.samples: as many random samples of the box (mc.sampling = random, mc.seed = 1) as the search's budget.
  const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--no-progress",
                      "--worstcase.samples=" + std::to_string(kBudget)});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto summary = nlohmann::json::parse(Read(dir + "/wc/summary.json"));
  ASSERT_EQ(summary["budget"].get<long>(), kBudget);
  EXPECT_TRUE(summary["metric"].is_null());
  EXPECT_EQ(summary["requirement"]["name"], "track");
  EXPECT_EQ(summary["requirement"]["formula"], "always[2,] abs(e_deg) < 0.228");
  const auto& r = summary["controllers"]["aismc"];
  // The crude sample's least rho is positive: it found no violation.
  EXPECT_EQ(r["worst_sample"]["samples"].get<long>(), kBudget);
  EXPECT_GT(r["worst_sample"]["value"].get<double>(), 0.0) << r.dump(2);
  // The search's is negative, in the corner the scan found.
  const double rho = r["least_rho"].get<double>();
  EXPECT_LT(rho, 0.0);
  EXPECT_TRUE(r["violated"].get<bool>());
  EXPECT_EQ(r["worst"].get<double>(), rho);
  EXPECT_EQ(r["stop_reason"], "budget");
  EXPECT_EQ(r["requirement"], "track");
  EXPECT_LE(r["evaluations"].get<long>(), kBudget);
  const double mu_k = r["inputs"]["mass.mu_k"].get<double>(), m = r["inputs"]["mass.m"].get<double>();
  EXPECT_GT(mu_k, 0.0975);
  EXPECT_LT(mu_k, 0.0990);
  EXPECT_GT(m, 3.0);
  // The least rho is the least of the history's rho_track column.
  double least = INFINITY;
  for (const auto& row : HistoryRows(dir + "/wc/history.csv")) least = std::fmin(least, std::stod(row.back()));
  EXPECT_EQ(least, rho);
  EXPECT_NE(Read(dir + "/wc/history.csv").find(",status,rho_track\n"), std::string::npos);
  // The terminal says what was shown, not "the worst case".
  EXPECT_NE(o.out.find("aismc: least rho found in " + std::to_string(r["evaluations"].get<long>()) +
                       " evaluations: "),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find(" (violated); "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("polishes agree"), std::string::npos) << o.out;
  EXPECT_EQ(o.out.find("worst case"), std::string::npos) << o.out;

  // The replay file states kept_control as its formula, saying why (tra simulate has no loss keys).
  EXPECT_NE(Read(dir + "/wc/worst_aismc.ini")
                .find("\n# Written out here: tra simulate has no mc.loss_window or mc.loss_band_deg to add "
                      "kept_control from.\nkept_control = "),
            std::string::npos);
  // The case found replays through tra simulate with the same rho.
  const auto sim = Tra({"simulate", dir + "/wc/worst_aismc.ini", "--out", dir + "/replay"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto replay = nlohmann::json::parse(Read(dir + "/replay/summary.json"));
  EXPECT_EQ(replay["requirements"]["track"]["robustness"].get<double>(), rho);
  EXPECT_NE(sim.out.find("requirement track (always[2,] abs(e_deg) < 0.228): rho = "), std::string::npos) << sim.out;
}

TEST_F(Falsification, NoViolationFoundSaysSoAndWhatTheCheckCovered) {
  const std::string dir = dir_.string();
  std::ofstream(dir + "/study.ini") << Study();
  // |e| stays below 10 deg throughout (it starts at 5 deg): no violation to find.
  const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--no-progress",
                      "--worstcase.requirement=peak", "--worstcase.global_evals=10", "--worstcase.polishes=1",
                      "--worstcase.local_evals=5"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto r = nlohmann::json::parse(Read(dir + "/wc/summary.json"))["controllers"]["aismc"];
  EXPECT_FALSE(r["violated"].get<bool>());
  EXPECT_GT(r["least_rho"].get<double>(), 0.0);
  EXPECT_LE(r["least_rho"].get<double>(), 5.0);  // |e(0)| = 5 deg
  EXPECT_EQ(r["evidence"]["check"]["points"].get<long>(), 16);
  EXPECT_NE(o.out.find("aismc: no violation found in " + std::to_string(r["evaluations"].get<long>()) +
                       " evaluations: least rho found "),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("the space-filling check covered the box with 16 Latin hypercube points"), std::string::npos)
      << o.out;
}

TEST_F(Falsification, StopAtViolationStopsAtTheFirstViolationWhateverTheThreads) {
  const std::string dir = dir_.string();
  std::ofstream(dir + "/study.ini") << Study();
  for (const char* threads : {"1", "3"}) {
    const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc" + threads, "--no-progress",
                        "--worstcase.stop_at_violation=true", std::string("--worstcase.threads=") + threads});
    ASSERT_EQ(o.code, 0) << o.err;
    EXPECT_NE(o.out.find("; stopped at the first violation (evaluation "), std::string::npos) << o.out;
  }
  EXPECT_EQ(Read(dir + "/wc1/history.csv"), Read(dir + "/wc3/history.csv"));
  const auto summary = nlohmann::json::parse(Read(dir + "/wc1/summary.json"));
  EXPECT_EQ(summary["requirement"]["stop_at_violation"], true);
  const auto& r = summary["controllers"]["aismc"];
  EXPECT_EQ(r["stop_reason"], "first_violation");
  const long n = r["evaluations"].get<long>();
  EXPECT_LT(n, kBudget);
  // The history ends at its first evaluation with rho < 0, the case found.
  const auto rows = HistoryRows(dir + "/wc1/history.csv");
  ASSERT_EQ(static_cast<long>(rows.size()), n);
  for (long i = 0; i + 1 < n; ++i) EXPECT_GE(std::stod(rows[static_cast<size_t>(i)].back()), 0.0) << i;
  EXPECT_LT(std::stod(rows.back().back()), 0.0);
  EXPECT_EQ(std::stod(rows.back().back()), r["least_rho"].get<double>());
  EXPECT_EQ(r["least_rho_eval"].get<long>(), n - 1);
}

// A run that does not complete (here a negative mass, refused) counts as
// rho = -inf: the least rho found, a violation, reported as such.
TEST_F(Falsification, ARunThatDoesNotCompleteCountsAsMinusInfinity) {
  const std::string dir = dir_.string();
  std::ofstream(dir + "/study.ini") << Study();
  const auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--no-progress",
                      "--uncertain.mass.m=uniform(-0.5, 3.1)", "--worstcase.global_evals=10",
                      "--worstcase.polishes=1", "--worstcase.local_evals=5"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto r = nlohmann::json::parse(Read(dir + "/wc/summary.json"))["controllers"]["aismc"];
  EXPECT_EQ(r["least_rho"], "-inf");
  EXPECT_TRUE(r["violated"].get<bool>());
  EXPECT_LT(r["inputs"]["mass.m"].get<double>(), 0.0);
  EXPECT_NE(o.out.find("least rho found in " + std::to_string(r["evaluations"].get<long>()) +
                       " evaluations: -inf (violated: a run that did not complete)"),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.err.find("evaluations did not complete (the first: mass.m must be >= 0"), std::string::npos) << o.err;
  // history.csv gives such a run rho -inf.
  EXPECT_NE(Read(dir + "/wc/history.csv").find(",invalid_parameters,-inf\n"), std::string::npos);
  // With stop_at_violation a refused centre of the box is the first violation: the search stops there.
  const auto s = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/stop", "--no-progress",
                      "--uncertain.mass.m=uniform(-0.5, 0.3)", "--worstcase.stop_at_violation=true"});
  ASSERT_EQ(s.code, 0) << s.err;
  const auto stop = nlohmann::json::parse(Read(dir + "/stop/summary.json"))["controllers"]["aismc"];
  EXPECT_EQ(stop["evaluations"].get<long>(), 1);
  EXPECT_EQ(stop["least_rho"], "-inf");
  EXPECT_EQ(stop["stop_reason"], "first_violation");
}

// A Monte Carlo report does not show a requirement search as the worst case of a metric.
TEST_F(Falsification, TheMonteCarloReportDoesNotTakeItForAWorstCase) {
  const std::string dir = dir_.string();
  const std::string study = Study();
  std::ofstream(dir + "/study.ini") << study.substr(0, study.find("[worstcase]"));
  auto o = Tra({"montecarlo", dir + "/study.ini", "--out", dir + "/mc", "--mc.runs=8", "--no-report", "--no-progress"});
  ASSERT_EQ(o.code, 0) << o.err;
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/mc/worstcase", "--no-progress",
           "--worstcase.requirement=track", "--worstcase.design_points=8", "--worstcase.global_evals=10",
           "--worstcase.local_evals=0", "--worstcase.check_points=8"});
  ASSERT_EQ(o.code, 0) << o.err;
  o = Tra({"montecarlo", "--report", dir + "/mc", "--no-figures"});
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string md = Read(dir + "/mc/report.md");
  EXPECT_NE(md.find("`worstcase/` is not reported: it holds a search of requirement track's least rho"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("**Worst case found**"), std::string::npos);
}

TEST_F(Falsification, BadInputExitsWithTwoAndWritesNothing) {
  const std::string dir = dir_.string();
  std::ofstream(dir + "/study.ini") << Study();
  const std::string study = Study();
  std::ofstream(dir + "/plain.ini") << study.substr(0, study.find("[requirements]"));
  auto o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--worstcase.requirement=trak"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("worstcase.requirement = trak: the study has no requirement trak (its requirements: track, "
                       "peak, kept_control)"),
            std::string::npos)
      << o.err;
  o = Tra({"worstcase", dir + "/plain.ini", "--out", dir + "/wc", "--worstcase.requirement=track"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("worstcase.requirement = track: the study has no requirement track (it has none: a "
                       "[requirements] section gives them"),
            std::string::npos)
      << o.err;
  o = Tra({"worstcase", dir + "/study.ini", "--out", dir + "/wc", "--worstcase.stop_at_violation=yes"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("worstcase.stop_at_violation must be one of true|false, is 'yes'"), std::string::npos) << o.err;
  o = Tra({"worstcase", dir + "/plain.ini", "--out", dir + "/wc", "--worstcase.stop_at_violation=true"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("worstcase.stop_at_violation = true needs worstcase.requirement"), std::string::npos) << o.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/wc"));
}

}  // namespace
}  // namespace tra::worstcase
