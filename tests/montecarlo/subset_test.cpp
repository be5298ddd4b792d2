// `tra montecarlo` with mc.estimator = subset: subset simulation of one
// requirement's probability of violation, checked against a closed form and
// against crude Monte Carlo of the same study.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "montecarlo/distribution.hpp"
#include "montecarlo/helpers.hpp"
#include "montecarlo/subset.hpp"

namespace tra::montecarlo {
namespace {

using testing::CsvRows;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

// A constant reference drawn from N(-5, 1): the requirement reads it alone,
// rho = c - value_deg, so P(rho < 0) = 1 - Phi((c + 5) / 1). With c + 5 =
// 4.753424, P = 1.0000015e-6.
constexpr double kOneInAMillionZ = 4.753424;
std::string ReferenceStudy() {
  return "[sim]\nt_end = 0.05\n[mc]\ncontrollers = pid\nestimator = subset\nsubset.requirement = ref\n"
         "[uncertain]\nreference.value_deg = normal(-5, 1)\n"
         "[requirements]\nref = always[0,0.01] phi_ref_deg < " +
         FormatDouble(-5 + kOneInAMillionZ) + "\n";
}

// A cheap study whose error after 0.5 s exceeds 5.4 deg in about 1.4 runs in
// a thousand (no sensor noise, so that a run is a function of its inputs).
const char* kErrorStudy =
    "[sim]\nt_end = 1\n[sensor]\nnoise_std_deg = 0\n[mc]\ncontrollers = pid\ncrosscheck = 0\n"
    "[uncertain]\nsim.phi0_deg = normal(-10, 2)\nplant.J_b = uniform(0.9, 1.1)\n"
    "[requirements]\nerr = always[0.5,] abs(e_deg) < 5.4\n";

nlohmann::json SubsetOf(const std::string& dir) {
  return nlohmann::json::parse(ReadText(dir + "/summary.json"))["controllers"]["pid"]["subset"];
}

TEST(SubsetStudy, MapsEachCoordinateThroughItsInputsQuantile) {
  TempDir tmp;
  WriteText(tmp / "s.ini",
            "[uncertain]\nmass.m = normal(3, 0.5)\nplant.J_b = uniform(1, 2)\nsim.phi0_deg = truncnormal(-10, 1, -11, -9)\n");
  const Study study = ReadStudy(tmp / "s.ini");
  const std::vector<std::string> v = SubsetInputs(study, {1.5, 0.0, -40.0});
  EXPECT_NEAR(std::stod(v[0]), 3 + 0.5 * 1.5, 1e-12);  // the normal's own scale
  EXPECT_NEAR(std::stod(v[1]), 1.5, 1e-12);              // Phi(0) = 1/2: the uniform's middle
  EXPECT_GE(std::stod(v[2]), -11);                        // the truncated normal keeps its bound
  EXPECT_NEAR(std::stod(v[2]), -11, 1e-9);
  EXPECT_NEAR(CrudeRunsForTenPercent(1e-3), 0.999 / 1e-5, 1e-6);
  requirements::SubsetSimulationResult r;
  r.probability = 1e-6;
  r.cov = 0.2;
  r.evaluations = 5000;
  EXPECT_NEAR(SubsetRunsForTenPercent(r), 20000, 1e-9);  // (0.2 / 0.1)^2 times the runs
}

TEST(SubsetStudy, OneInAMillionAgreesWithTheClosedForm) {
  TempDir tmp;
  WriteText(tmp / "ref.ini", ReferenceStudy());
  const testing::Outcome r = testing::Tra({"montecarlo", tmp / "ref.ini", "--out", tmp / "o", "--mc.threads=2"});
  ASSERT_EQ(r.code, 0) << r.err;
  const double exact = 0.5 * std::erfc(kOneInAMillionZ / std::sqrt(2.0));
  const nlohmann::json s = SubsetOf(tmp / "o");
  const double p = s["probability"], cov = s["cov"];
  EXPECT_TRUE(s["converged"].get<bool>());
  EXPECT_GE(s["levels"].size(), 5u);
  EXPECT_NEAR(p, exact, 2 * cov * p) << "c.o.v. " << cov;
  EXPECT_LT(s["runs"].get<long>(), 10000);  // crude Monte Carlo needs 1e8 runs for a c.o.v. of 10 %
  EXPECT_NEAR(s["crude_runs_for_cov_10pct"].get<double>(), (1 - p) / (0.01 * p), 1e-6 / p);
  EXPECT_NE(r.out.find("P(rho_ref < 0) = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" runs, " + std::to_string(s["levels"].size()) + " levels)"), std::string::npos) << r.out;
  // runs.csv: every run with its level, as many per level as summary.json counts.
  std::vector<std::string> header;
  const auto rows = CsvRows(tmp / "o/runs.csv", &header);
  ASSERT_EQ(header.size(), 7u);
  EXPECT_EQ(header[2], "level");
  EXPECT_EQ(header[5], "rho_ref");
  ASSERT_EQ(rows.size(), s["runs"].get<size_t>());
  std::vector<long> per_level(s["levels"].size(), 0);
  for (const auto& row : rows) {
    ++per_level.at(std::stoul(row[2]));
    // rho is c - value_deg (up to the degrees' round trip through radians).
    EXPECT_NEAR(std::stod(row[5]), -5 + kOneInAMillionZ - std::stod(row[3]), 1e-12);
  }
  for (size_t l = 0; l < per_level.size(); ++l) EXPECT_EQ(per_level[l], s["levels"][l]["evaluations"].get<long>());
  const std::string report = ReadText(tmp / "o/report.md");
  EXPECT_NE(report.find("When subset simulation pays"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(tmp / "o/envelope.csv"));
}

// Unbiased: the mean of independent estimates (one per seed) lies within three
// standard errors of the closed form.
TEST(SubsetStudy, TheMeanOverSeedsOfOneInAMillionIsUnbiased) {
  TempDir tmp;
  WriteText(tmp / "ref.ini", ReferenceStudy());
  const double exact = 0.5 * std::erfc(kOneInAMillionZ / std::sqrt(2.0));
  std::vector<double> p;
  for (int seed = 1; seed <= 12; ++seed) {
    Study study = ReadStudy(tmp / "ref.ini");
    study.mc.seed = static_cast<std::uint64_t>(seed);
    p.push_back(RunSubsetStudy(study, 2).front().result.probability);
  }
  double mean = 0, var = 0;
  for (double v : p) mean += v / static_cast<double>(p.size());
  for (double v : p) var += (v - mean) * (v - mean) / static_cast<double>(p.size() - 1);
  EXPECT_NEAR(mean, exact, 3 * std::sqrt(var / static_cast<double>(p.size()))) << "sd " << std::sqrt(var);
}

TEST(SubsetStudy, AgreesWithCrudeMonteCarloNearOneInAThousand) {
  TempDir tmp;
  WriteText(tmp / "err.ini", kErrorStudy);
  const testing::Outcome crude = testing::Tra({"montecarlo", tmp / "err.ini", "--out", tmp / "crude", "--mc.runs=20000",
                                               "--mc.seed=7", "--mc.threads=2", "--no-report", "--no-progress"});
  ASSERT_EQ(crude.code, 0) << crude.err;
  const testing::Outcome subset =
      testing::Tra({"montecarlo", tmp / "err.ini", "--out", tmp / "subset", "--mc.estimator=subset",
                    "--mc.subset.requirement=err", "--mc.seed=2", "--mc.threads=2"});
  ASSERT_EQ(subset.code, 0) << subset.err;
  const nlohmann::json c = nlohmann::json::parse(ReadText(tmp / "crude/summary.json"))["controllers"]["pid"]["requirements"]["err"];
  const long violations = c["violations"];
  EXPECT_GE(violations, 10);
  EXPECT_LE(violations, 60);
  const double lo = c["p_violation_ci"][0], hi = c["p_violation_ci"][1];
  const nlohmann::json s = SubsetOf(tmp / "subset");
  const double p = s["probability"], cov = s["cov"];
  EXPECT_TRUE(s["converged"].get<bool>());
  // The two intervals overlap.
  EXPECT_LE(p * (1 - 2 * cov), hi) << "subset " << p << " c.o.v. " << cov << ", crude [" << lo << ", " << hi << "]";
  EXPECT_GE(p * (1 + 2 * cov), lo) << "subset " << p << " c.o.v. " << cov << ", crude [" << lo << ", " << hi << "]";
  EXPECT_LT(s["runs"].get<long>(), 5000);
}

TEST(SubsetStudy, ThreadCountDoesNotChangeTheResult) {
  TempDir tmp;
  WriteText(tmp / "ref.ini", ReferenceStudy());
  for (const char* threads : {"1", "3"})
    ASSERT_EQ(testing::Tra({"montecarlo", tmp / "ref.ini", "--out", tmp / threads, std::string("--mc.threads=") + threads,
                            "--mc.subset.samples_per_level=200"})
                  .code,
              0);
  EXPECT_EQ(ReadText(tmp / "1/runs.csv"), ReadText(tmp / "3/runs.csv"));
  EXPECT_EQ(testing::SummaryWithoutPerformance(tmp / "1"), testing::SummaryWithoutPerformance(tmp / "3"));
  EXPECT_EQ(ReadText(tmp / "1/report.md"), ReadText(tmp / "3/report.md"));
  // study.ini runs the same study again.
  ASSERT_EQ(testing::Tra({"montecarlo", tmp / "1/study.ini", "--out", tmp / "again"}).code, 0);
  EXPECT_EQ(ReadText(tmp / "1/runs.csv"), ReadText(tmp / "again/runs.csv"));
}

TEST(SubsetStudy, NotConvergedIsSaid) {
  TempDir tmp;
  WriteText(tmp / "ref.ini", ReferenceStudy());
  const testing::Outcome r = testing::Tra({"montecarlo", tmp / "ref.ini", "--out", tmp / "o", "--mc.subset.max_levels=2",
                                           "--mc.subset.samples_per_level=100"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(SubsetOf(tmp / "o")["converged"].get<bool>());
  EXPECT_NE(r.out.find("not converged"), std::string::npos) << r.out;
}

TEST(SubsetStudy, BadInputExitsTwoAndWritesNothing) {
  TempDir tmp;
  WriteText(tmp / "ref.ini", ReferenceStudy());
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--mc.subset.requirement=nothere"}, "mc.subset.requirement = nothere: the study has no requirement nothere (its requirements: "},
      {{"--mc.subset.level_probability=0.7"}, "mc.subset.level_probability must be in (0, 0.5]"},
      {{"--mc.subset.level_probability=0.3"}, "a whole number of chains"},
      {{"--mc.subset.level_probability=-1"}, "mc.subset.level_probability"},
      {{"--mc.sensitivity=sobol", "--mc.runs=300"}, "mc.estimator=subset and mc.sensitivity=sobol exclude each other"},
      {{"--mc.shard=1/2"}, "mc.estimator=subset and mc.shard exclude each other"},
      {{"--mc.sampling=lhs"}, "mc.estimator=subset and mc.sampling=lhs exclude each other"},
      {{"--mc.estimator=rare"}, "mc.estimator"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args = {"montecarlo", tmp / "ref.ini", "--out", tmp / "o"};
    args.insert(args.end(), extra.begin(), extra.end());
    const testing::Outcome r = testing::Tra(args);
    EXPECT_EQ(r.code, 2) << extra.front() << ": " << r.out;
    EXPECT_NE(r.err.find(message), std::string::npos) << extra.front() << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "o/summary.json")) << extra.front();
    EXPECT_FALSE(std::filesystem::exists(tmp / "o/runs.csv")) << extra.front();
  }
  WriteText(tmp / "none.ini", "[uncertain]\nmass.m = uniform(2.9, 3.1)\n[requirements]\nok = always[0,] abs(e_deg) < 90\n");
  const testing::Outcome none = testing::Tra({"montecarlo", tmp / "none.ini", "--mc.estimator=subset", "--out", tmp / "o"});
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("mc.estimator=subset needs mc.subset.requirement = NAME"), std::string::npos) << none.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "o/summary.json"));
  // A finished subset study is neither resumed nor reported again.
  ASSERT_EQ(testing::Tra({"montecarlo", tmp / "ref.ini", "--out", tmp / "done", "--mc.subset.samples_per_level=100"}).code, 0);
  const std::string summary = ReadText(tmp / "done/summary.json");
  for (const char* flag : {"--resume", "--report"}) {
    const testing::Outcome r = testing::Tra({"montecarlo", flag, tmp / "done"});
    EXPECT_EQ(r.code, 2) << flag;
    EXPECT_NE(r.err.find(std::string(flag) + " and mc.estimator=subset exclude each other"), std::string::npos) << r.err;
  }
  EXPECT_EQ(ReadText(tmp / "done/summary.json"), summary);
}

}  // namespace
}  // namespace tra::montecarlo
