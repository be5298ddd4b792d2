// `tra montecarlo` end to end: invariance to threads, replay, resume after
// an interruption (simulated and by a real SIGINT), failure accounting, the
// statistics against runs.csv, the report, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <map>
#include <regex>

#include "helpers.hpp"
#include "model/options.hpp"
#include "montecarlo/stats.hpp"

namespace tra::montecarlo {
namespace {

using namespace tra::montecarlo::testing;

std::vector<std::string> StudyArgs(const TempDir& tmp, const char* text, const std::string& out,
                                   std::vector<std::string> extra = {}) {
  WriteText(tmp / "study.ini", text);
  std::vector<std::string> args = {"montecarlo", tmp / "study.ini", "--out", out, "--no-report", "--no-progress"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

void ExpectSameStudy(const std::string& a, const std::string& b) {
  EXPECT_EQ(ReadText(a + "/runs.csv"), ReadText(b + "/runs.csv"));
  EXPECT_EQ(SummaryWithoutPerformance(a), SummaryWithoutPerformance(b));
  EXPECT_EQ(ReadText(a + "/envelope.csv"), ReadText(b + "/envelope.csv"));
  EXPECT_EQ(ReadText(a + "/study.ini"), ReadText(b + "/study.ini"));
}

TEST(MontecarloTest, ThreadCountDoesNotChangeTheResult) {
  TempDir tmp;
  for (const char* sampling : {"random", "lhs", "sobol"}) {
    SCOPED_TRACE(sampling);
    const std::string s = std::string("--mc.sampling=") + sampling;
    for (int threads : {1, 2, 3}) {
      const Outcome o = Tra(StudyArgs(tmp, kSixInputStudy, tmp / ("t" + std::to_string(threads)),
                                      {s, "--mc.threads=" + std::to_string(threads)}));
      ASSERT_EQ(o.code, 0) << o.err;
    }
    ExpectSameStudy(tmp / "t1", tmp / "t2");
    ExpectSameStudy(tmp / "t1", tmp / "t3");
    const auto perf = nlohmann::json::parse(ReadText(tmp / "t3/summary.json"))["performance"];
    EXPECT_EQ(perf["threads_per_rank"], 3);
  }
}

// The two integrators, CVODE Adams at its default tolerance and the
// explicit dopri5, on the same study (the loss-of-control one: stick, stop
// and saturation events, runs that diverge): the same status and failure
// verdict on every row, and every metric equal within 1e-6 max(1, |value|) (both are
// within about 1e-9 of the exact solution, tests/sim/accuracy_test.cpp).
TEST(MontecarloTest, Dopri5AndCvodeGiveTheSameStudy) {
  TempDir tmp;
  ASSERT_EQ(Tra(StudyArgs(tmp, kLossOfControlStudy, tmp / "adams")).code, 0);
  ASSERT_EQ(Tra(StudyArgs(tmp, kLossOfControlStudy, tmp / "dopri5", {"--sim.method=dopri5"})).code, 0);
  std::vector<std::string> header;
  const auto a = CsvRows(tmp / "adams/runs.csv", &header);
  const auto d = CsvRows(tmp / "dopri5/runs.csv");
  ASSERT_EQ(a.size(), d.size());
  ASSERT_EQ(a.size(), 80u);
  const size_t status = Column(header, "status"), failed = Column(header, "failed");
  int completed = 0, lost = 0;
  for (size_t r = 0; r < a.size(); ++r) {
    SCOPED_TRACE("row " + std::to_string(r));
    ASSERT_EQ(a[r][status], d[r][status]);
    EXPECT_EQ(a[r][failed], d[r][failed]);
    if (a[r][status] != "ok") continue;
    ++completed;
    if (a[r][failed] == "1") ++lost;
    for (const char* metric : {"rmse_deg", "effort", "tv_u", "max_abs_u", "saturated_fraction", "max_abs_phi_deg",
                               "max_abs_e_deg", "final_abs_e_deg", "departure_deg", "mass_events"}) {
      const double x = std::stod(a[r][Column(header, metric)]), y = std::stod(d[r][Column(header, metric)]);
      EXPECT_NEAR(x, y, 1e-6 * std::max(1.0, std::fabs(x))) << metric;
    }
  }
  // The study exercises both outcomes.
  EXPECT_GT(completed, 20);
  EXPECT_GT(lost, 0);
  EXPECT_LT(lost, completed);
}

TEST(MontecarloTest, RowsHoldSeedsInputsAndEveryMetric) {
  TempDir tmp;
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, tmp / "mc")).code, 0);
  std::vector<std::string> header;
  const auto rows = CsvRows(tmp / "mc/runs.csv", &header);
  const std::vector<std::string> expected = {
      "run", "controller", "seed", "mass.m", "mass.l_init", "mass.mu_k", "sensor.noise_std_deg", "mass.friction",
      "actuator.u_max", "status", "failed", "lost_control", "rmse_deg", "rmse_rad", "effort", "tv_u", "max_abs_u",
      "saturated_fraction", "overshoot_pct", "settling_time", "max_abs_phi_deg", "max_abs_e_deg", "final_abs_e_deg",
      "departure_deg", "mass_events", "message"};
  EXPECT_EQ(header, expected);
  ASSERT_EQ(rows.size(), 60u);
  for (size_t r = 0; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r][0], std::to_string(r / 2));
    EXPECT_EQ(rows[r][1], r % 2 ? "aismc" : "pid");
    // Paired: both controllers of a sample share its seed and its inputs.
    if (r % 2) {
      EXPECT_EQ(std::vector<std::string>(rows[r].begin() + 2, rows[r].begin() + 9),
                std::vector<std::string>(rows[r - 1].begin() + 2, rows[r - 1].begin() + 9));
    }
  }
  // The seeds differ from run to run.
  EXPECT_NE(rows[0][2], rows[2][2]);
}

TEST(MontecarloTest, ReplayEqualsItsRowAndItsStudyFileReproducesIt) {
  TempDir tmp;
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, tmp / "mc", {"--mc.sampling=lhs"})).code, 0);
  const Outcome r = Tra({"montecarlo", "--replay", tmp / "mc", "--run", "17", "--out", tmp / "replay"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("run 17: the replay equals its rows in"), std::string::npos) << r.out;
  // The full trajectory: one row per sample, N + 1 = 401 plus the header.
  const std::string trajectory = ReadText(tmp / "replay/aismc/trajectory.csv");
  EXPECT_EQ(std::count(trajectory.begin(), trajectory.end(), '\n'), 402);
  // The emitted study file, run by tra simulate, gives the row's metrics exactly.
  const Outcome s = Tra({"simulate", tmp / "replay/pid/study.ini", "--out", tmp / "sim"});
  ASSERT_EQ(s.code, 0) << s.err;
  const auto summary = nlohmann::json::parse(ReadText(tmp / "sim/summary.json"));
  std::vector<std::string> header;
  const auto rows = CsvRows(tmp / "mc/runs.csv", &header);
  const auto& row = rows[2 * 17];
  ASSERT_EQ(row[1], "pid");
  for (const char* metric : {"rmse_deg", "effort", "tv_u", "max_abs_u"})
    EXPECT_EQ(FormatDouble(summary["metrics"][metric].get<double>()), row[Column(header, metric)]) << metric;
  // Out of range, or a different study: refused.
  EXPECT_EQ(Tra({"montecarlo", "--replay", tmp / "mc", "--run", "30", "--out", tmp / "r2"}).code, 2);
  EXPECT_EQ(Tra({"montecarlo", "--replay", tmp / "mc", "--run", "3", "--out", tmp / "r2", "--mass.m=2"}).code, 2);
}

TEST(MontecarloTest, ReplayDetectsARowThatDiffers) {
  TempDir tmp;
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, tmp / "mc")).code, 0);
  std::string csv = ReadText(tmp / "mc/runs.csv");
  const size_t line = csv.find("\n4,pid,");
  ASSERT_NE(line, std::string::npos);
  const size_t ok = csv.find(",ok,", line);
  const size_t metric = csv.find(',', ok + 6) + 1;  // first metric of the row
  csv.insert(metric, "1");
  WriteText(tmp / "mc/runs.csv", csv);
  const Outcome r = Tra({"montecarlo", "--replay", tmp / "mc", "--run", "4", "--out", tmp / "replay"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("differs from its rows"), std::string::npos) << r.err;
}

TEST(MontecarloTest, ResumeAfterAnInterruptionEqualsAnUninterruptedStudy) {
  TempDir tmp;
  for (const char* sampling : {"random", "lhs", "sobol"}) {
    SCOPED_TRACE(sampling);
    const std::string s = std::string("--mc.sampling=") + sampling;
    const std::string whole = tmp / (std::string("whole_") + sampling);
    const std::string cut = tmp / (std::string("cut_") + sampling);
    ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, whole, {s})).code, 0);
    const Outcome first = Tra(StudyArgs(tmp, kSixInputStudy, cut, {s, "--interrupt-after=11", "--mc.threads=2"}));
    ASSERT_EQ(first.code, 130) << first.err;
    EXPECT_NE(first.err.find("runs 0..10 of 30 saved"), std::string::npos) << first.err;
    EXPECT_TRUE(std::filesystem::exists(cut + "/checkpoint.json"));
    EXPECT_FALSE(std::filesystem::exists(cut + "/runs.csv"));
    EXPECT_EQ(CsvRows(cut + "/runs.partial.csv").size(), 22u);
    // A second interruption, then the rest on another thread count.
    const Outcome second = Tra({"montecarlo", "--resume", cut, "--interrupt-after=20", "--no-report", "--no-progress"});
    ASSERT_EQ(second.code, 130) << second.err;
    const Outcome last = Tra({"montecarlo", "--resume", cut, "--mc.threads=3", "--no-report", "--no-progress"});
    ASSERT_EQ(last.code, 0) << last.err;
    ExpectSameStudy(whole, cut);
    EXPECT_FALSE(std::filesystem::exists(cut + "/checkpoint.json"));
    EXPECT_FALSE(std::filesystem::exists(cut + "/runs.partial.csv"));
    EXPECT_EQ(nlohmann::json::parse(ReadText(cut + "/summary.json"))["performance"]["sessions"], 3);
  }
}

// A study with [requirements]: one rho_NAME column per requirement after the
// metrics, the same bytes for any thread count and after a resume (which
// reads the columns back), rho equal to its closed form in a metric
// (always[0,] abs(e_deg) < 10 is 10 - max_abs_e_deg), and in summary.json
// P(rho < 0) with its Wilson interval counted from the rows.
TEST(MontecarloTest, RequirementsColumnsAndSummaryForAnyThreadsAndResume) {
  TempDir tmp;
  const std::string study = std::string(kSixInputStudy) +
                            "\n[requirements]\n"
                            "small = always[0,] abs(e_deg) < 10\n"
                            "track = always[0.3,] abs(e_deg) < 3.5\n"
                            "after = eventually[1,] phi > 0\n";
  const std::string one = tmp / "one", three = tmp / "three", cut = tmp / "cut";
  ASSERT_EQ(Tra(StudyArgs(tmp, study.c_str(), one, {"--mc.threads=1"})).code, 0);
  ASSERT_EQ(Tra(StudyArgs(tmp, study.c_str(), three, {"--mc.threads=3"})).code, 0);
  ExpectSameStudy(one, three);
  ASSERT_EQ(Tra(StudyArgs(tmp, study.c_str(), cut, {"--interrupt-after=11", "--mc.threads=2"})).code, 130);
  ASSERT_EQ(Tra({"montecarlo", "--resume", cut, "--mc.threads=3", "--no-report", "--no-progress"}).code, 0);
  ExpectSameStudy(one, cut);

  std::vector<std::string> header;
  const auto rows = CsvRows(one + "/runs.csv", &header);
  const auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  ASSERT_EQ(header[header.size() - 5], "rho_small");
  ASSERT_EQ(header[header.size() - 4], "rho_track");
  ASSERT_EQ(header[header.size() - 3], "rho_after");
  ASSERT_EQ(header[header.size() - 2], "rho_kept_control");  // the loss-of-control rule, added
  ASSERT_EQ(header[header.size() - 6], "mass_events");
  const auto summary = nlohmann::json::parse(ReadText(one + "/summary.json"));
  for (const std::string controller : {"pid", "aismc"}) {
    std::uint64_t runs = 0, violated = 0;
    for (const auto& row : rows) {
      if (row[column("controller")] != controller) continue;
      ++runs;
      const std::string& rho = row[column("rho_track")];
      if (row[column("status")] != "ok") {
        EXPECT_EQ(rho, "");
        ++violated;
        continue;
      }
      EXPECT_NEAR(std::stod(row[column("rho_small")]), 10 - std::stod(row[column("max_abs_e_deg")]), 1e-12);
      EXPECT_EQ(row[column("rho_after")], "-inf");  // t_end = 0.4: the window [1,] is empty
      violated += std::stod(rho) < 0;
    }
    const auto& r = summary["controllers"][controller]["requirements"]["track"];
    EXPECT_EQ(r["formula"], "always[0.3,] abs(e_deg) < 3.5");
    EXPECT_EQ(r["runs"].get<std::uint64_t>(), runs);
    EXPECT_EQ(r["violations"].get<std::uint64_t>(), violated);
    if (controller == "pid") {  // some runs of each kind, so that the count is tested
      EXPECT_GT(violated, 0u);
      EXPECT_LT(violated, runs);
    }
    double lo = 0, hi = 0;
    WilsonInterval(violated, runs, kZ95, lo, hi);
    EXPECT_DOUBLE_EQ(r["p_violation"].get<double>(), static_cast<double>(violated) / static_cast<double>(runs));
    EXPECT_DOUBLE_EQ(r["p_violation_ci"][0].get<double>(), lo);
    EXPECT_DOUBLE_EQ(r["p_violation_ci"][1].get<double>(), hi);
    const auto& after = summary["controllers"][controller]["requirements"]["after"];
    EXPECT_EQ(after["violations"].get<std::uint64_t>(), runs);
    EXPECT_EQ(after["infinite"], summary["controllers"][controller]["ok"]);
  }
  // A study without requirements has neither the columns nor the key.
  const std::string plain = tmp / "plain";
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, plain)).code, 0);
  EXPECT_EQ(ReadText(plain + "/runs.csv").find("rho_"), std::string::npos);
  EXPECT_FALSE(nlohmann::json::parse(ReadText(plain + "/summary.json"))["controllers"]["pid"].contains("requirements"));
}

TEST(MontecarloTest, ResumeRefusesWhatItCannotContinue) {
  TempDir tmp;
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, tmp / "cut", {"--interrupt-after=5"})).code, 130);
  // Starting afresh over an interrupted study, or changing it on resume.
  Outcome o = Tra(StudyArgs(tmp, kSixInputStudy, tmp / "cut"));
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("holds an interrupted study"), std::string::npos) << o.err;
  o = Tra({"montecarlo", "--resume", tmp / "cut", "--mc.runs=50"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("--mc.runs cannot be changed"), std::string::npos) << o.err;
  // A partial file changed since the interruption.
  const std::string partial = ReadText(tmp / "cut/runs.partial.csv");
  std::string changed = partial;
  changed[changed.size() / 2] = changed[changed.size() / 2] == '1' ? '2' : '1';
  WriteText(tmp / "cut/runs.partial.csv", changed);
  o = Tra({"montecarlo", "--resume", tmp / "cut", "--no-report"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("does not match the checkpoint"), std::string::npos) << o.err;
  WriteText(tmp / "cut/runs.partial.csv", partial);
  ASSERT_EQ(Tra({"montecarlo", "--resume", tmp / "cut", "--no-report", "--no-progress"}).code, 0);
  // Nothing left to resume.
  o = Tra({"montecarlo", "--resume", tmp / "cut"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("is complete"), std::string::npos) << o.err;
  o = Tra({"montecarlo", "--resume", tmp / "nowhere"});
  EXPECT_EQ(o.code, 2);
}

// The results are one set: a failure while they are renamed into place
// (here envelope.csv, the second of the set, cannot replace the folder put
// in its way) leaves no summary.json beside a mix of two studies and no
// temporary; the checkpoint stays, and --resume completes the set.
TEST(MontecarloTest, AFailedFinalWriteLeavesNoSummaryOfAMixedSet) {
  TempDir tmp;
  const std::string dir = tmp / "study";
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, dir)).code, 0);
  const std::string earlier_runs = ReadText(dir + "/runs.csv");
  std::filesystem::remove(dir + "/envelope.csv");
  std::filesystem::create_directories(dir + "/envelope.csv/blocker");
  const Outcome failed = Tra(StudyArgs(tmp, kSixInputStudy, dir, {"--mc.seed=4"}));
  ASSERT_EQ(failed.code, 1) << failed.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  EXPECT_EQ(ReadText(dir + "/runs.csv"), earlier_runs);
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  EXPECT_TRUE(std::filesystem::exists(dir + "/checkpoint.json"));
  std::filesystem::remove_all(dir + "/envelope.csv");
  const Outcome resumed = Tra({"montecarlo", "--resume", dir, "--no-report", "--no-progress"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, tmp / "whole", {"--mc.seed=4"})).code, 0);
  ExpectSameStudy(tmp / "whole", dir);
  EXPECT_FALSE(std::filesystem::exists(dir + "/checkpoint.json"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/runs.partial.csv"));
}

TEST(MontecarloTest, SigintSavesTheFinishedRunsAndResumeCompletesThem) {
  TempDir tmp;
  const char* study =
      "[sim]\nt_end = 1\n\n[mc]\nruns = 2000\nthreads = 1\n\n[uncertain]\nmass.m = uniform(2, 4)\n";
  WriteText(tmp / "study.ini", study);
  const pid_t pid = Spawn({TRA_EXECUTABLE, "montecarlo", tmp / "study.ini", "--out", tmp / "cut", "--no-report"}, {},
                          tmp / "out.txt", tmp / "err.txt");
  ASSERT_GT(pid, 0);
  // Wait until the first runs are written, then interrupt.
  for (int i = 0; i < 400; ++i) {
    bool started = false;
    if (!std::filesystem::exists(tmp / "cut")) {
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
      continue;
    }
    for (const auto& entry : std::filesystem::directory_iterator(tmp / "cut"))
      started = started || entry.path().filename() == "runs.partial.csv";
    if (started) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(pid, SIGINT);
  const int code = Wait(pid);
  const std::string err = ReadText(tmp / "err.txt");
  EXPECT_EQ(err.find('\r'), std::string::npos) << "a progress bar on a stderr that is not a terminal";
  // The study takes about a second on a fast machine, ten times the wait.
  ASSERT_NE(code, 0) << "the study finished before the signal arrived: make it longer";
  ASSERT_EQ(code, 130) << err;
  EXPECT_NE(err.find("interrupted by signal 2"), std::string::npos) << err;
  ASSERT_TRUE(std::filesystem::exists(tmp / "cut/checkpoint.json"));
  const Outcome resumed = Tra({"montecarlo", "--resume", tmp / "cut", "--no-report", "--no-progress"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  ASSERT_EQ(Tra({"montecarlo", tmp / "study.ini", "--out", tmp / "whole", "--no-report", "--no-progress"}).code, 0);
  ExpectSameStudy(tmp / "whole", tmp / "cut");
}

// runs_done of DIR/checkpoint.json, or -1 while there is none (or it is being replaced).
long CheckpointRuns(const std::string& dir) {
  try {
    return nlohmann::json::parse(ReadText(dir + "/checkpoint.json"))["runs_done"].get<long>();
  } catch (const std::exception&) {
    return -1;
  }
}

TEST(MontecarloTest, SigkillLosesOnlyTheRunsSinceTheLastCheckpoint) {
  TempDir tmp;
  // A study from command-line options only, without a report.
  const std::vector<std::string> study = {"--sim.t_end=0.2",     "--mc.runs=2000",      "--mc.threads=1",
                                          "--mc.checkpoint_runs=1", "--uncertain.mass.m=uniform(2, 4)"};
  std::vector<std::string> argv = {TRA_EXECUTABLE, "montecarlo"};
  argv.insert(argv.end(), study.begin(), study.end());
  for (const char* a : {"--out", "", "--no-report"}) argv.push_back(a);
  argv[argv.size() - 2] = tmp / "cut";
  const pid_t pid = Spawn(argv, {}, tmp / "out.txt", tmp / "err.txt");
  ASSERT_GT(pid, 0);
  long saved = -1;
  for (int i = 0; i < 2000 && saved < 64; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    saved = CheckpointRuns(tmp / "cut");
  }
  ::kill(pid, SIGKILL);
  const int code = Wait(pid);
  ASSERT_GE(saved, 64) << "no periodic checkpoint while the study ran";
  // The kill comes after 64 of the 2000 runs: the study is far from its end.
  ASSERT_NE(code, 0) << "the study finished before the signal arrived: make it longer";
  ASSERT_EQ(code, 128 + SIGKILL);
  ASSERT_GE(CheckpointRuns(tmp / "cut"), 64) << "no periodic checkpoint before the kill";
  // The resume goes on from the last checkpoint, as the study was started (no report).
  const Outcome resumed = Tra({"montecarlo", "--resume", tmp / "cut", "--no-progress"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "cut/report.md")) << "--no-report forgotten by --resume";
  for (const auto& entry : std::filesystem::directory_iterator(tmp / "cut"))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  std::vector<std::string> whole = {"montecarlo"};
  whole.insert(whole.end(), study.begin(), study.end());
  for (const std::string& a : {std::string("--out"), tmp / "whole", std::string("--no-report"),
                               std::string("--no-progress")})
    whole.push_back(a);
  ASSERT_EQ(Tra(whole).code, 0);
  ExpectSameStudy(tmp / "whole", tmp / "cut");
}

// The last "N/TOTAL runs" of a progress log, or -1.
long LastProgress(const std::string& log) {
  const size_t slash = log.rfind("/200000 runs");
  if (slash == std::string::npos) return -1;
  const size_t from = log.find_last_not_of("0123456789", slash - 1) + 1;
  return std::stol(log.substr(from, slash - from));
}

// With the default checkpoint interval (mc.checkpoint_s = 2), a SIGKILL
// after a few seconds of a long study keeps most of the runs it finished:
// at most the last 2 s and a block are lost, so the kill comes after 6.5 s
// (after 4.5 s a machine under load could lose half of them by the rule).
TEST(MontecarloTest, SigkillAfterAFewSecondsKeepsMostRuns) {
  TempDir tmp;
  const pid_t pid = Spawn({TRA_EXECUTABLE, "montecarlo", "--sim.t_end=0.5", "--mc.runs=200000", "--mc.threads=1",
                           "--uncertain.mass.m=uniform(2, 4)", "--out", tmp / "cut", "--no-report"},
                          {"TRA_PROGRESS_INTERVAL_S=0.05"}, tmp / "out.txt", tmp / "err.txt");
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(6500));
  const long done = LastProgress(ReadText(tmp / "err.txt"));
  ::kill(pid, SIGKILL);
  ASSERT_EQ(Wait(pid), 128 + SIGKILL) << "the study finished before the signal arrived: make it longer";
  const long saved = CheckpointRuns(tmp / "cut");
  ASSERT_GT(done, 0) << ReadText(tmp / "err.txt");
  EXPECT_GE(saved, done / 2) << "of " << done << " finished runs " << saved << " were saved";
  EXPECT_LE(saved, done + 128);  // a block may finish between the progress line and the kill
  RecordProperty("finished_runs", static_cast<int>(done));
  RecordProperty("saved_runs", static_cast<int>(saved));
}

// Two studies started at the same instant into one --out: the folder lock
// lets exactly one of them run, the other is refused (exit 2) at once, and
// the folder holds one study's set of files.
TEST(MontecarloTest, TwoStudiesIntoOneFolderAtOnceRunOne) {
  TempDir tmp;
  std::vector<pid_t> pids;
  for (const char* runs : {"--mc.runs=300", "--mc.runs=301"})
    pids.push_back(Spawn({TRA_EXECUTABLE, "montecarlo", "--sim.t_end=2", runs, "--mc.threads=1",
                          "--uncertain.mass.m=uniform(2, 4)", "--out", tmp / "mc", "--no-report", "--no-progress"},
                         {}, tmp / (std::string("out") + runs + ".txt"), tmp / (std::string("err") + runs + ".txt")));
  const int a = Wait(pids[0]), b = Wait(pids[1]);
  ASSERT_TRUE((a == 0 && b == 2) || (a == 2 && b == 0)) << "exit codes " << a << " and " << b;
  const std::string loser = tmp / (std::string("err") + (a == 2 ? "--mc.runs=300" : "--mc.runs=301") + ".txt");
  EXPECT_NE(ReadText(loser).find("in use by another tra run"), std::string::npos) << ReadText(loser);
  const std::uint64_t runs = a == 0 ? 300 : 301;
  const auto summary = nlohmann::json::parse(ReadText(tmp / "mc/summary.json"));
  EXPECT_EQ(summary["runs"].get<std::uint64_t>(), runs);
  EXPECT_EQ(CsvRows(tmp / "mc/runs.csv").size(), 2 * runs);
  EXPECT_NE(ReadText(tmp / "mc/study.ini").find("runs = " + std::to_string(runs) + "\n"), std::string::npos);
  for (const auto& entry : std::filesystem::directory_iterator(tmp / "mc")) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
    EXPECT_NE(name, "runs.partial.csv");
  }
}

TEST(MontecarloTest, ProgressGoesToAPipeAsLines) {
  TempDir tmp;
  const std::string command = std::string("TRA_PROGRESS_INTERVAL_S=0.01 ") + TRA_EXECUTABLE +
                              " montecarlo --sim.t_end=0.2 --mc.runs=200 --mc.threads=1 --no-report --out " +
                              tmp / "mc" + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
  ASSERT_EQ(::pclose(pipe), 0) << text;
  EXPECT_NE(text.find("tra montecarlo: ["), std::string::npos) << text;
  EXPECT_NE(text.find("/200 runs"), std::string::npos) << text;
  EXPECT_NE(text.find("runs/s  ETA"), std::string::npos) << text;
  EXPECT_EQ(text.find('\r'), std::string::npos) << "a terminal's bar in a pipe";
}

TEST(MontecarloTest, FailuresAndFaultsAreCountedNeverDropped) {
  TempDir tmp;
  const Outcome o = Tra(StudyArgs(tmp, kLossOfControlStudy, tmp / "mc"));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("warning"), std::string::npos);  // J_m's normal reaches J_m <= 0
  std::vector<std::string> header;
  const auto rows = CsvRows(tmp / "mc/runs.csv", &header);
  ASSERT_EQ(rows.size(), 80u);  // every run, every controller, also the faults
  const auto summary = nlohmann::json::parse(ReadText(tmp / "mc/summary.json"));
  const size_t status = Column(header, "status"), failed = Column(header, "failed");
  const size_t phi = Column(header, "max_abs_phi_deg"), rmse = Column(header, "rmse_deg");
  for (const char* c : {"pid", "aismc"}) {
    SCOPED_TRACE(c);
    std::uint64_t runs = 0, ok = 0, fail = 0, lost = 0, big = 0;
    std::map<std::string, std::uint64_t> by_status;
    for (const auto& row : rows) {
      if (row[1] != c) continue;
      ++runs;
      const bool completed = row[status] == "ok";
      bool f = !completed;
      if (completed) {
        ++ok;
        const bool l = std::stod(row[phi]) > 30, b = std::stod(row[rmse]) > 8;
        lost += l;
        big += b;
        f = l || b;
        EXPECT_TRUE(row.back().empty());
      } else {
        ++by_status[row[status]];
        EXPECT_FALSE(row.back().empty()) << "a fault without its message";
      }
      EXPECT_EQ(row[failed], f ? "1" : "0");
      fail += f;
    }
    const auto& s = summary["controllers"][c];
    EXPECT_EQ(s["runs"], runs);
    EXPECT_EQ(s["ok"], ok);
    EXPECT_EQ(s["failure"]["failed"], fail);
    EXPECT_EQ(s["failure"]["clauses"][0]["violations"], lost);
    EXPECT_EQ(s["failure"]["clauses"][1]["violations"], big);
    EXPECT_EQ(s["faults"]["count"], runs - ok);
    for (const auto& [name, count] : by_status) EXPECT_EQ(s["faults"]["by_status"][name], count);
    // This study has both outcomes, and some refused parameters.
    EXPECT_GT(lost, 0u);
    EXPECT_LT(fail, runs);
    EXPECT_GT(by_status["invalid_parameters"], 0u);
    EXPECT_DOUBLE_EQ(s["failure"]["probability"].get<double>(), static_cast<double>(fail) / runs);
    const double lo = s["failure"]["wilson95"][0], hi = s["failure"]["wilson95"][1];
    EXPECT_LT(lo, static_cast<double>(fail) / runs);
    EXPECT_GT(hi, static_cast<double>(fail) / runs);
  }
}

// The summary's statistics recomputed from runs.csv by brute force.
TEST(MontecarloTest, StatisticsAgreeWithRunsCsv) {
  TempDir tmp;
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, tmp / "mc", {"--mc.runs=60"})).code, 0);
  std::vector<std::string> header;
  const auto rows = CsvRows(tmp / "mc/runs.csv", &header);
  const auto summary = nlohmann::json::parse(ReadText(tmp / "mc/summary.json"));
  const size_t rmse = Column(header, "rmse_deg");
  std::map<std::string, std::vector<double>> values;
  for (const auto& row : rows) values[row[1]].push_back(std::stod(row[rmse]));
  for (const char* c : {"pid", "aismc"}) {
    SCOPED_TRACE(c);
    const auto& v = values[c];
    const auto& s = summary["controllers"][c]["metrics"]["rmse_deg"];
    double mean = 0;
    for (double x : v) mean += x / v.size();
    EXPECT_NEAR(s["mean"].get<double>(), mean, 1e-12 * mean);
    const auto mx = std::max_element(v.begin(), v.end());
    EXPECT_EQ(s["max"]["value"].get<double>(), *mx);
    EXPECT_EQ(s["max"]["run"].get<size_t>(), static_cast<size_t>(mx - v.begin()));
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    for (const auto& [key, q] : {std::pair<const char*, double>{"p5", 0.05}, {"p50", 0.5}, {"p95", 0.95}, {"p99", 0.99}}) {
      const double exact = sorted[static_cast<size_t>(std::floor(q * (sorted.size() - 1)))];
      EXPECT_NEAR(s[key].get<double>(), exact, 1e-3 * exact) << key;
    }
  }
  const auto& d = summary["paired"][0]["metrics"]["rmse_deg"];
  double mean = 0, better = 0;
  for (size_t i = 0; i < values["pid"].size(); ++i) {
    const double diff = values["aismc"][i] - values["pid"][i];
    mean += diff / values["pid"].size();
    better += diff < 0;
  }
  EXPECT_NEAR(d["mean"].get<double>(), mean, 1e-12 * std::fabs(mean) + 1e-15);
  EXPECT_DOUBLE_EQ(d["fraction_aismc_better"].get<double>(), better / values["pid"].size());
  // Spearman's rho of every input with rmse_deg, recomputed from the columns
  // of runs.csv (a choice of words by its index): mid-ranks by brute force,
  // where values in one sketch bin (0.1 % wide) count as tied as the summary
  // documents, then Pearson's r of the ranks.
  const std::vector<std::string> inputs = {"mass.m",        "mass.l_init",   "mass.mu_k", "sensor.noise_std_deg",
                                           "mass.friction", "actuator.u_max"};
  auto mid_ranks = [](const std::vector<double>& v) {
    const QuantileSketch bins(1e-3);  // kMetricSketchAlpha of the summary
    std::vector<double> r(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      double below = 0, equal = 0;
      for (double w : v) {
        below += bins.BinOf(w) < bins.BinOf(v[i]);
        equal += bins.BinOf(w) == bins.BinOf(v[i]);
      }
      r[i] = below + (equal + 1) / 2;
    }
    return r;
  };
  auto pearson = [](const std::vector<double>& x, const std::vector<double>& y) {
    const double n = static_cast<double>(x.size());
    double mx = 0, my = 0, sxy = 0, sxx = 0, syy = 0;
    for (size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
    for (size_t i = 0; i < x.size(); ++i) {
      sxy += (x[i] - mx) * (y[i] - my);
      sxx += (x[i] - mx) * (x[i] - mx);
      syy += (y[i] - my) * (y[i] - my);
    }
    return sxy / std::sqrt(sxx * syy);
  };
  const nlohmann::json& controllers = summary.at("controllers");
  double largest = -1;
  std::string largest_input, largest_controller;
  for (const char* c : {"pid", "aismc"}) {
    SCOPED_TRACE(c);
    const nlohmann::json& rho = controllers.at(c).at("spearman").at("rmse_deg");
    ASSERT_EQ(rho.size(), inputs.size());
    std::vector<double> y;
    for (const auto& row : rows)
      if (row[1] == c) y.push_back(std::stod(row[rmse]));
    for (const std::string& input : inputs) {
      std::vector<double> x;
      for (const auto& row : rows) {
        if (row[1] != c) continue;
        const std::string& v = row[Column(header, input)];
        x.push_back(input == "mass.friction" ? (v == "paper" ? 1.0 : 0.0) : std::stod(v));
      }
      const double exact = pearson(mid_ranks(x), mid_ranks(y));
      EXPECT_NEAR(rho.at(input).get<double>(), exact, 1e-12) << input;
      if (std::fabs(rho.at(input).get<double>()) > largest) {
        largest = std::fabs(rho.at(input).get<double>());
        largest_input = input;
        largest_controller = c;
      }
    }
  }
  // The most influential input is the largest |rho| with rmse_deg.
  EXPECT_EQ(summary["most_influential"]["input"], largest_input);
  EXPECT_EQ(summary["most_influential"]["controller"], largest_controller);
  EXPECT_EQ(std::fabs(summary["most_influential"]["rho"].get<double>()), largest);
}

// The report names a command that regenerates the study: the study file
// when nothing on the command line changed the study (mc.threads does not),
// else the folder's resolved study.ini; that command gives the same runs.
TEST(MontecarloTest, ReportNamesACommandThatRegeneratesTheStudy) {
  TempDir tmp;
  auto without_report = [](std::vector<std::string> args) {
    args.erase(std::find(args.begin(), args.end(), "--no-report"));
    args.push_back("--no-figures");
    return args;
  };
  ASSERT_EQ(Tra(without_report(StudyArgs(tmp, kSixInputStudy, tmp / "plain", {"--mc.threads=2"}))).code, 0);
  EXPECT_NE(ReadText(tmp / "plain/report.md")
                .find("build/src/tra montecarlo " + (tmp / "study.ini") + " --out " + (tmp / "plain")),
            std::string::npos);
  // A study's default integrator is dopri5 (simulate's is CVODE Adams).
  EXPECT_NE(ReadText(tmp / "plain/report.md").find("(`sim.method=dopri5`; it agrees with CVODE"), std::string::npos);
  EXPECT_NE(ReadText(tmp / "plain/report.md").find("Cross-check (`mc.crosscheck`)"), std::string::npos);

  ASSERT_EQ(Tra(without_report(StudyArgs(tmp, kSixInputStudy, tmp / "changed", {"--mc.runs=12", "--sim.method=adams"}))).code,
            0);
  const std::string md = ReadText(tmp / "changed/report.md");
  const std::string named = "build/src/tra montecarlo " + (tmp / "changed/study.ini") + " --out " + (tmp / "changed");
  EXPECT_NE(md.find(named), std::string::npos) << md.substr(0, 600);
  EXPECT_NE(md.find("CVODE Adams (`sim.method=adams`) at rtol 1e-10, atol 1e-12"), std::string::npos);
  // Running what it names (into another folder) gives the same runs.
  ASSERT_EQ(Tra({"montecarlo", tmp / "changed/study.ini", "--out", tmp / "again", "--no-report", "--no-progress"}).code,
            0);
  EXPECT_EQ(ReadText(tmp / "again/runs.csv"), ReadText(tmp / "changed/runs.csv"));
}

TEST(MontecarloTest, ReportIsSelfContained) {
  TempDir tmp;
  // The nominal mass (5 kg) lies outside its range uniform(2, 4); mu_k's
  // nominal 0.08 is on its range's bound (inside).
  std::vector<std::string> args = StudyArgs(tmp, kSixInputStudy, tmp / "mc", {"--mc.worst=2", "--mass.m=5"});
  args.erase(std::find(args.begin(), args.end(), "--no-report"));
  const Outcome o = Tra(args);
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string md = ReadText(tmp / "mc/report.md");
  const std::string html = ReadText(tmp / "mc/report.html");
  EXPECT_NE(md.find("| 5 (outside) |"), std::string::npos);
  EXPECT_EQ(md.find("(outside)"), md.rfind("(outside)"));
  EXPECT_NE(md.find("is not a sample of this set: `mass.m` = 5 lies outside its distribution's range"),
            std::string::npos);
  for (const char* section : {"## Findings", "## The uncertainty set", "## Requirements and failures", "## Metrics",
                              "## Paired differences", "## Which input matters", "## Control authority", "## Method"})
    EXPECT_NE(md.find(section), std::string::npos) << section;
  // Each figure is shown in the section it draws (after that section's heading,
  // before the next one); the regeneration commands come after every result.
  const auto section_of = [&md](const std::string& needle) {
    const size_t at = md.find(needle);
    if (at == std::string::npos) return std::string("(not found)");
    const size_t heading = md.rfind("\n## ", at);
    return md.substr(heading + 1, md.find('\n', heading + 1) - heading - 1);
  };
  for (const auto& [figure, section] : std::vector<std::pair<std::string, std::string>>{
           {"exceedance_rmse_deg", "## Requirements and failures"},
           {"exceedance_tv_u", "## Requirements and failures"},
           {"phi_envelope", "## Metrics"},
           {"rmse_difference", "## Paired differences `aismc - pid`"},
           {"rmse_vs_input", "## Which input matters: Spearman rank correlation"},
           {"worst_pid", "## The worst runs, re-simulated"},
           {"authority", "## Control authority"}})
    EXPECT_EQ(section_of("](figures/" + figure + ".png)"), section) << figure;
  EXPECT_EQ(md.find("## Figures"), std::string::npos) << "the figures are gathered at the end";
  EXPECT_GT(md.find("## Regenerating this report"), md.find("## Control authority"));
  // Every figure in PNG and SVG, each with its title (gnuplot writes it into the SVG as text).
  const std::map<std::string, std::string> titles = {
      {"exceedance_rmse_deg", "Exceedance P(rmse_deg > x) per controller"},
      {"exceedance_max_abs_phi_deg", "Exceedance P(max_abs_phi_deg > x) per controller"},
      {"exceedance_max_abs_e_deg", "Exceedance P(max_abs_e_deg"},
      {"exceedance_final_abs_e_deg", "Exceedance P(final_abs_e_deg"},
      {"exceedance_effort", "Exceedance P(effort"},
      {"exceedance_tv_u", "Exceedance P(tv_u"},
      {"rmse_difference", "Paired RMSE difference aismc - pid"},
      {"phi_envelope", "Percentile envelope of phi(t)"},
      {"rmse_vs_input", "RMSE of phi against"},
      {"exceedance_departure_deg", "Exceedance P(departure_deg"},
      {"authority", "Departure from the reference against the control-authority ratio"},
      {"worst_pid", "The runs with the largest RMSE for the PID"},
      {"worst_aismc", "The runs with the largest RMSE for the AISMC"}};
  for (const auto& [figure, title] : titles) {
    EXPECT_TRUE(std::filesystem::exists(tmp / ("mc/figures/" + figure + ".png"))) << figure;
    EXPECT_NE(ReadText(tmp / ("mc/figures/" + figure + ".svg")).find(title), std::string::npos) << figure;
    EXPECT_NE(md.find("figures/" + figure + ".png"), std::string::npos) << figure;
  }
  // The nominal plant's value of each requirement.
  EXPECT_NE(md.find("Each requirement at the nominal plant"), std::string::npos);
  EXPECT_EQ(std::count(html.begin(), html.end(), '\n') > 50, true);
  size_t images = 0;
  for (size_t at = html.find("<img"); at != std::string::npos; at = html.find("<img", at + 1)) {
    ++images;
    EXPECT_EQ(html.compare(html.find("src=\"", at), 27, "src=\"data:image/png;base64,"), 0);
  }
  EXPECT_EQ(images, titles.size());
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  // The worst runs, re-simulated, are in worst/.
  const auto summary = nlohmann::json::parse(ReadText(tmp / "mc/summary.json"));
  const auto worst = summary["controllers"]["pid"]["worst_rmse_deg"];
  ASSERT_EQ(worst.size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(tmp / ("mc/worst/run" + std::to_string(worst[0]["run"].get<int>()) + ".csv")));
  // Drawn again from the study folder: the same text.
  ASSERT_EQ(Tra({"montecarlo", "--report", tmp / "mc"}).code, 0);
  EXPECT_EQ(ReadText(tmp / "mc/report.md"), md);
}

// The envelope's panels share one y range, so that the controllers' bands
// compare by eye. Drawn from the committed robustness study, whose PID and
// AISMC bands reach different depths (-30.6 and -29.2 deg): the tick labels
// gnuplot writes into the SVG before each panel's y label are the same.
TEST(MontecarloTest, EnvelopePanelsShareOneYRange) {
  TempDir tmp;
  const std::string committed = std::string(TRA_SOURCE_DIR) + "/reports/robustness/";
  for (const char* file : {"summary.json", "envelope.csv", "runs.csv", "study.ini"})
    WriteText(tmp / file, ReadText(committed + file));
  ASSERT_EQ(Tra({"montecarlo", "--report", tmp.path()}).code, 0);
  const std::string svg = ReadText(tmp / "figures/phi_envelope.svg");
  std::vector<std::vector<std::string>> panels(1);
  static const std::regex kText("<text[^>]*><tspan[^>]*>([^<]*)</tspan>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), kText); it != std::sregex_iterator(); ++it) {
    const std::string text = (*it)[1].str();
    if (text.find("phi [deg]") != std::string::npos) {
      panels.emplace_back();
    } else if (text.find_first_not_of(" -0123456789.") == std::string::npos) {
      panels.back().push_back(text);  // a tick label of the panel being drawn
    }
  }
  panels.pop_back();  // what follows the last y label: that panel's legend
  ASSERT_EQ(panels.size(), 2u) << "one y label per controller's panel";
  EXPECT_FALSE(panels[0].empty());
  EXPECT_EQ(panels[0], panels[1]);
}

TEST(MontecarloTest, BadInputExitsWithTwoAndAOneLineMessage) {
  TempDir tmp;
  WriteText(tmp / "bad.ini", "[uncertain]\nmass.m = uniform(4, 2)\n");
  Outcome o = Tra({"montecarlo", tmp / "bad.ini", "--out", tmp / "x"});
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.err, "tra montecarlo: error: " + (tmp / "bad.ini") +
                       ":2: uncertain.mass.m: uniform(a, b) needs a < b, has 'uniform(4, 2)'\n");
  o = Tra({"montecarlo", "--mc.runs=10"});
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.err, "tra montecarlo: error: --out DIR is required\n");
  o = Tra({"montecarlo", "--mc.bogus=1", "--out", tmp / "x"});
  EXPECT_EQ(o.code, 2);
  o = Tra({"montecarlo", "--resume", tmp / "x", "--replay", tmp / "x"});
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.err, "tra montecarlo: error: --resume, --replay, --report and --merge exclude each other\n");
  o = Tra({"montecarlo", "--help"});
  EXPECT_EQ(o.code, 0);
  EXPECT_NE(o.out.find("--mc.fail_if"), std::string::npos);
  EXPECT_NE(o.out.find("truncnormal(mu, sigma, a, b)"), std::string::npos);
}


// Loss of control is a per-run flag from departure_deg > mc.loss_band_deg
// (departure_deg: the smallest |phi - phi_d| over the last mc.loss_window
// seconds, so never above the error of the last row nor above the largest),
// summarised as a probability over the completed runs; the metrics of the runs
// that kept control are summarised apart, with intervals inside the support.
TEST(MontecarloTest, LossOfControlIsClassifiedFirstAndSummarisedApart) {
  TempDir tmp;
  for (const char* bound : {"5", "20"}) {
    SCOPED_TRACE(bound);
    const std::string out = tmp / (std::string("mc") + bound);
    const Outcome o = Tra(StudyArgs(tmp, kLossOfControlStudy, out, {"--mc.loss_window=0.5", std::string("--mc.loss_band_deg=") + bound}));
    ASSERT_EQ(o.code, 0) << o.err;
    std::vector<std::string> header;
    const auto rows = CsvRows(out + "/runs.csv", &header);
    const auto summary = nlohmann::json::parse(ReadText(out + "/summary.json"));
    const size_t status = Column(header, "status"), lost_col = Column(header, "lost_control");
    const size_t e = Column(header, "departure_deg"), rmse = Column(header, "rmse_deg");
    const size_t final_e = Column(header, "final_abs_e_deg"), max_e = Column(header, "max_abs_e_deg");
    for (const char* c : {"pid", "aismc"}) {
      SCOPED_TRACE(c);
      std::uint64_t ok = 0, lost = 0;
      double kept_sum = 0;
      std::uint64_t kept_n = 0;
      for (const auto& row : rows) {
        if (row[1] != c) continue;
        if (row[status] != "ok") {
          EXPECT_EQ(row[lost_col], "");
          continue;
        }
        ++ok;
        EXPECT_LE(std::stod(row[e]), std::stod(row[final_e]) * (1 + 1e-5));
        EXPECT_LE(std::stod(row[e]), std::stod(row[max_e]) * (1 + 1e-5));
        const bool l = std::stod(row[e]) > std::stod(bound);
        EXPECT_EQ(row[lost_col], l ? "1" : "0");
        lost += l;
        if (!l) {
          kept_sum += std::stod(row[rmse]);
          ++kept_n;
        }
      }
      const auto& s = summary["controllers"][c];
      EXPECT_EQ(s["lost_control"]["count"], lost);
      EXPECT_EQ(s["lost_control"]["of_completed"], ok);
      EXPECT_GT(lost, 0u);
      EXPECT_LT(lost, ok);
      const auto& k = s["metrics_kept_control"]["rmse_deg"];
      EXPECT_EQ(k["n"], kept_n);
      EXPECT_NEAR(k["mean"].get<double>(), kept_sum / kept_n, 1e-12 * kept_sum);
      for (const char* set : {"metrics", "metrics_kept_control"})
        for (const auto& [name, m] : s[set].items()) {
          if (m["n"].get<std::uint64_t>() < 2) continue;
          EXPECT_GE(m["ci95_mean"][0].get<double>(), 0.0) << set << " " << name;
          EXPECT_LE(m["ci95_mean"][0].get<double>(), m["mean"].get<double>()) << set << " " << name;
          EXPECT_GE(m["ci95_mean"][1].get<double>(), m["mean"].get<double>()) << set << " " << name;
        }
    }
  }
}

// mc.sensitivity=sobol: the Saltelli design (mc.runs = N (k + 2)), Sobol
// indices in summary.json, the same on 1 and 2 threads, and in the report.
TEST(MontecarloTest, SobolIndicesFromTheSaltelliDesign) {
  TempDir tmp;
  // kSixInputStudy has k = 6 inputs: N = 6 base samples, 6 x 8 = 48 runs.
  const std::vector<std::string> sobol = {"--mc.sensitivity=sobol", "--mc.runs=48", "--mc.bootstrap=200"};
  std::vector<std::string> extra = sobol;
  extra.push_back("--mc.threads=1");
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, tmp / "t1", extra)).code, 0);
  extra.back() = "--mc.threads=2";
  std::vector<std::string> args = StudyArgs(tmp, kSixInputStudy, tmp / "t2", extra);
  args.erase(std::find(args.begin(), args.end(), "--no-report"));
  const Outcome o = Tra(args);
  ASSERT_EQ(o.code, 0) << o.err;
  ExpectSameStudy(tmp / "t1", tmp / "t2");
  const auto summary = nlohmann::json::parse(ReadText(tmp / "t2/summary.json"));
  const auto& s = summary["sobol"];
  EXPECT_EQ(s["base_samples"], 6);
  EXPECT_EQ(s["runs_per_controller"], 48);
  const auto& rmse = s["controllers"]["aismc"]["rmse_deg"];
  EXPECT_EQ(rmse["n"], 6);
  for (const char* input : {"mass.m", "actuator.u_max"}) {
    EXPECT_TRUE(rmse["first"][input].is_number()) << input;
    EXPECT_LE(rmse["total_ci95"][input][0].get<double>(), rmse["total_ci95"][input][1].get<double>()) << input;
  }
  // Run 8 (base 1, slot 0) and run 9 (slot 1) are A and B of base point 1:
  // run 8 + 2 + i takes input i from run 9 and the others from run 8.
  std::vector<std::string> header;
  const auto rows = CsvRows(tmp / "t2/runs.csv", &header);
  const size_t first = Column(header, "mass.m");
  for (size_t i = 0; i < 6; ++i)
    for (size_t j = 0; j < 6; ++j)
      EXPECT_EQ(rows[2 * (10 + i)][first + j], rows[2 * (i == j ? 9 : 8)][first + j]) << i << " " << j;
  const std::string md = ReadText(tmp / "t2/report.md");
  EXPECT_NE(md.find("## Which input matters: Sobol indices"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(tmp / "t2/figures/sobol_rmse_deg.svg"));
  // mc.runs that do not fit the design are refused.
  const Outcome bad = Tra(StudyArgs(tmp, kSixInputStudy, tmp / "bad", {"--mc.sensitivity=sobol", "--mc.runs=50"}));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("mc.runs = N (k + 2)"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace tra::montecarlo
