// Rank-count invariance of the optimisation commands: `mpirun -np 2 tra
// optimize|pareto` splits every evaluation's simulations over the ranks and
// writes what one process writes (apart from timing and the rank count);
// only rank 0 speaks and writes.
#include "cli/ranks.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "../montecarlo/helpers.hpp"
#include "support/process.hpp"
#include "support/timing_fields.hpp"

namespace tra::cli {
namespace {

using namespace tra::montecarlo::testing;
namespace fs = std::filesystem;

std::string WithoutTiming(const std::string& path) { return tra::testing::JsonWithoutTiming(path); }

#ifdef TRA_HAVE_MPI
// `mpirun -np 2 tra ARGS`: the exit code; stdout and stderr in DIR/mpi_out.txt, mpi_err.txt.
int MpiRun(const TempDir& tmp, std::vector<std::string> args) {
  args.insert(args.begin(), {TRA_MPIEXEC, "-np", "2", TRA_EXECUTABLE});
  const pid_t pid = Spawn(args, tra::testing::MpiEnvironment(), tmp / "mpi_out.txt", tmp / "mpi_err.txt");
  EXPECT_GT(pid, 0) << "cannot start " << TRA_MPIEXEC;
  return pid > 0 ? Wait(pid) : -1;
}

// `tra ARGS --out DIR/one` in this process, then `mpirun -np 2 tra ARGS --out DIR/two`; both must succeed.
void RunOnceAndOnTwoRanks(const TempDir& tmp, const std::vector<std::string>& args) {
  std::vector<std::string> one = args, two = args;
  one.insert(one.end(), {"--out", tmp / "one"});
  two.insert(two.end(), {"--out", tmp / "two"});
  const Outcome single = Tra(one);
  ASSERT_EQ(single.code, 0) << single.err;
  ASSERT_EQ(MpiRun(tmp, two), 0) << ReadText(tmp / "mpi_out.txt") << ReadText(tmp / "mpi_err.txt");
}
#endif

constexpr const char* kNoMpi =
    "MPI was not found at configure time (install libopenmpi-dev and openmpi-bin, then reconfigure)";

const std::vector<std::string> kOptimize = {"optimize",           "--sim.t_end=0.3",         "--optimize.seeds=2",
                                            "--optimize.params=k1,k2", "--optimize.max_evals=6", "--optimize.threads=1",
                                            "--no-figures"};

TEST(RanksTest, OptimizeOnTwoRanksGivesTheResultOfOneProcess) {
#ifndef TRA_HAVE_MPI
  GTEST_SKIP() << kNoMpi;
#else
  TempDir tmp;
  ASSERT_NO_FATAL_FAILURE(RunOnceAndOnTwoRanks(tmp, kOptimize));
  EXPECT_EQ(WithoutTiming(tmp / "one/result.json"), WithoutTiming(tmp / "two/result.json"));
  EXPECT_EQ(ReadText(tmp / "one/history.csv"), ReadText(tmp / "two/history.csv"));
  EXPECT_EQ(nlohmann::json::parse(ReadText(tmp / "two/result.json"))["ranks"], 2);
  EXPECT_TRUE(nlohmann::json::parse(ReadText(tmp / "two/result.json"))["validation"].is_object());
  std::string out = ReadText(tmp / "mpi_out.txt");
  EXPECT_EQ(out.find("tra optimize: aismc"), out.rfind("tra optimize: aismc")) << "only rank 0 speaks: " << out;

  // --evaluate: the same J printed once.
  const std::vector<std::string> evaluate = {"optimize", tmp / "two/optimize.ini", "--evaluate", tmp / "two/best.ini"};
  const Outcome e1 = Tra(evaluate);
  ASSERT_EQ(e1.code, 0) << e1.err;
  ASSERT_EQ(MpiRun(tmp, evaluate), 0) << ReadText(tmp / "mpi_err.txt");
  out = ReadText(tmp / "mpi_out.txt");
  const std::string j_line = e1.out.substr(e1.out.find("\nJ = "));
  EXPECT_NE(out.find(j_line), std::string::npos) << out << "\nexpected: " << j_line;
  EXPECT_EQ(out.find("\nJ = "), out.rfind("\nJ = ")) << out;
#endif
}

// A gradient algorithm: each evaluation's runs with derivatives are split over the ranks too, and every rank gets
// every sample's outcome and derivatives, so both ranks take the one process's steps on the same exact gradients.
// Also for a robust problem (uncertain samples, a quantile, constraints with their gradients, and one whose max
// is tied, so that its gradient falls back to central differences for the reason the samples give), and for
// scenarios of two integration methods, one per rank's share (adams: J from the plain runs on both ranks).
TEST(RanksTest, GradientOptimizeOnTwoRanksGivesTheResultOfOneProcess) {
#ifndef TRA_HAVE_MPI
  GTEST_SKIP() << kNoMpi;
#else
  TempDir tmp;
  std::string adams = ReadText(TRA_SOURCE_DIR "/studies/case2.ini");
  ASSERT_NE(adams.find("[sim]\n"), std::string::npos);
  adams.replace(adams.find("[sim]\n"), 6, "[sim]\nmethod = adams\n");
  WriteText(tmp / "case2_adams.ini", adams);
  std::vector<std::string> plain = kOptimize;
  plain.push_back("--optimize.algorithm=LD_SLSQP");
  std::vector<std::string> robust = plain, mixed = plain;
  robust.insert(robust.end(), {"--optimize.uncertain=" TRA_SOURCE_DIR "/studies/robustness.ini",
                               "--optimize.uncertain_samples=3", "--optimize.statistic=quantile",
                               "--optimize.max_tv_u=3000", "--optimize.max_mean_effort=150",
                               "--optimize.max_overshoot_pct=20"});
  mixed.push_back("--optimize.scenarios=" TRA_SOURCE_DIR "/studies/case1.ini," + (tmp / "case2_adams.ini"));
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"nominal", plain}, {"robust", robust}, {"two methods", mixed}};
  for (const auto& [name, args] : cases) {
    SCOPED_TRACE(name);
    fs::remove_all(tmp / "one");
    fs::remove_all(tmp / "two");
    ASSERT_NO_FATAL_FAILURE(RunOnceAndOnTwoRanks(tmp, args));
    EXPECT_EQ(WithoutTiming(tmp / "one/result.json"), WithoutTiming(tmp / "two/result.json"));
    EXPECT_EQ(ReadText(tmp / "one/history.csv"), ReadText(tmp / "two/history.csv"));
    EXPECT_EQ(ReadText(tmp / "one/best.ini"), ReadText(tmp / "two/best.ini"));
    const nlohmann::json g = nlohmann::json::parse(ReadText(tmp / "two/result.json"))["gradients"];
    EXPECT_GT(g["exact"].get<long>(), 0) << g.dump();
    EXPECT_EQ(g["differences"].get<long>(), 0) << "every gradient from the runs' derivatives: " << g.dump();
    if (name == "robust") {
      EXPECT_GT(g["constraints"]["differences"].get<long>(), 0) << g.dump();
      EXPECT_NE(g["constraints"]["why_differences"].get<std::string>().find("two samples attain the max"),
                std::string::npos)
          << g.dump();
    }
  }
#endif
}

TEST(RanksTest, ParetoOnTwoRanksGivesTheFrontOfOneProcess) {
#ifndef TRA_HAVE_MPI
  GTEST_SKIP() << kNoMpi;
#else
  TempDir tmp;
  ASSERT_NO_FATAL_FAILURE(RunOnceAndOnTwoRanks(
      tmp, {"pareto", "--sim.t_end=0.2", "--optimize.seeds=1", "--pareto.controllers=pid", "--pareto.points=2",
            "--pareto.max_evals=4", "--pareto.anchor_max_evals=4", "--optimize.params=kP,kD", "--optimize.threads=1",
            "--no-figures"}));
  EXPECT_EQ(ReadText(tmp / "one/front.csv"), ReadText(tmp / "two/front.csv"));
  EXPECT_EQ(WithoutTiming(tmp / "one/pareto.json"), WithoutTiming(tmp / "two/pareto.json"));
  const std::string out = ReadText(tmp / "mpi_out.txt");
  EXPECT_EQ(out.find("wrote "), out.rfind("wrote ")) << "only rank 0 speaks: " << out;
#endif
}

}  // namespace
}  // namespace tra::cli
