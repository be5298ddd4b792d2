// The prose of the optimisation report follows the numbers it states: the
// committed fronts (reports/optimisation/pareto.json) with the total variation
// of u of every point set below, then above, the paper's gains'; the
// chattering sentence must say "raise" only when both least-RMSE points raise
// TV(u), and the two numbers it prints must go the way its verb says. The
// answer to the paper's claim follows the comparison at equal effort, and
// calls an advantage of a few per cent none.
#include "optimize/readme.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

namespace tra::optimize {
namespace {

using nlohmann::json;

json CommittedFronts() {
  std::ifstream in(std::string(TRA_SOURCE_DIR) + "/reports/optimisation/pareto.json");
  return json::parse(in);
}

// Every point's tv_u set to `factor` x its front's start's.
json WithTv(json pareto, double factor) {
  for (auto& front : pareto["fronts"]) {
    const double start = front["start"]["tv_u"].get<double>();
    for (auto& p : front["points"]) p["tv_u"] = factor * start;
  }
  return pareto;
}

// The chattering sentence and its four numbers (PID from, to; AISMC from, to).
struct Sentence {
  std::string text;
  double pid_from = 0, pid_to = 0, smc_from = 0, smc_to = 0;
};

Sentence ChatteringSentence(const std::string& md) {
  static const std::regex kLine(
      "- \\*\\*Chattering[^\\n]*?from ([0-9.e+]+) to ([0-9.e+]+) for the PID and from ([0-9.e+]+) to ([0-9.e+]+) "
      "for the AISMC[^\\n]*");
  std::smatch m;
  Sentence s;
  if (!std::regex_search(md, m, kLine)) return s;
  s.text = m[0].str();
  s.pid_from = std::atof(m[1].str().c_str());
  s.pid_to = std::atof(m[2].str().c_str());
  s.smc_from = std::atof(m[3].str().c_str());
  s.smc_to = std::atof(m[4].str().c_str());
  return s;
}

TEST(ReadmeProse, TheChatteringSentenceFollowsTheTotalVariationItStates) {
  for (const double factor : {0.5, 3.0}) {
    ReadmeInputs in;
    in.pareto = WithTv(CommittedFronts(), factor).get<ParetoDoc>();
    const std::string md = OptimisationReadme(in);
    const Sentence s = ChatteringSentence(md);
    ASSERT_FALSE(s.text.empty()) << "no chattering sentence at factor " << factor << ":\n" << md;
    const bool rises = s.pid_to > s.pid_from && s.smc_to > s.smc_from;
    EXPECT_EQ(rises, factor > 1) << s.text;
    if (rises) {
      EXPECT_NE(s.text.find("the least-RMSE gains raise"), std::string::npos) << s.text;
    } else {
      EXPECT_EQ(s.text.find("raise"), std::string::npos) << "says raise while TV(u) falls: " << s.text;
      EXPECT_NE(s.text.find("they change"), std::string::npos) << s.text;
    }
  }
}

// One front raises TV(u), the other lowers it: no sentence claims both raise.
TEST(ReadmeProse, MixedDirectionsAreNotCalledARise) {
  json pareto = CommittedFronts();
  for (auto& front : pareto["fronts"]) {
    const double start = front["start"]["tv_u"].get<double>();
    const double factor = front["controller"] == "pid" ? 2.0 : 0.5;
    for (auto& p : front["points"]) p["tv_u"] = factor * start;
  }
  ReadmeInputs in;
  in.pareto = pareto.get<ParetoDoc>();
  const Sentence s = ChatteringSentence(OptimisationReadme(in));
  ASSERT_FALSE(s.text.empty());
  EXPECT_GT(s.pid_to, s.pid_from);
  EXPECT_LT(s.smc_to, s.smc_from);
  EXPECT_EQ(s.text.find("raise"), std::string::npos) << s.text;
}

// The answer line of the report, with equal_effort's rows set to PID RMSE =
// ratio x AISMC RMSE at every effort.
std::string AnswerAt(double ratio) {
  json pareto = CommittedFronts();
  for (auto& row : pareto["equal_effort"]) row["pid_rmse_deg"] = ratio * row["aismc_rmse_deg"].get<double>();
  ReadmeInputs in;
  in.pareto = pareto.get<ParetoDoc>();
  const std::string md = OptimisationReadme(in);
  const size_t at = md.find("**Answer.**");
  if (at == std::string::npos) return "";
  return md.substr(at, md.find('\n', at) - at);
}

TEST(ReadmeProse, TheAnswerCallsOnlyAnAdvantageOfFivePerCentOrMoreOne) {
  struct Case {
    double ratio;
    const char* verdict;
    const char* ahead;  // who the answer says is ahead, or ""
  };
  for (const Case k : {Case{1.25, "**Yes**", "the AISMC tracks better"}, Case{1.01, "**Not in any way that matters**",
                                                                            "the AISMC is ahead at every effort"},
                       Case{0.99, "**Not in any way that matters**", "the PID is ahead at every effort"},
                       Case{0.8, "**No**", "the PID tracks at least as well"}}) {
    const std::string answer = AnswerAt(k.ratio);
    ASSERT_FALSE(answer.empty()) << "no answer at ratio " << k.ratio;
    EXPECT_EQ(answer.rfind(std::string("**Answer.** ") + k.verdict, 0), 0u) << k.ratio << ": " << answer;
    EXPECT_NE(answer.find(k.ahead), std::string::npos) << k.ratio << ": " << answer;
    if (std::string(k.verdict) != "**Yes**") {
      EXPECT_EQ(answer.find("keeps an advantage"), std::string::npos) << k.ratio << ": " << answer;
    }
  }
}

}  // namespace
}  // namespace tra::optimize
