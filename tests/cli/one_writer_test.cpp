// One writer per output folder, end to end: while one `tra` process writes into a folder, a second
// run into it is refused at once (exit 2, naming the first), and earlier results stay; once the first
// has been killed with SIGKILL, its lock file left behind blocks no one.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "support/cli_runner.hpp"
#include "support/process.hpp"
#include "support/scratch_dir.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;
using OneWriterTest = tra::testing::ScratchDirTest;

TEST_F(OneWriterTest, ASecondRunIntoAFolderInUseIsRefusedAndAKilledOneBlocksNoOne) {
  const fs::path out = dir_ / "out";
  // A study long enough to be still at work when the second run starts (it is killed long before its end).
  const pid_t first = tra::testing::Spawn({TRA_EXECUTABLE, "montecarlo", TRA_SOURCE_DIR "/studies/case1.ini",
                                           "--mc.runs=1000000", "--mc.threads=1", "--no-report", "--no-progress",
                                           "--out", out.string()},
                                          {}, (dir_ / "first.out").string(), (dir_ / "first.err").string());
  ASSERT_GT(first, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(out / ".tra.lock") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(out / ".tra.lock")) << "the first run never took its folder";
  const auto second = tra::testing::Tra({"simulate", "--sim.t_end=0.1", "--out", out.string()});
  EXPECT_EQ(second.code, 2);
  EXPECT_NE(second.err.find("--out " + out.string() + ": in use by another tra run (pid " + std::to_string(first) +
                            ": tra montecarlo "),
            std::string::npos)
      << second.err;
  EXPECT_FALSE(fs::exists(out / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  ::kill(first, SIGKILL);
  EXPECT_EQ(tra::testing::Wait(first), 128 + SIGKILL);
  ASSERT_TRUE(fs::exists(out / ".tra.lock"));
  const auto third = tra::testing::Tra({"simulate", "--sim.t_end=0.1", "--out", out.string()});
  EXPECT_EQ(third.code, 0) << third.err;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / ".tra.lock"));  // the third run removed it when it ended
}

}  // namespace
}  // namespace tra
