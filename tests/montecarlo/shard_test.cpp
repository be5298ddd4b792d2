// Shards of a study (--mc.shard=K/N), each run as its own process, and their
// merge (--merge): the merged folder against one unsharded run of the same
// study, the run ranges against their closed form, and every refusal.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "helpers.hpp"

namespace tra::montecarlo {
namespace {

namespace fs = std::filesystem;
using namespace tra::montecarlo::testing;

// The fields of summary.json the merge may change: the only ones that depend
// on the machine, the threads, the ranks and how the runs were split.
const std::vector<std::string> kPerformanceFields = {"performance"};

std::string SummaryWithout(const std::string& dir, const std::vector<std::string>& fields) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(ReadText(dir + "/summary.json"));
  for (const std::string& f : fields) j.erase(f);
  return j.dump(1);
}

// report.md up to its Performance section (the last: the wall times), the folder's own name as DIR.
std::string ReportWithoutPerformance(const std::string& dir) {
  std::string md = ReadText(dir + "/report.md");
  md = md.substr(0, md.find("## Performance"));
  for (size_t at; (at = md.find(dir)) != std::string::npos;) md.replace(at, dir.size(), "DIR");
  return md;
}

nlohmann::json ShardJson(const std::string& dir) { return nlohmann::json::parse(ReadText(dir + "/shard.json")); }

// Runs `tra ARGS` for shards 1..n at once, each its own process; their exit codes.
std::vector<int> RunShards(const TempDir& tmp, const std::vector<std::string>& args, int n, const std::string& name) {
  std::vector<pid_t> pids;
  for (int k = 1; k <= n; ++k) {
    std::vector<std::string> argv = {TRA_EXECUTABLE};
    argv.insert(argv.end(), args.begin(), args.end());
    const std::string dir = tmp / (name + std::to_string(k));
    for (const std::string& a : {"--mc.shard=" + std::to_string(k) + "/" + std::to_string(n), std::string("--out"), dir})
      argv.push_back(a);
    pids.push_back(Spawn(argv, {}, dir + ".out", dir + ".err"));
  }
  std::vector<int> codes;
  for (pid_t pid : pids) codes.push_back(pid > 0 ? Wait(pid) : -1);
  return codes;
}

std::vector<std::string> MergeArgs(const TempDir& tmp, const std::string& name, const std::vector<int>& ks,
                                   const std::string& out) {
  std::vector<std::string> args = {"montecarlo", "--merge"};
  for (int k : ks) args.push_back(tmp / (name + std::to_string(k)));
  for (const std::string& a : {std::string("--out"), out, std::string("--no-progress")}) args.push_back(a);
  return args;
}

// Case 1 with three of its inputs sampled: 24 samples, 4 shards of 6.
std::vector<std::string> Case1Study() {
  return {"montecarlo",
          TRA_SOURCE_DIR "/studies/case1.ini",
          "--mc.runs=24",
          "--mc.seed=7",
          "--mc.threads=1",
          "--uncertain.mass.m=uniform(2, 4)",
          "--uncertain.mass.mu_k=uniform(0.05, 0.08)",
          "--uncertain.mass.l_init=uniform(-0.3, 0.1)",
          "--no-progress"};
}

void ExpectMergedEqualsWhole(const std::string& whole, const std::string& merged) {
  EXPECT_EQ(ReadText(whole + "/runs.csv"), ReadText(merged + "/runs.csv"));  // byte for byte
  EXPECT_EQ(SummaryWithout(whole, kPerformanceFields), SummaryWithout(merged, kPerformanceFields));
  EXPECT_EQ(ReadText(whole + "/envelope.csv"), ReadText(merged + "/envelope.csv"));
  EXPECT_EQ(ReadText(whole + "/study.ini"), ReadText(merged + "/study.ini"));
}

TEST(ShardTest, FourShardsOfACase1StudyMergeIntoTheSingleRun) {
  TempDir tmp;
  std::vector<std::string> whole = Case1Study();
  for (const char* a : {"--no-figures", "--out"}) whole.push_back(a);
  whole.push_back(tmp / "whole");
  const Outcome single = Tra(whole);
  ASSERT_EQ(single.code, 0) << single.err;
  const std::vector<int> codes = RunShards(tmp, Case1Study(), 4, "shard");
  ASSERT_EQ(codes, std::vector<int>(4, 0)) << ReadText(tmp / "shard1.err");
  // Shard K of 4 holds runs floor((K-1) 24 / 4) .. floor(K 24 / 4) - 1, rows of every controller.
  for (int k = 1; k <= 4; ++k) {
    const std::string dir = tmp / ("shard" + std::to_string(k));
    const nlohmann::json j = ShardJson(dir);
    EXPECT_EQ(j["first_run"], 6 * (k - 1));
    EXPECT_EQ(j["end_run"], 6 * k);
    EXPECT_TRUE(j["finished"].get<bool>());
    EXPECT_EQ(CsvRows(dir + "/runs.csv").size(), 12u);
    EXPECT_FALSE(fs::exists(dir + "/summary.json"));
    EXPECT_NE(ReadText(dir + ".out").find("shard " + std::to_string(k) + "/4: runs " + std::to_string(6 * (k - 1))),
              std::string::npos);
  }
  std::vector<std::string> merge = MergeArgs(tmp, "shard", {3, 1, 4, 2}, tmp / "merged");  // any order
  merge.push_back("--no-figures");
  const Outcome merged = Tra(merge);
  ASSERT_EQ(merged.code, 0) << merged.err;
  EXPECT_NE(merged.out.find("merged 4 shards"), std::string::npos) << merged.out;
  ExpectMergedEqualsWhole(tmp / "whole", tmp / "merged");
  EXPECT_EQ(ReportWithoutPerformance(tmp / "whole"), ReportWithoutPerformance(tmp / "merged"));
  const auto perf = nlohmann::json::parse(ReadText(tmp / "merged/summary.json"))["performance"];
  EXPECT_EQ(perf["shards"], 4);
  EXPECT_EQ(perf["session_runs"], 24);
  EXPECT_NE(ReadText(tmp / "merged/report.md").find("summed over the shards"), std::string::npos);
}

// A Sobol study of 3 inputs: 6 base rows of k + 2 = 5 runs; 4 shards hold
// rows floor((K-1) 6 / 4) .. floor(K 6 / 4) - 1, i.e. rows {0}, {1, 2}, {3}, {4, 5}.
TEST(ShardTest, ASobolStudySplitsByWholeBaseRows) {
  TempDir tmp;
  std::vector<std::string> study = Case1Study();
  study[2] = "--mc.runs=30";
  for (const char* a : {"--mc.sensitivity=sobol", "--mc.sampling=sobol", "--no-report"}) study.push_back(a);
  std::vector<std::string> whole = study;
  whole.push_back("--out");
  whole.push_back(tmp / "whole");
  ASSERT_EQ(Tra(whole).code, 0);
  ASSERT_EQ(RunShards(tmp, study, 4, "sobol"), std::vector<int>(4, 0)) << ReadText(tmp / "sobol1.err");
  const std::map<int, std::pair<int, int>> rows = {{1, {0, 1}}, {2, {1, 3}}, {3, {3, 4}}, {4, {4, 6}}};
  for (const auto& [k, r] : rows) {
    const nlohmann::json j = ShardJson(tmp / ("sobol" + std::to_string(k)));
    EXPECT_EQ(j["first_run"], 5 * r.first) << k;
    EXPECT_EQ(j["end_run"], 5 * r.second) << k;
  }
  std::vector<std::string> merge = MergeArgs(tmp, "sobol", {1, 2, 3, 4}, tmp / "merged");
  merge.push_back("--no-report");
  const Outcome merged = Tra(merge);
  ASSERT_EQ(merged.code, 0) << merged.err;
  ExpectMergedEqualsWhole(tmp / "whole", tmp / "merged");
  EXPECT_TRUE(nlohmann::json::parse(ReadText(tmp / "merged/summary.json")).contains("sobol"));
}

// --- Refusals, on a small study run in this process ---

const char* kSmall =
    "[sim]\nt_end = 0.3\n\n[mc]\nruns = 8\nseed = 3\nthreads = 1\n\n[uncertain]\nmass.m = uniform(2, 4)\n";

class ShardRefusal : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteText(tmp_ / "study.ini", kSmall);
    for (int k = 1; k <= 4; ++k) ASSERT_EQ(Shard(k, 4, "s" + std::to_string(k)).code, 0);
    fs::create_directories(tmp_ / "out");
    WriteText(tmp_ / "out/keep.txt", "an earlier result\n");
  }
  Outcome Shard(int k, int n, const std::string& dir, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"montecarlo", tmp_ / "study.ini", "--mc.shard=" + std::to_string(k) + "/" +
                                                                           std::to_string(n),
                                     "--out", tmp_ / dir, "--no-progress"};
    args.insert(args.end(), extra.begin(), extra.end());
    return Tra(args);
  }
  Outcome Merge(const std::vector<std::string>& dirs, const std::string& out = "out") {
    std::vector<std::string> args = {"montecarlo", "--merge"};
    for (const std::string& d : dirs) args.push_back(tmp_ / d);
    for (const std::string& a : {std::string("--out"), tmp_ / out, std::string("--no-report")}) args.push_back(a);
    return Tra(args);
  }
  // Exit 2, the message names `what` (a folder) and the rule, and --out holds only what it held.
  void ExpectRefused(const Outcome& o, const std::string& what, const std::string& rule) {
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_NE(o.err.find(what), std::string::npos) << o.err;
    EXPECT_NE(o.err.find(rule), std::string::npos) << o.err;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(tmp_ / "out")) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"keep.txt"});
    EXPECT_EQ(ReadText(tmp_ / "out/keep.txt"), "an earlier result\n");
  }
  TempDir tmp_;
};

TEST_F(ShardRefusal, TheFourShardsMerge) {
  ASSERT_EQ(Tra({"montecarlo", tmp_ / "study.ini", "--out", tmp_ / "whole", "--no-report", "--no-progress"}).code, 0);
  const Outcome o = Merge({"s1", "s2", "s3", "s4"}, "merged");
  ASSERT_EQ(o.code, 0) << o.err;
  ExpectMergedEqualsWhole(tmp_ / "whole", tmp_ / "merged");
}

TEST_F(ShardRefusal, AShardOfAnotherStudy) {
  ASSERT_EQ(Shard(2, 4, "other", {"--uncertain.mass.m=uniform(2, 5)"}).code, 0);
  ExpectRefused(Merge({"s1", "other", "s3", "s4"}), tmp_ / "other", "a shard of another study (study hash");
}

TEST_F(ShardRefusal, AShardWithOtherRuns) {
  ASSERT_EQ(Shard(2, 4, "seed", {"--mc.seed=4"}).code, 0);
  ExpectRefused(Merge({"s1", "seed", "s3", "s4"}), tmp_ / "seed", "mc.seed = 4");
  ASSERT_EQ(Shard(2, 4, "runs", {"--mc.runs=12"}).code, 0);
  ExpectRefused(Merge({"s1", "runs", "s3", "s4"}), tmp_ / "runs", "mc.runs = 12");
  ASSERT_EQ(Shard(2, 4, "lhs", {"--mc.sampling=lhs"}).code, 0);
  ExpectRefused(Merge({"s1", "lhs", "s3", "s4"}), tmp_ / "lhs", "mc.sampling = \"lhs\"");
  ASSERT_EQ(Shard(2, 4, "title", {"--mc.title=Another"}).code, 0);
  ExpectRefused(Merge({"s1", "title", "s3", "s4"}), tmp_ / "title", "study.ini differs");
  ASSERT_EQ(Shard(1, 2, "half", {}).code, 0);
  ExpectRefused(Merge({"s1", "half", "s3", "s4"}), tmp_ / "half", "is one of 4");
}

TEST_F(ShardRefusal, OverlappingAndMissingShards) {
  fs::copy(tmp_ / "s2", tmp_ / "again", fs::copy_options::recursive);
  ExpectRefused(Merge({"s1", "s2", "again", "s3", "s4"}), tmp_ / "again", "both hold shard 2/4 (runs 2..3): overlapping");
  ExpectRefused(Merge({"s3", "s1"}), "shards 2, 4 of 4 missing", "every shard 1..4");
}

TEST_F(ShardRefusal, AnUnfinishedShardUntilItIsResumed) {
  ASSERT_EQ(Shard(3, 4, "cut", {"--interrupt-after=5"}).code, 130);
  ExpectRefused(Merge({"s1", "s2", "cut", "s4"}), tmp_ / "cut", "is unfinished: complete it with tra montecarlo --resume");
  const Outcome resumed = Tra({"montecarlo", "--resume", tmp_ / "cut", "--no-progress"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(ReadText(tmp_ / "cut/runs.csv"), ReadText(tmp_ / "s3/runs.csv"));
  EXPECT_EQ(Merge({"s1", "s2", "cut", "s4"}, "merged").code, 0);
  const Outcome again = Tra({"montecarlo", "--resume", tmp_ / "cut"});
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("the shard there is finished"), std::string::npos) << again.err;
}

TEST_F(ShardRefusal, AFolderThatIsNotAShard) {
  ASSERT_EQ(Tra({"montecarlo", tmp_ / "study.ini", "--out", tmp_ / "whole", "--no-report", "--no-progress"}).code, 0);
  ExpectRefused(Merge({"s1", "whole", "s3", "s4"}), tmp_ / "whole", "not a shard folder (it holds a whole study)");
  ExpectRefused(Merge({"whole", "s2", "s3", "s4"}), tmp_ / "whole", "not a shard folder");
  fs::create_directories(tmp_ / "empty");
  ExpectRefused(Merge({"s1", "s2", "empty", "s4"}), tmp_ / "empty", "not a shard folder (no shard.json)");
  // A shard.json that is not a shard's.
  fs::copy(tmp_ / "s2", tmp_ / "broken", fs::copy_options::recursive);
  WriteText(tmp_ / "broken/shard.json", "{\"format\": \"tra-montecarlo-shard-1\", \"study_hash\": 7}\n");
  ExpectRefused(Merge({"s1", "broken", "s3", "s4"}), tmp_ / "broken", "'study_hash' is missing or of the wrong type");
  WriteText(tmp_ / "broken/shard.json", "[1, 2]\n");
  ExpectRefused(Merge({"s1", "broken", "s3", "s4"}), tmp_ / "broken", "is not a tra montecarlo shard's");
  // A shard whose runs.csv changed after it finished.
  WriteText(tmp_ / "s4/runs.csv", ReadText(tmp_ / "s4/runs.csv") + "\n");
  ExpectRefused(Merge({"s1", "s2", "s3", "s4"}), tmp_ / "s4", "is not the one its shard.json records");
}

TEST_F(ShardRefusal, ShardNumbersOutOfRange) {
  for (const char* shard : {"0/4", "5/4", "a/b", "4", "2/0"}) {
    SCOPED_TRACE(shard);
    const Outcome o = Tra({"montecarlo", tmp_ / "study.ini", std::string("--mc.shard=") + shard, "--out",
                           tmp_ / "never", "--no-progress"});
    EXPECT_EQ(o.code, 2);
    EXPECT_NE(o.err.find("mc.shard must read K/N with whole numbers 1 <= K <= N, is '" + std::string(shard) + "'"),
              std::string::npos)
        << o.err;
    EXPECT_FALSE(fs::exists(tmp_ / "never"));
  }
  const Outcome o = Shard(1, 9, "never");  // 8 runs cannot make 9 shards
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("mc.shard=1/9: N must not exceed the runs (8)"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(tmp_ / "never"));
}

TEST_F(ShardRefusal, AnOutThatIsAShardOrHoldsAnInterruptedStudy) {
  ExpectRefused(Merge({"s1", "s2", "s3", "s4"}, "s3"), tmp_ / "s3", "the merged study goes into a folder of its own");
  EXPECT_TRUE(ShardJson(tmp_ / "s3")["finished"].get<bool>());
  ASSERT_EQ(Tra({"montecarlo", tmp_ / "study.ini", "--out", tmp_ / "cut", "--interrupt-after=3", "--no-report",
                 "--no-progress"})
                .code,
            130);
  const std::string checkpoint = ReadText(tmp_ / "cut/checkpoint.json");
  ExpectRefused(Merge({"s1", "s2", "s3", "s4"}, "cut"), tmp_ / "cut", "holds an interrupted study");
  EXPECT_EQ(ReadText(tmp_ / "cut/checkpoint.json"), checkpoint);
  EXPECT_FALSE(fs::exists(tmp_ / "cut/summary.json"));
  // A finished study at --out is replaced by the merged one, as a new study replaces it.
  ASSERT_EQ(Tra({"montecarlo", tmp_ / "study.ini", "--mc.seed=9", "--out", tmp_ / "old", "--no-report",
                 "--no-progress"})
                .code,
            0);
  ASSERT_EQ(Merge({"s1", "s2", "s3", "s4"}, "old").code, 0);
  ASSERT_EQ(Tra({"montecarlo", tmp_ / "study.ini", "--out", tmp_ / "whole", "--no-report", "--no-progress"}).code, 0);
  ExpectMergedEqualsWhole(tmp_ / "whole", tmp_ / "old");
}

}  // namespace
}  // namespace tra::montecarlo
