// summary.json as types: what the accumulator computes is written and read
// back to the same text, numbers that are not finite become null and come
// back as NaN, and a damaged file is refused naming the file and the key.
#include "montecarlo/summary.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "base/errors.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/run.hpp"
#include "helpers.hpp"

namespace tra::montecarlo {
namespace {

using testing::TempDir;
using testing::WriteText;

// A study of two controllers and two inputs whose records are made up (no simulation).
Study MadeUpStudy(std::uint64_t runs) {
  Study s;
  s.mc.runs = runs;
  s.mc.bootstrap = 100;
  s.mc.fail_if = ParseRequirements("rmse_deg > 3");
  for (const char* option : {"mass.m", "actuator.u_max"}) {
    UncertainInput input;
    input.option = option;
    input.distribution = Distribution::Parse(option == std::string("mass.m") ? "uniform(2, 4)" : "uniform(20, 30)");
    s.inputs.push_back(input);
  }
  return s;
}

RunRecord MadeUpRecord(std::uint64_t run) {
  RunRecord r;
  r.run = run;
  r.seed = 1000 + run;
  r.inputs = {std::to_string(2 + 0.01 * static_cast<double>(run)), std::to_string(30 - 0.02 * static_cast<double>(run))};
  for (int c = 0; c < 2; ++c) {
    Outcome o;
    if (c == 1 && run % 7 == 3) {  // a fault now and then
      o.status = Status::kSolverFailure;
      o.message = "made up";
    } else {
      o.status = Status::kOk;
      for (int m = 0; m < kMetricCount; ++m) o.metrics[static_cast<size_t>(m)] = 0.5 + 0.1 * m + 0.03 * run + c;
      o.metrics[kSettlingTime] = run % 5 == 0 ? kNaN : 2.0;  // not settled: no value
    }
    r.outcomes.push_back(o);
  }
  return r;
}

StudySummary MadeUpSummary(const Study& study, const std::string& dir) {
  StudyAccumulator acc(study);
  std::string csv = RunsCsvHeader(study);
  for (std::uint64_t i = 0; i < study.mc.runs; ++i) {
    const RunRecord r = MadeUpRecord(i);
    acc.Add(r);
    csv += RunsCsvRows(study, r);
  }
  WriteText(dir + "/runs.csv", csv);
  StudySummary s = acc.Summary(acc.ReadBack(dir + "/runs.csv"));
  s.performance = PerformanceSummary();
  s.performance->wall_s = 1.5;
  return s;
}

TEST(Summary, WrittenAndReadBackGivesTheSameText) {
  TempDir tmp;
  const Study study = MadeUpStudy(40);
  const StudySummary s = MadeUpSummary(study, tmp.path());
  const std::string text = SummaryText(s);
  WriteText(tmp / "summary.json", text);
  const StudySummary back = ReadSummary(tmp / "summary.json");
  EXPECT_EQ(SummaryText(back), text);
  // The typed values are those of the records: 40 runs, the second controller's faults.
  ASSERT_EQ(back.controllers.size(), 2u);
  EXPECT_EQ(back.controllers[0].name, "pid");
  EXPECT_EQ(back.of("aismc").faults.count, 6u);  // runs 3, 10, 17, 24, 31, 38
  EXPECT_EQ(back.of("pid").metrics[kRmseDeg].n, 40u);
  EXPECT_DOUBLE_EQ(back.of("pid").metrics[kRmseDeg].min->value, 0.5);
  EXPECT_EQ(back.of("pid").metrics[kRmseDeg].max->run, 39u);
  EXPECT_EQ(back.of("pid").metrics[kSettlingTime].n, 32u);  // 8 of 40 did not settle
  ASSERT_EQ(back.paired.size(), 1u);
  EXPECT_EQ(back.paired[0].other, "aismc");
  EXPECT_EQ(back.paired[0].metrics[kRmseDeg].n, 34u);
  EXPECT_NEAR(back.paired[0].metrics[kRmseDeg].mean, 1.0, 1e-12);  // aismc's values are pid's + 1
  EXPECT_DOUBLE_EQ(back.performance->wall_s, 1.5);
  EXPECT_THROW(back.of("lqr"), std::out_of_range);
}

TEST(Summary, NumbersThatAreNotFiniteAreNullAndReadBackAsNaN) {
  StudySummary s;
  ControllerSummary c;
  c.name = "pid";
  c.metrics[kRmseDeg].mean = INFINITY;  // never finite in a summary, but written as null if it were
  s.controllers.push_back(c);
  const nlohmann::ordered_json j = s;
  EXPECT_TRUE(j["controllers"]["pid"]["metrics"]["rmse_deg"]["mean"].is_null());
  EXPECT_TRUE(j["controllers"]["pid"]["metrics"]["rmse_deg"]["min"].is_null());
  const StudySummary back = j.get<StudySummary>();
  EXPECT_TRUE(std::isnan(back.of("pid").metrics[kRmseDeg].mean));
  EXPECT_FALSE(back.of("pid").metrics[kRmseDeg].min.has_value());
}

TEST(Summary, ADamagedFileIsRefusedNamingTheFileAndWhatIsWrong) {
  TempDir tmp;
  const Study study = MadeUpStudy(10);
  const std::string text = SummaryText(MadeUpSummary(study, tmp.path()));
  const std::string path = tmp / "summary.json";
  auto message = [&](const std::string& content) {
    WriteText(path, content);
    try {
      ReadSummary(path);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string cut = message(text.substr(0, text.size() / 2));
  EXPECT_EQ(cut.rfind(path + ": not a summary.json of tra montecarlo (", 0), 0u) << cut;
  EXPECT_NE(cut.find("parse error"), std::string::npos) << cut;
  std::string renamed = text;
  renamed.replace(renamed.find("\"of_completed\""), 14, "\"of_complete\"");
  const std::string missing = message(renamed);
  EXPECT_EQ(missing.rfind(path + ": ", 0), 0u) << missing;
  EXPECT_NE(missing.find("of_completed"), std::string::npos) << missing;
  std::string wrong = text;
  wrong.replace(wrong.find("\"ok\": "), 6, "\"ok\": \"x\", \"was\": ");
  EXPECT_EQ(message(wrong).rfind(path + ": ", 0), 0u);
  EXPECT_EQ(message("[1, 2]").rfind(path + ": ", 0), 0u);
  // Not a file at all: refused by InputFile, naming it.
  try {
    ReadSummary(tmp.path());
    ADD_FAILURE() << "a folder was read";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(tmp.path(), 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace tra::montecarlo
