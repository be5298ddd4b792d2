// The folders a study's report includes (DIR/sobol, DIR/worstcase) are read
// only when their summary.json carries the study's own study_hash: a folder
// of another study, one without a hash or one whose command did not finish is
// named as not reported, and a damaged summary.json is an error naming it.
#include "montecarlo/included.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "base/errors.hpp"
#include "montecarlo/study.hpp"
#include "helpers.hpp"

namespace tra::montecarlo {
namespace {

using testing::ReadText;
using testing::TempDir;
using testing::Tra;
using testing::WriteText;

namespace fs = std::filesystem;

const std::string kOwn = "0123456789abcdef", kOther = "fedcba9876543210";

StudySummary SobolSummaryWithHash(const std::string& hash) {
  StudySummary s;
  s.title = "a Sobol study";
  s.study_hash = hash;
  s.sobol = SobolSummary();
  return s;
}

std::string WorstcaseJson(const std::string& hash_line) {
  return "{" + hash_line +
         "\"metric\": \"rmse_deg\", \"options\": {\"worstcase\": {\"sigma_bound\": 3}}, \"wall_s\": 1.5,"
         " \"controllers\": {\"pid\": {\"headline\": \"largest found 12 deg\", \"nominal\": 2.5, \"worst\": 12,"
         " \"inputs\": {\"mass.m\": 3.1}, \"evaluations\": 40, \"worst_sample\": null}}}";
}

TEST(IncludedStudies, AFolderIsReadOnlyWhenItCarriesTheStudysHash) {
  TempDir tmp;
  StudySummary own;
  own.study_hash = kOwn;
  fs::create_directories(tmp / "sobol");
  fs::create_directories(tmp / "worstcase");
  WriteText(tmp / "sobol/summary.json", SummaryText(SobolSummaryWithHash(kOwn)));
  WriteText(tmp / "worstcase/summary.json", WorstcaseJson("\"study_hash\": \"" + kOwn + "\", "));
  IncludedStudies in = ReadIncludedStudies(tmp.path(), own);
  ASSERT_TRUE(in.sobol.has_value());
  EXPECT_EQ(in.sobol->title, "a Sobol study");
  EXPECT_FALSE(in.sobol_is_own);
  ASSERT_TRUE(in.worstcase.has_value());
  EXPECT_EQ(in.worstcase->controllers.at(0).headline, "largest found 12 deg");
  EXPECT_EQ(in.worstcase->controllers.at(0).worst, 12.0);
  EXPECT_EQ(in.sobol_refused, "");
  EXPECT_EQ(in.worstcase_refused, "");

  // Another study's folders: not read, named with both hashes.
  WriteText(tmp / "sobol/summary.json", SummaryText(SobolSummaryWithHash(kOther)));
  WriteText(tmp / "worstcase/summary.json", WorstcaseJson("\"study_hash\": \"" + kOther + "\", "));
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_FALSE(in.sobol.has_value());
  EXPECT_FALSE(in.worstcase.has_value());
  for (const std::string& why : {in.sobol_refused, in.worstcase_refused}) {
    EXPECT_NE(why.find("is not reported: it is the folder of another study"), std::string::npos) << why;
    EXPECT_NE(why.find(kOther), std::string::npos) << why;
    EXPECT_NE(why.find(kOwn), std::string::npos) << why;
  }
  EXPECT_EQ(in.sobol_refused.rfind("`sobol/`", 0), 0u);
  EXPECT_EQ(in.worstcase_refused.rfind("`worstcase/`", 0), 0u);

  // Without a hash (written before it was recorded): cannot be told to belong.
  WriteText(tmp / "sobol/summary.json", SummaryText(SobolSummaryWithHash("")));
  WriteText(tmp / "worstcase/summary.json", WorstcaseJson(""));
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_FALSE(in.sobol.has_value());
  EXPECT_FALSE(in.worstcase.has_value());
  for (const std::string& why : {in.sobol_refused, in.worstcase_refused})
    EXPECT_NE(why.find("carries no `study_hash`"), std::string::npos) << why;

  // A folder whose command did not finish (a crashed search): named, not shown as an empty result.
  fs::remove(tmp / "sobol/summary.json");
  fs::remove(tmp / "worstcase/summary.json");
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_FALSE(in.sobol.has_value());
  EXPECT_FALSE(in.worstcase.has_value());
  EXPECT_NE(in.sobol_refused.find("holds no summary.json"), std::string::npos) << in.sobol_refused;
  EXPECT_NE(in.worstcase_refused.find("holds no summary.json (`tra worstcase` into it did not finish)"),
            std::string::npos)
      << in.worstcase_refused;

  // No folders: nothing to say.
  fs::remove_all(tmp / "sobol");
  fs::remove_all(tmp / "worstcase");
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_FALSE(in.sobol || in.worstcase);
  EXPECT_EQ(in.sobol_refused + in.worstcase_refused, "");
}

TEST(IncludedStudies, DamagedJsonNamesItsFile) {
  TempDir tmp;
  StudySummary own;
  own.study_hash = kOwn;
  for (const char* folder : {"sobol", "worstcase"}) {
    SCOPED_TRACE(folder);
    const std::string path = tmp / (std::string(folder) + "/summary.json");
    fs::create_directories(tmp / folder);
    const std::string good = std::string(folder) == "sobol" ? SummaryText(SobolSummaryWithHash(kOwn))
                                                            : WorstcaseJson("\"study_hash\": \"" + kOwn + "\", ");
    // Cut off in the middle, and a key of the wrong type.
    std::string wrong_type = good;
    wrong_type.replace(wrong_type.find(kOwn) - 1, kOwn.size() + 2, "17");
    for (const std::string& damaged : {good.substr(0, good.size() / 2), wrong_type}) {
      WriteText(path, damaged);
      try {
        ReadIncludedStudies(tmp.path(), own);
        ADD_FAILURE() << "a damaged " << path << " was read";
      } catch (const UsageError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind(path + ": not a summary.json of tra ", 0), 0u) << m;
      }
    }
    fs::remove_all(tmp / folder);
  }
}

// Through `tra montecarlo --report`: the Sobol study of the same study is
// reported, that of another study is named as not reported, a damaged one
// fails the report (exit 2) naming the file.
TEST(IncludedStudies, TheReportOfAFolderChecksItsSobolStudy) {
  TempDir tmp;
  WriteText(tmp / "study.ini",
            "[sim]\nt_end = 0.5\n\n[mc]\nruns = 8\nseed = 3\ncrosscheck = 0\nbootstrap = 100\n\n"
            "[uncertain]\nmass.m = uniform(2.5, 3.5)\nplant.l = uniform(0.45, 0.55)\n");
  const std::vector<std::string> quiet = {"--no-report", "--no-progress"};
  auto run = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"montecarlo", tmp / "study.ini", "--out", out};
    args.insert(args.end(), quiet.begin(), quiet.end());
    args.insert(args.end(), extra.begin(), extra.end());
    const auto o = Tra(args);
    ASSERT_EQ(o.code, 0) << o.err;
  };
  run(tmp / "mc", {});
  // 2 inputs: N = 4 base rows, 4 (2 + 2) = 16 runs.
  run(tmp / "mc/sobol", {"--mc.sensitivity=sobol", "--mc.runs=16"});
  run(tmp / "other", {"--mc.sensitivity=sobol", "--mc.runs=16", "--mass.mu_k=0.06"});
  const auto own = nlohmann::json::parse(ReadText(tmp / "mc/summary.json"));
  const auto sobol = nlohmann::json::parse(ReadText(tmp / "mc/sobol/summary.json"));
  const auto other = nlohmann::json::parse(ReadText(tmp / "other/summary.json"));
  EXPECT_EQ(own["study_hash"], sobol["study_hash"]);
  EXPECT_NE(own["study_hash"], other["study_hash"]);

  auto report = [&] { return Tra({"montecarlo", "--report", tmp / "mc", "--no-figures"}); };
  auto o = report();
  ASSERT_EQ(o.code, 0) << o.err;
  std::string md = ReadText(tmp / "mc/report.md");
  EXPECT_NE(md.find("From the study in `sobol/`"), std::string::npos);
  EXPECT_EQ(md.find("is not reported"), std::string::npos);

  fs::copy_file(tmp / "other/summary.json", tmp / "mc/sobol/summary.json", fs::copy_options::overwrite_existing);
  o = report();
  ASSERT_EQ(o.code, 0) << o.err;
  md = ReadText(tmp / "mc/report.md");
  EXPECT_EQ(md.find("From the study in `sobol/`"), std::string::npos);
  EXPECT_NE(md.find("`sobol/` is not reported: it is the folder of another study (its study_hash " +
                    other["study_hash"].get<std::string>()),
            std::string::npos)
      << md;

  WriteText(tmp / "mc/sobol/summary.json", "{\"title\": \"cut off");
  o = report();
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find(tmp / "mc/sobol/summary.json"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace tra::montecarlo
