// The folders a study's report includes (DIR/sobol, DIR/worstcase) are read
// only when their summary.json carries the study's own study_hash: a folder
// of another study, one without a hash or one whose command did not finish is
// named as not reported, and a damaged summary.json is an error naming it.
#include "montecarlo/included.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

StudySummary SobolSummaryWithHash(const std::string& hash, std::uint64_t base_samples = 0) {
  StudySummary s;
  s.title = "a Sobol study";
  s.study_hash = hash;
  s.sobol = SobolSummary();
  s.sobol->base_samples = base_samples;
  s.sobol->runs_per_controller = base_samples * 4;
  return s;
}

std::string WorstcaseJson(const std::string& hash_line, const std::string& budget_line = "",
                          const std::string& metric = "rmse_deg") {
  return "{" + hash_line + budget_line + "\"metric\": \"" + metric +
         "\", \"options\": {\"worstcase\": {\"sigma_bound\": 3}}, \"wall_s\": 1.5,"
         " \"controllers\": {\"pid\": {\"headline\": \"largest found 12 deg\", \"nominal\": 2.5, \"worst\": 12,"
         " \"inputs\": {\"mass.m\": 3.1}, \"evaluations\": 40, \"worst_sample\": null}}}";
}

// sobol/double is read only as the same study at twice N; worstcase/double
// only as the same search (metric, box) at a larger budget.
TEST(IncludedStudies, TheDoubleFoldersAreTheSameStudyAtTwiceTheBudget) {
  TempDir tmp;
  StudySummary own;
  own.study_hash = kOwn;
  fs::create_directories(tmp / "sobol/double");
  fs::create_directories(tmp / "worstcase/double");
  const std::string hash = "\"study_hash\": \"" + kOwn + "\", ";
  WriteText(tmp / "sobol/summary.json", SummaryText(SobolSummaryWithHash(kOwn, 64)));
  WriteText(tmp / "sobol/double/summary.json", SummaryText(SobolSummaryWithHash(kOwn, 128)));
  WriteText(tmp / "worstcase/summary.json", WorstcaseJson(hash, "\"budget\": 100, "));
  WriteText(tmp / "worstcase/double/summary.json", WorstcaseJson(hash, "\"budget\": 200, "));
  IncludedStudies in = ReadIncludedStudies(tmp.path(), own);
  ASSERT_TRUE(in.sobol_double.has_value());
  EXPECT_EQ(in.sobol_double->sobol->base_samples, 128u);
  ASSERT_TRUE(in.worstcase_double.has_value());
  EXPECT_EQ(in.worstcase->budget, 100);
  EXPECT_EQ(in.worstcase_double->budget, 200);
  EXPECT_EQ(in.sobol_double_refused + in.worstcase_double_refused, "");

  // Not twice N; not a larger budget.
  WriteText(tmp / "sobol/double/summary.json", SummaryText(SobolSummaryWithHash(kOwn, 192)));
  WriteText(tmp / "worstcase/double/summary.json", WorstcaseJson(hash, "\"budget\": 100, "));
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_FALSE(in.sobol_double || in.worstcase_double);
  EXPECT_NE(in.sobol_double_refused.find("`sobol/double/` is not reported: it is not the Sobol study at twice N = 64 "
                                         "base samples (it has 192 base samples); regenerate it with mc.runs = 512."),
            std::string::npos)
      << in.sobol_double_refused;
  EXPECT_NE(in.worstcase_double_refused.find("its evaluation budget (100 per controller) is not larger than that of "
                                             "`worstcase/` (100)"),
            std::string::npos)
      << in.worstcase_double_refused;
  // Another metric searched.
  WriteText(tmp / "worstcase/double/summary.json", WorstcaseJson(hash, "\"budget\": 200, ", "effort"));
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_FALSE(in.worstcase_double);
  EXPECT_NE(in.worstcase_double_refused.find("it searched another metric or box (effort"), std::string::npos)
      << in.worstcase_double_refused;

  // Another study's folders, at the right size: refused by their hash.
  WriteText(tmp / "sobol/double/summary.json", SummaryText(SobolSummaryWithHash(kOther, 128)));
  WriteText(tmp / "worstcase/double/summary.json",
            WorstcaseJson("\"study_hash\": \"" + kOther + "\", ", "\"budget\": 200, "));
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_FALSE(in.sobol_double || in.worstcase_double);
  for (const std::string& why : {in.sobol_double_refused, in.worstcase_double_refused})
    EXPECT_NE(why.find("/double/` is not reported: it is the folder of another study (its study_hash " + kOther),
              std::string::npos)
        << why;

  // A study that is its own Sobol study: its double is DIR/double.
  {
    const std::string own_dir = tmp / "own";
    const StudySummary sobol_own = SobolSummaryWithHash(kOwn, 64);
    fs::create_directories(own_dir + "/double");
    WriteText(own_dir + "/double/summary.json", SummaryText(SobolSummaryWithHash(kOwn, 128)));
    IncludedStudies mine = ReadIncludedStudies(own_dir, sobol_own);
    EXPECT_TRUE(mine.sobol_is_own);
    ASSERT_TRUE(mine.sobol_double.has_value());
    EXPECT_EQ(mine.sobol_double->sobol->base_samples, 128u);
    WriteText(own_dir + "/double/summary.json", SummaryText(SobolSummaryWithHash(kOwn, 64)));
    mine = ReadIncludedStudies(own_dir, sobol_own);
    EXPECT_FALSE(mine.sobol_double);
    EXPECT_EQ(mine.sobol_double_refused.rfind("`double/` is not reported: it is not the Sobol study at twice N = 64", 0), 0u)
        << mine.sobol_double_refused;
  }

  // Unfinished; and no double folders: nothing to say.
  fs::remove(tmp / "sobol/double/summary.json");
  fs::remove(tmp / "worstcase/double/summary.json");
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_NE(in.sobol_double_refused.find("holds no summary.json"), std::string::npos);
  EXPECT_NE(in.worstcase_double_refused.find("holds no summary.json"), std::string::npos);
  fs::remove_all(tmp / "sobol/double");
  fs::remove_all(tmp / "worstcase/double");
  in = ReadIncludedStudies(tmp.path(), own);
  EXPECT_EQ(in.sobol_double_refused + in.worstcase_double_refused, "");
  EXPECT_TRUE(in.sobol && in.worstcase);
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

  const std::string sobol_saved = tmp / "sobol_saved.json";
  fs::copy_file(tmp / "mc/sobol/summary.json", sobol_saved);
  fs::copy_file(tmp / "other/summary.json", tmp / "mc/sobol/summary.json", fs::copy_options::overwrite_existing);
  o = report();
  ASSERT_EQ(o.code, 0) << o.err;
  md = ReadText(tmp / "mc/report.md");
  EXPECT_EQ(md.find("From the study in `sobol/`"), std::string::npos);
  EXPECT_NE(md.find("`sobol/` is not reported: it is the folder of another study (its study_hash " +
                    other["study_hash"].get<std::string>()),
            std::string::npos)
      << md;

  // The same study at twice N in sobol/double: its total indices at N and 2N and the decision.
  fs::copy_file(sobol_saved, tmp / "mc/sobol/summary.json", fs::copy_options::overwrite_existing);
  run(tmp / "mc/sobol/double", {"--mc.sensitivity=sobol", "--mc.runs=32"});
  o = report();
  ASSERT_EQ(o.code, 0) << o.err;
  md = ReadText(tmp / "mc/report.md");
  EXPECT_NE(md.find("At twice N: the same study with N = 8 base samples in `sobol/double/`"), std::string::npos) << md;
  EXPECT_NE(md.find("the total-index ranking "), std::string::npos) << md;
  const auto twice = nlohmann::json::parse(ReadText(tmp / "mc/sobol/double/summary.json"));
  EXPECT_TRUE(twice["sobol"]["controllers"]["aismc"]["rmse_deg"].contains("first_rank"));
  EXPECT_TRUE(twice["sobol"]["controllers"]["aismc"]["rmse_deg"].contains("first_jansen_ci95"));
  // The median narrowing of ST's intervals of the RMSE, recomputed from both summary.json files.
  const auto once = nlohmann::json::parse(ReadText(tmp / "mc/sobol/summary.json"));
  std::vector<double> ratios;
  for (const char* c : {"pid", "aismc"})
    for (const char* input : {"mass.m", "plant.l"}) {
      const auto& a = once["sobol"]["controllers"][c]["rmse_deg"]["total_ci95"][input];
      const auto& b = twice["sobol"]["controllers"][c]["rmse_deg"]["total_ci95"][input];
      const double r = (a[1].get<double>() - a[0].get<double>()) / (b[1].get<double>() - b[0].get<double>());
      if (std::isfinite(r)) ratios.push_back(r);  // an interval of width 0 at both N has no ratio
    }
  ASSERT_FALSE(ratios.empty());
  std::sort(ratios.begin(), ratios.end());
  const size_t m = ratios.size() / 2;
  const double median = ratios.size() % 2 ? ratios[m] : 0.5 * (ratios[m - 1] + ratios[m]);
  const std::string factor = "by a median factor of ";
  ASSERT_NE(md.find(factor), std::string::npos);
  EXPECT_NEAR(std::stod(md.substr(md.find(factor) + factor.size())), median, 0.005 * median);
  // Another study's Sobol study at the right size in sobol/double: refused.
  run(tmp / "other2", {"--mc.sensitivity=sobol", "--mc.runs=32", "--mass.mu_k=0.06"});
  fs::copy_file(tmp / "other2/summary.json", tmp / "mc/sobol/double/summary.json", fs::copy_options::overwrite_existing);
  o = report();
  ASSERT_EQ(o.code, 0) << o.err;
  md = ReadText(tmp / "mc/report.md");
  EXPECT_EQ(md.find("At twice N:"), std::string::npos);
  EXPECT_NE(md.find("`sobol/double/` is not reported: it is the folder of another study"), std::string::npos) << md;
  fs::remove_all(tmp / "mc/sobol/double");

  WriteText(tmp / "mc/sobol/summary.json", "{\"title\": \"cut off");
  o = report();
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find(tmp / "mc/sobol/summary.json"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace tra::montecarlo
