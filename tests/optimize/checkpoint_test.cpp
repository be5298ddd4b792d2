// Interrupt and resume of `tra optimize`: stopped after N evaluations, the
// checkpoint holds them; --resume answers them from it and ends with the
// result.json and history.csv of an uninterrupted run; another study is refused.
#include "optimize/checkpoint.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <string>
#include <vector>

#include "../montecarlo/helpers.hpp"
#include "support/timing_fields.hpp"

namespace tra::optimize {
namespace {

using namespace tra::montecarlo::testing;
using tra::testing::JsonWithoutTiming;

std::vector<std::string> Run(const std::string& out, std::vector<std::string> extra = {}, const char* max_evals = "8") {
  std::vector<std::string> args = {"optimize",           "--sim.t_end=0.3",         "--optimize.seeds=2",
                                   "--optimize.params=k1,k2", std::string("--optimize.max_evals=") + max_evals, "--optimize.validate=false",
                                   "--no-figures",       "--out",                   out};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(CheckpointTest, ResumedRunEqualsTheUninterruptedOne) {
  TempDir tmp;
  const Outcome whole = Tra(Run(tmp / "whole"));
  ASSERT_EQ(whole.code, 0) << whole.err;

  const Outcome stopped = Tra(Run(tmp / "part", {"--interrupt-after=4"}));
  EXPECT_EQ(stopped.code, 130) << stopped.err;
  EXPECT_NE(stopped.err.find("tra optimize: interrupted by signal 2: evaluations 0..3 saved in " + (tmp / "part") +
                             "/checkpoint.json; continue with the same command and --resume"),
            std::string::npos)
      << stopped.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "part/result.json"));
  ASSERT_TRUE(std::filesystem::exists(tmp / "part/checkpoint.json"));

  // Another study in the same folder: refused.
  const Outcome other = Tra(Run(tmp / "part", {"--optimize.w_tv=0.2", "--resume"}));
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("--resume: the study differs from the one"), std::string::npos) << other.err;

  // Interrupted again on the way (the answered evaluations count), then to the end.
  const Outcome again = Tra(Run(tmp / "part", {"--optimize.threads=1", "--interrupt-after=6", "--resume"}));
  EXPECT_EQ(again.code, 130) << again.err;
  EXPECT_NE(again.err.find("evaluations 0..5 saved"), std::string::npos) << again.err;
  const Outcome resumed = Tra(Run(tmp / "part", {"--resume"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(JsonWithoutTiming(tmp / "whole/result.json"), JsonWithoutTiming(tmp / "part/result.json"));
  EXPECT_EQ(ReadText(tmp / "whole/history.csv"), ReadText(tmp / "part/history.csv"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "part/checkpoint.json")) << "the result replaces the checkpoint";

  const Outcome none = Tra(Run(tmp / "none", {"--resume"}));
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("checkpoint.json does not exist"), std::string::npos) << none.err;
}

// A real Ctrl-C: the evaluation in progress ends, the checkpoint is written, exit 130.
TEST(CheckpointTest, SigintStopsAfterTheEvaluationInProgress) {
  TempDir tmp;
  std::vector<std::string> args = Run(tmp / "run", {"--optimize.threads=1"}, "100000");
  args.insert(args.begin(), TRA_EXECUTABLE);
  const pid_t pid = Spawn(args, {}, tmp / "out.txt", tmp / "err.txt");
  ASSERT_GT(pid, 0);
  // The folder exists just before the handlers are installed and the start is simulated.
  for (int i = 0; i < 500 && !std::filesystem::exists(tmp / "run"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGINT);
  EXPECT_EQ(Wait(pid), 130) << ReadText(tmp / "err.txt");
  EXPECT_NE(ReadText(tmp / "err.txt").find("tra optimize: interrupted by signal 2: evaluations 0.."), std::string::npos)
      << ReadText(tmp / "err.txt");
  EXPECT_TRUE(std::filesystem::exists(tmp / "run/checkpoint.json"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "run/result.json"));
}

}  // namespace
}  // namespace tra::optimize
