// Interrupt and resume of `tra optimize`: stopped after N evaluations, the
// checkpoint holds them; --resume answers them from it and ends with the
// result.json and history.csv of an uninterrupted run; another study is refused.
#include "optimize/checkpoint.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "../montecarlo/helpers.hpp"
#include "montecarlo/run.hpp"
#include "support/timing_fields.hpp"

namespace tra::optimize {
namespace {

using namespace tra::montecarlo::testing;
using tra::testing::JsonWithoutTiming;

std::vector<std::string> OptimizeArgs(const std::string& out, std::vector<std::string> extra = {}, const char* max_evals = "8") {
  std::vector<std::string> args = {"optimize",           "--sim.t_end=0.3",         "--optimize.seeds=2",
                                   "--optimize.params=k1,k2", std::string("--optimize.max_evals=") + max_evals, "--optimize.validate=false",
                                   "--no-figures",       "--out",                   out};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::vector<std::string> ParetoArgs(const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"pareto", "--sim.t_end=0.5", "--optimize.seeds=1", "--pareto.points=3",
                                   "--pareto.max_evals=8", "--pareto.anchor_max_evals=8",
                                   "--optimize.params=kP,kD,k1,k2", "--no-figures", "--out", out};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(CheckpointTest, ResumedRunEqualsTheUninterruptedOne) {
  TempDir tmp;
  const Outcome whole = Tra(OptimizeArgs(tmp / "whole"));
  ASSERT_EQ(whole.code, 0) << whole.err;

  const Outcome stopped = Tra(OptimizeArgs(tmp / "part", {"--interrupt-after=4"}));
  EXPECT_EQ(stopped.code, 130) << stopped.err;
  EXPECT_NE(stopped.err.find("tra optimize: interrupted by signal 2: evaluations 0..3 saved in " + (tmp / "part") +
                             "/checkpoint.json; continue with the same command and --resume"),
            std::string::npos)
      << stopped.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "part/result.json"));
  ASSERT_TRUE(std::filesystem::exists(tmp / "part/checkpoint.json"));

  // Another study in the same folder: refused.
  const Outcome other = Tra(OptimizeArgs(tmp / "part", {"--optimize.w_tv=0.2", "--resume"}));
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("--resume: the study differs from the one"), std::string::npos) << other.err;

  // Interrupted again on the way (the answered evaluations count), then to the end.
  const Outcome again = Tra(OptimizeArgs(tmp / "part", {"--optimize.threads=1", "--interrupt-after=6", "--resume"}));
  EXPECT_EQ(again.code, 130) << again.err;
  EXPECT_NE(again.err.find("evaluations 0..5 saved"), std::string::npos) << again.err;
  const Outcome resumed = Tra(OptimizeArgs(tmp / "part", {"--resume"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(JsonWithoutTiming(tmp / "whole/result.json"), JsonWithoutTiming(tmp / "part/result.json"));
  EXPECT_EQ(ReadText(tmp / "whole/history.csv"), ReadText(tmp / "part/history.csv"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "part/checkpoint.json")) << "the result replaces the checkpoint";

  const Outcome none = Tra(OptimizeArgs(tmp / "none", {"--resume"}));
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("checkpoint.json does not exist"), std::string::npos) << none.err;
}

// Every file of a folder with its content, to see that a refused command changes nothing.
std::map<std::string, std::string> FolderContents(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir))
    if (entry.is_regular_file()) files[entry.path().string()] = ReadText(entry.path().string());
  return files;
}

// One hexadecimal digit of an evaluation's samples in checkpoint.json changed
// (a damaged or edited checkpoint): --resume refuses it, naming the file and
// leaving the folder as it was; the intact checkpoint resumes to the result
// of an uninterrupted run. `args(dir, extra)` is the command; `stop`
// interrupts it; `results` are files it writes.
void ExpectAnEditedCheckpointIsRefused(
    const TempDir& tmp, const std::function<std::vector<std::string>(const std::string&, std::vector<std::string>)>& args,
    const std::string& stop, const std::vector<std::string>& results) {
  const std::string dir = tmp / "part";
  ASSERT_EQ(Tra(args(dir, {stop})).code, 130);
  const std::string path = dir + "/checkpoint.json";
  const std::string intact = ReadText(path);
  const size_t at = intact.find("\"samples\": \"");
  ASSERT_NE(at, std::string::npos) << intact;
  std::string edited = intact;
  char& digit = edited[at + std::string("\"samples\": \"").size() + 5];
  ASSERT_NE(std::string("0123456789abcdef").find(digit), std::string::npos) << edited;
  digit = digit == '0' ? '1' : '0';
  WriteText(path, edited);
  const auto before = FolderContents(dir);

  const Outcome refused = Tra(args(dir, {"--resume"}));
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find(path + " does not match its checksum"), std::string::npos) << refused.err;
  EXPECT_EQ(FolderContents(dir), before) << "a refused --resume changed the folder";

  WriteText(path, intact);
  ASSERT_EQ(Tra(args(dir, {"--resume"})).code, 0);
  const Outcome whole = Tra(args(tmp / "whole", {}));
  ASSERT_EQ(whole.code, 0) << whole.err;
  for (const std::string& file : results)
    EXPECT_EQ(ReadText(tmp / ("whole/" + file)), ReadText(dir + "/" + file)) << file;
}

TEST(CheckpointTest, AnEditedCheckpointIsRefusedByItsChecksum) {
  TempDir tmp;
  ExpectAnEditedCheckpointIsRefused(
      tmp, [](const std::string& dir, std::vector<std::string> extra) { return OptimizeArgs(dir, extra); },
      "--interrupt-after=4", {"history.csv", "best.ini"});
}

TEST(CheckpointTest, AnEditedSweepCheckpointIsRefusedByItsChecksum) {
  TempDir tmp;
  ExpectAnEditedCheckpointIsRefused(
      tmp, [](const std::string& dir, std::vector<std::string> extra) { return ParetoArgs(dir, extra); },
      "--interrupt-after=12", {"front.csv"});
}

// A checkpoint without a checksum (an earlier version's, or not tra's) is
// refused as such, and a FIFO in its place is refused at once, not read.
TEST(CheckpointTest, ACheckpointWithoutChecksumOrAFifoIsRefused) {
  TempDir tmp;
  const std::string dir = tmp / "part";
  ASSERT_EQ(Tra(OptimizeArgs(dir, {"--interrupt-after=4"})).code, 130);
  const std::string path = dir + "/checkpoint.json";
  nlohmann::json j = nlohmann::json::parse(ReadText(path));
  j.erase("checksum");
  WriteText(path, j.dump(2));
  Outcome refused = Tra(OptimizeArgs(dir, {"--resume"}));
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find(path + " has no checksum"), std::string::npos) << refused.err;
  std::filesystem::remove(path);
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  refused = Tra(OptimizeArgs(dir, {"--resume"}));
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("FIFO"), std::string::npos) << refused.err;
}

// The outputs are one set: a failure while they are put in place (here
// history.csv cannot replace the folder put in its way) leaves no result.json
// beside files of another run and no temporary; the checkpoint stays until the
// set is in place, and --resume then completes it.
TEST(CheckpointTest, AFailedFinalWriteKeepsTheCheckpointAndWritesNoResult) {
  TempDir tmp;
  const Outcome whole = Tra(OptimizeArgs(tmp / "whole"));
  ASSERT_EQ(whole.code, 0) << whole.err;
  const std::string dir = tmp / "part";
  ASSERT_EQ(Tra(OptimizeArgs(dir, {"--optimize.w_tv=0.2"}, "4")).code, 0);  // another run
  const std::string earlier_best = ReadText(dir + "/best.ini");
  ASSERT_EQ(Tra(OptimizeArgs(dir, {"--interrupt-after=4"})).code, 130);
  ASSERT_TRUE(std::filesystem::exists(dir + "/checkpoint.json"));
  std::filesystem::remove(dir + "/history.csv");
  std::filesystem::create_directories(dir + "/history.csv/blocker");

  const Outcome failed = Tra(OptimizeArgs(dir, {"--resume"}));
  EXPECT_EQ(failed.code, 1) << failed.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/result.json")) << "a result.json beside another run's files";
  EXPECT_EQ(ReadText(dir + "/best.ini"), earlier_best);
  EXPECT_TRUE(std::filesystem::exists(dir + "/checkpoint.json")) << "the checkpoint went before the result was in place";
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();

  std::filesystem::remove_all(dir + "/history.csv");
  const Outcome resumed = Tra(OptimizeArgs(dir, {"--resume"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(JsonWithoutTiming(tmp / "whole/result.json"), JsonWithoutTiming(dir + "/result.json"));
  EXPECT_EQ(ReadText(tmp / "whole/history.csv"), ReadText(dir + "/history.csv"));
  EXPECT_EQ(ReadText(tmp / "whole/best.ini"), ReadText(dir + "/best.ini"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/checkpoint.json"));
}

// tra pareto the same way: stopped after 12 evaluations of its first front,
// the checkpoint holds them per controller (the two controllers have the same
// number of gains here, so answers of one must not reach the other); resumed
// and stopped again in the second front (--interrupt-after counts the sweep's
// evaluations: the first front's 33 and 7 of the second), then --resume ends with the
// pareto.json (timing aside) and front.csv of an uninterrupted sweep; another
// sweep's checkpoint and an optimisation's are refused.
TEST(CheckpointTest, AResumedParetoSweepEqualsTheUninterruptedOne) {
  TempDir tmp;
  const Outcome whole = Tra(ParetoArgs(tmp / "whole"));
  ASSERT_EQ(whole.code, 0) << whole.err;
  const Outcome stopped = Tra(ParetoArgs(tmp / "part", {"--interrupt-after=12"}));
  EXPECT_EQ(stopped.code, 130) << stopped.err;
  EXPECT_NE(stopped.err.find("tra pareto: interrupted by signal 2: 12 evaluations of 1 front(s) saved in " +
                             (tmp / "part") + "/checkpoint.json; continue with the same command and --resume"),
            std::string::npos)
      << stopped.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "part/pareto.json"));
  ASSERT_TRUE(std::filesystem::exists(tmp / "part/checkpoint.json"));

  const Outcome other = Tra(ParetoArgs(tmp / "part", {"--pareto.rmse_slack=0.01", "--resume"}));
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("--resume: the study differs from the one"), std::string::npos) << other.err;

  const Outcome again = Tra(ParetoArgs(tmp / "part", {"--interrupt-after=40", "--resume"}));
  EXPECT_EQ(again.code, 130) << again.err;
  EXPECT_NE(again.err.find("interrupted by signal 2: 40 evaluations of 2 front(s) saved"), std::string::npos)
      << again.err;
  // Every evaluation saved but the start (simulated anew) is answered from the checkpoint, and the
  // report says so beside the front's time, which is that of the resumed run alone.
  std::map<std::string, size_t> saved;
  const nlohmann::json checkpoint = nlohmann::json::parse(ReadText(tmp / "part/checkpoint.json"));
  for (const auto& r : checkpoint.at("runs"))
    saved[r.at("name").get<std::string>()] = r.at("evaluations").size();
  ASSERT_EQ(saved.size(), 2u);
  const Outcome resumed = Tra(ParetoArgs(tmp / "part", {"--optimize.threads=1", "--resume"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  for (const auto& [name, evaluations] : saved) {
    const std::string note = "; " + std::to_string(evaluations - 1) +
                             " of them answered from the checkpoint of the interrupted sweep: the time is this run's alone";
    EXPECT_NE(resumed.out.find(name + ": 4 points, 33 evaluations in "), std::string::npos) << resumed.out;
    EXPECT_NE(resumed.out.find(note + "; study gains"), std::string::npos) << name << "\n" << resumed.out;
    EXPECT_NE(ReadText(tmp / "part/README.md").find(" threads" + note + ")"), std::string::npos) << name;
  }
  EXPECT_EQ(whole.out.find("answered"), std::string::npos) << whole.out;
  auto without_timing = [](const std::string& path) {
    nlohmann::json j = nlohmann::json::parse(ReadText(path));
    for (auto& f : j["fronts"]) {
      f.erase("wall_time_s");
      f.erase("threads");
    }
    return j.dump(1);
  };
  EXPECT_EQ(without_timing(tmp / "whole/pareto.json"), without_timing(tmp / "part/pareto.json"));
  EXPECT_EQ(ReadText(tmp / "whole/front.csv"), ReadText(tmp / "part/front.csv"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "part/checkpoint.json")) << "the results replace the checkpoint";

  // An optimisation's checkpoint is not a sweep's.
  ASSERT_EQ(Tra(OptimizeArgs(tmp / "opt", {"--interrupt-after=3"})).code, 130);
  const Outcome wrong = Tra(ParetoArgs(tmp / "opt", {"--resume"}));
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("is not a checkpoint of tra pareto"), std::string::npos) << wrong.err;
  const Outcome none = Tra(ParetoArgs(tmp / "none", {"--resume"}));
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("checkpoint.json does not exist (no interrupted sweep"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace tra::optimize

namespace tra::optimize {
namespace {

// A run without --resume into a folder holding a checkpoint would lose it:
// refused (exit 2, naming the checkpoint and both ways on), the folder left as
// it was; with --discard-checkpoint it runs afresh, to the result of a run
// into an empty folder, and the old checkpoint is gone. `args(dir, extra)` is
// the command; `stop` interrupts it; `result` is a result file it writes.
void ExpectACheckpointIsNotDiscardedSilently(
    const TempDir& tmp, const std::function<std::vector<std::string>(const std::string&, std::vector<std::string>)>& args,
    const std::string& stop, const std::string& result) {
  const std::string dir = tmp / "part";
  ASSERT_EQ(Tra(args(dir, {stop})).code, 130);
  const std::string checkpoint = dir + "/checkpoint.json";
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  const auto before = FolderContents(dir);

  const Outcome refused = Tra(args(dir, {}));
  EXPECT_EQ(refused.code, 2) << refused.err;
  for (const std::string& s : {checkpoint, std::string("use --resume to continue it"),
                               std::string("--discard-checkpoint to start afresh")})
    EXPECT_NE(refused.err.find(s), std::string::npos) << s << "\n" << refused.err;
  EXPECT_EQ(FolderContents(dir), before) << "a refused run changed the folder";
  EXPECT_FALSE(std::filesystem::exists(dir + "/" + result));

  const Outcome both = Tra(args(dir, {"--resume", "--discard-checkpoint"}));
  EXPECT_EQ(both.code, 2) << both.err;
  EXPECT_NE(both.err.find("--resume and --discard-checkpoint exclude each other"), std::string::npos) << both.err;
  EXPECT_EQ(FolderContents(dir), before);

  const Outcome afresh = Tra(args(dir, {"--discard-checkpoint"}));
  ASSERT_EQ(afresh.code, 0) << afresh.err;
  EXPECT_FALSE(std::filesystem::exists(checkpoint)) << "the old checkpoint is still there";
  ASSERT_EQ(Tra(args(tmp / "whole", {})).code, 0);
  EXPECT_EQ(ReadText(tmp / ("whole/" + result)), ReadText(dir + "/" + result));
}

TEST(CheckpointTest, AFreshOptimisationDoesNotDiscardACheckpointSilently) {
  TempDir tmp;
  ExpectACheckpointIsNotDiscardedSilently(
      tmp, [](const std::string& dir, std::vector<std::string> extra) { return OptimizeArgs(dir, extra); },
      "--interrupt-after=4", "history.csv");
}

TEST(CheckpointTest, AFreshSweepDoesNotDiscardACheckpointSilently) {
  TempDir tmp;
  ExpectACheckpointIsNotDiscardedSilently(
      tmp, [](const std::string& dir, std::vector<std::string> extra) { return ParetoArgs(dir, extra); },
      "--interrupt-after=12", "front.csv");
}

}  // namespace
}  // namespace tra::optimize

namespace tra::optimize {
namespace {

// The runs ("optimize"; "pid", "aismc") DIR/checkpoint.json holds, in sweep order, each
// with its evaluations and the last evaluation index; empty while there is
// none (or it cannot be read).
struct SavedRun {
  std::string name;
  long evaluations = 0, last = -1;
};
std::vector<SavedRun> CheckpointedRuns(const std::string& dir) {
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadText(dir + "/checkpoint.json"));
    std::vector<SavedRun> runs;
    for (const auto& r : j.at("runs")) {
      SavedRun run{r.at("name").get<std::string>(), static_cast<long>(r.at("evaluations").size()), -1};
      for (const auto& e : r.at("evaluations")) run.last = std::max(run.last, e.at("index").get<long>());
      runs.push_back(run);
    }
    return runs;
  } catch (const std::exception&) {
    return {};
  }
}

// Runs `tra ARGS` as a child process writing into `dir` and kills it by
// SIGKILL (no handler runs) as soon as a checkpoint can be read there: the
// runs of that checkpoint (empty if none came) and the child's exit code.
std::pair<std::vector<SavedRun>, int> KillAfterThePeriodicCheckpoint(const TempDir& tmp, std::vector<std::string> args,
                                                                     const std::string& dir) {
  args.insert(args.begin(), TRA_EXECUTABLE);
  const pid_t pid = Spawn(args, {}, tmp / "out.txt", tmp / "err.txt");
  if (pid <= 0) return {{}, -1};
  std::vector<SavedRun> saved;
  for (int i = 0; i < 4000 && saved.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    saved = CheckpointedRuns(dir);
  }
  ::kill(pid, SIGKILL);
  return {saved, Wait(pid)};
}

// A running optimisation saves its checkpoint every kCheckpointEvaluations
// evaluations: killed by SIGKILL (no handler runs) after the first such save,
// it leaves a checkpoint with at least that many evaluations, and --resume
// ends with the history.csv and best.ini of an uninterrupted run.
TEST(CheckpointTest, SigkillLosesOnlyTheEvaluationsSinceThePeriodicCheckpoint) {
  TempDir tmp;
  const std::vector<std::string> study = {"--sim.t_end=5", "--optimize.seeds=4", "--optimize.threads=1",
                                          "--optimize.params=k1,k2,Gamma", "--optimize.max_evals=300",
                                          "--optimize.xtol_rel=0", "--optimize.ftol_rel=0",
                                          "--optimize.validate=false", "--no-figures"};
  auto command = [&](const std::string& dir, std::vector<std::string> extra) {
    std::vector<std::string> args = {"optimize"};
    args.insert(args.end(), study.begin(), study.end());
    args.push_back("--out");
    args.push_back(dir);
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const std::string dir = tmp / "cut";
  const auto [saved, code] = KillAfterThePeriodicCheckpoint(tmp, command(dir, {}), dir);
  ASSERT_FALSE(saved.empty()) << "no periodic checkpoint while the optimisation ran";
  ASSERT_EQ(code, 128 + SIGKILL) << "the optimisation finished before the signal arrived: make it longer";
  EXPECT_FALSE(std::filesystem::exists(dir + "/result.json"));
  const auto runs = CheckpointedRuns(dir);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_GE(runs[0].last, kCheckpointEvaluations - 1) << "the periodic checkpoint came too early";

  const Outcome resumed = Tra(command(dir, {"--resume"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/checkpoint.json"));
  ASSERT_EQ(Tra(command(tmp / "whole", {})).code, 0);
  EXPECT_EQ(ReadText(tmp / "whole/history.csv"), ReadText(dir + "/history.csv"));
  EXPECT_EQ(ReadText(tmp / "whole/best.ini"), ReadText(dir + "/best.ini"));
  EXPECT_EQ(JsonWithoutTiming(tmp / "whole/result.json"), JsonWithoutTiming(dir + "/result.json"));
}

}  // namespace
}  // namespace tra::optimize

namespace tra::optimize {
namespace {

// The rows of front.csv of one controller.
std::string FrontRows(const std::string& csv, const std::string& controller) {
  std::istringstream in(csv);
  std::string rows, line;
  while (std::getline(in, line))
    if (line.rfind(controller + ",", 0) == 0) rows += line + "\n";
  return rows;
}

// A running sweep saves its checkpoint every kCheckpointEvaluations
// evaluations over all its fronts: here the first front takes 91, so the
// first save holds it whole and the start of the second. Killed by SIGKILL
// (no handler runs) after that save, --resume ends with the front.csv and
// pareto.json (timing aside) of an uninterrupted sweep. That the resumed run
// takes its evaluations from the checkpoint, of both fronts, is seen by
// swapping the samples of two early evaluations of each front in a copy (its
// checksum made anew): both fronts of the copy then differ.
TEST(CheckpointTest, SigkillDuringASweepLosesOnlyTheEvaluationsSinceThePeriodicCheckpoint) {
  TempDir tmp;
  auto command = [&](const std::string& dir, std::vector<std::string> extra) {
    std::vector<std::string> args = {"pareto", "--sim.t_end=3", "--optimize.seeds=2", "--optimize.threads=1",
                                     "--pareto.points=3", "--pareto.max_evals=20", "--pareto.anchor_max_evals=25",
                                     "--optimize.params=kP,kD,k1,k2", "--no-figures", "--out", dir};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const std::string dir = tmp / "cut";
  const auto [first, code] = KillAfterThePeriodicCheckpoint(tmp, command(dir, {}), dir);
  ASSERT_FALSE(first.empty()) << "no periodic checkpoint while the sweep ran";
  ASSERT_EQ(code, 128 + SIGKILL) << "the sweep finished before the signal arrived: make it longer";
  EXPECT_FALSE(std::filesystem::exists(dir + "/pareto.json"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/front.csv"));
  const std::vector<SavedRun> saved = CheckpointedRuns(dir);
  ASSERT_EQ(saved.size(), 2u) << "the checkpoint holds the finished front and the one in progress";
  EXPECT_EQ(saved[0].name, "pid");
  EXPECT_EQ(saved[0].last, 90) << "the first front is saved whole";
  EXPECT_EQ(saved[1].name, "aismc");
  EXPECT_GE(saved[0].last + 1 + saved[1].last + 1, kCheckpointEvaluations) << "the periodic checkpoint came too early";
  ASSERT_GE(saved[1].evaluations, 3);

  // The copy with swapped answers.
  const std::string poisoned = tmp / "poisoned";
  std::filesystem::copy(dir, poisoned);
  nlohmann::json j = nlohmann::json::parse(ReadText(poisoned + "/checkpoint.json"));
  for (auto& run : j["runs"]) {
    auto& e = run["evaluations"];
    std::swap(e[1]["samples"], e[2]["samples"]);  // the first two after the start
  }
  j.erase("checksum");
  const std::string content = j.dump(1);
  j["checksum"] = tra::montecarlo::Hex64(tra::montecarlo::Fnv1a(content.data(), content.size()));
  WriteText(poisoned + "/checkpoint.json", j.dump(1) + "\n");

  const Outcome resumed = Tra(command(dir, {"--resume"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/checkpoint.json"));
  ASSERT_EQ(Tra(command(tmp / "whole", {})).code, 0);
  const std::string whole = ReadText(tmp / "whole/front.csv");
  EXPECT_EQ(whole, ReadText(dir + "/front.csv"));
  EXPECT_EQ(JsonWithoutTiming(tmp / "whole/pareto.json"), JsonWithoutTiming(dir + "/pareto.json"));

  const Outcome swapped = Tra(command(poisoned, {"--resume"}));
  ASSERT_EQ(swapped.code, 0) << swapped.err;
  const std::string changed = ReadText(poisoned + "/front.csv");
  for (const char* controller : {"pid", "aismc"})
    EXPECT_NE(FrontRows(whole, controller), FrontRows(changed, controller))
        << "the " << controller << " front was not answered from the checkpoint";
}

}  // namespace
}  // namespace tra::optimize
