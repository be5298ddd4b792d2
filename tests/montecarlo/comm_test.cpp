// Rank-count invariance: `mpirun -np 2 tra montecarlo` writes the same
// runs.csv and summary.json (apart from its "performance" part) as one process.
#include <gtest/gtest.h>

#include "helpers.hpp"
#include "support/process.hpp"

namespace tra::montecarlo {
namespace {

using namespace tra::montecarlo::testing;
using tra::testing::MpiEnvironment;

const char* kStudy =
    "[sim]\n"
    "t_end = 0.4\n"
    "\n"
    "[mc]\n"
    "runs = 37\n"
    "sampling = sobol\n"
    "fail_if = rmse_deg > 3.6\n"
    "\n"
    "[uncertain]\n"
    "mass.m = uniform(2, 4)\n"
    "mass.l_init = normal(-0.1, 0.08)\n"
    "mass.friction = choice(coulomb, paper)\n"
    "\n"
    "[requirements]\n"
    "track = always[0.2,] abs(e_deg) < 3\n";

TEST(MpiTest, TwoRanksGiveTheResultOfOneProcess) {
#ifndef TRA_HAVE_MPI
  GTEST_SKIP() << "MPI was not found at configure time (install libopenmpi-dev and openmpi-bin, then reconfigure)";
#else
  TempDir tmp;
  WriteText(tmp / "study.ini", kStudy);
  const Outcome one = Tra({"montecarlo", tmp / "study.ini", "--out", tmp / "one", "--no-report", "--no-progress"});
  ASSERT_EQ(one.code, 0) << one.err;
  const pid_t pid = Spawn({TRA_MPIEXEC, "-np", "2", TRA_EXECUTABLE, "montecarlo", tmp / "study.ini", "--out",
                           tmp / "two", "--mc.threads=1", "--no-report"},
                          MpiEnvironment(), tmp / "mpi_out.txt", tmp / "mpi_err.txt");
  ASSERT_GT(pid, 0) << "cannot start " << TRA_MPIEXEC;
  const int code = Wait(pid);
  ASSERT_EQ(code, 0) << ReadText(tmp / "mpi_out.txt") << ReadText(tmp / "mpi_err.txt");
  EXPECT_EQ(ReadText(tmp / "one/runs.csv"), ReadText(tmp / "two/runs.csv"));
  EXPECT_EQ(SummaryWithoutPerformance(tmp / "one"), SummaryWithoutPerformance(tmp / "two"));
  EXPECT_EQ(ReadText(tmp / "one/envelope.csv"), ReadText(tmp / "two/envelope.csv"));
  const auto perf = nlohmann::json::parse(ReadText(tmp / "two/summary.json"))["performance"];
  EXPECT_EQ(perf["ranks"], 2);
  EXPECT_EQ(perf["threads_per_rank"], 1);
  // Only rank 0 speaks.
  const std::string out = ReadText(tmp / "mpi_out.txt");
  EXPECT_EQ(out.find("tra montecarlo: 37 runs"), out.rfind("tra montecarlo: 37 runs")) << out;
#endif
}

// The Saltelli design (mc.sensitivity=sobol): the Sobol indices and their
// bootstrap intervals are the same on two ranks as in one process.
TEST(MpiTest, TwoRanksGiveTheSobolIndicesOfOneProcess) {
#ifndef TRA_HAVE_MPI
  GTEST_SKIP() << "MPI was not found at configure time (install libopenmpi-dev and openmpi-bin, then reconfigure)";
#else
  TempDir tmp;
  WriteText(tmp / "study.ini", kStudy);
  // k = 3 inputs: N = 7 base samples, 7 x (3 + 2) = 35 runs.
  const std::vector<std::string> sobol = {"--mc.sensitivity=sobol", "--mc.runs=35", "--mc.bootstrap=100"};
  std::vector<std::string> args = {"montecarlo", tmp / "study.ini", "--out", tmp / "one", "--no-report", "--no-progress"};
  args.insert(args.end(), sobol.begin(), sobol.end());
  const Outcome one = Tra(args);
  ASSERT_EQ(one.code, 0) << one.err;
  std::vector<std::string> mpi = {TRA_MPIEXEC, "-np", "2", TRA_EXECUTABLE, "montecarlo", tmp / "study.ini",
                                  "--out", tmp / "two", "--mc.threads=1", "--no-report"};
  mpi.insert(mpi.end(), sobol.begin(), sobol.end());
  const pid_t pid = Spawn(mpi, MpiEnvironment(), tmp / "mpi_out.txt", tmp / "mpi_err.txt");
  ASSERT_GT(pid, 0) << "cannot start " << TRA_MPIEXEC;
  ASSERT_EQ(Wait(pid), 0) << ReadText(tmp / "mpi_out.txt") << ReadText(tmp / "mpi_err.txt");
  EXPECT_EQ(ReadText(tmp / "one/runs.csv"), ReadText(tmp / "two/runs.csv"));
  EXPECT_EQ(SummaryWithoutPerformance(tmp / "one"), SummaryWithoutPerformance(tmp / "two"));
  const auto summary = nlohmann::json::parse(ReadText(tmp / "two/summary.json"));
  ASSERT_TRUE(summary.contains("sobol")) << "no Sobol indices in summary.json";
  EXPECT_EQ(summary["sobol"]["base_samples"], 7);
  EXPECT_EQ(summary["performance"]["ranks"], 2);
#endif
}

}  // namespace
}  // namespace tra::montecarlo
