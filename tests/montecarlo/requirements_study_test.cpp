// A Monte Carlo study with [requirements]: the loss-of-control rule among
// them as kept_control, the report's Requirements section against
// summary.json, and the Sobol indices of the robustness columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/stats.hpp"

namespace tra::montecarlo {
namespace {

using namespace tra::montecarlo::testing;

// kLossOfControlStudy (losses of control and faults) with a requirement.
const std::string kLossStudy = std::string(kLossOfControlStudy) +
                               "\n[requirements]\n"
                               "bounded = always[0,] abs(e_deg) < 90\n";

// kSixInputStudy (48 runs: the Saltelli design of N = 6) with requirements.
const std::string kStudy = std::string(kSixInputStudy) +
                           "\n[requirements]\n"
                           "# never violated on these runs: the k = 0 headline\n"
                           "small = always[0,] abs(e_deg) < 50\n"
                           "track = always[0.3,] abs(e_deg) < 3.5\n"
                           "# the initial mass position alone: rho = l_init + 10\n"
                           "start = l_m > -10\n";

// The window of the loss-of-control rule [1.0, 1.5] s and mc.runs = 48 for the Saltelli design.
std::vector<std::string> StudyArgs(const TempDir& tmp, const std::string& text, const std::string& out,
                                   std::vector<std::string> extra = {}) {
  WriteText(tmp / "study.ini", text);
  std::vector<std::string> args = {"montecarlo", tmp / "study.ini", "--out", out, "--no-progress",
                                   "--mc.loss_window=0.5", "--mc.runs=48"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// The loss-of-control rule is a requirement of every study that has any:
// rho_kept_control < 0 exactly on the runs with lost_control = 1, for two
// bands (so that both verdicts occur with each), empty for a fault; its
// violations in summary.json are the losses and the faults.
TEST(RequirementsStudy, KeptControlIsViolatedExactlyWhenLostControlIsOne) {
  TempDir tmp;
  for (const char* band : {"5", "20"}) {
    SCOPED_TRACE(band);
    const std::string out = tmp / (std::string("mc") + band);
    const tra::testing::CliOutcome o = Tra(StudyArgs(tmp, kLossStudy, out, {"--no-report", std::string("--mc.loss_band_deg=") + band}));
    ASSERT_EQ(o.code, 0) << o.err;
    std::vector<std::string> header;
    const auto rows = CsvRows(out + "/runs.csv", &header);
    ASSERT_EQ(header[header.size() - 2], "rho_kept_control");
    ASSERT_EQ(header[header.size() - 3], "rho_bounded");
    const size_t status = Column(header, "status"), lost = Column(header, "lost_control");
    const size_t rho = Column(header, "rho_kept_control");
    const auto summary = nlohmann::json::parse(ReadText(out + "/summary.json"));
    for (const char* c : {"pid", "aismc"}) {
      SCOPED_TRACE(c);
      std::uint64_t runs = 0, ok = 0, losses = 0;
      for (const auto& row : rows) {
        if (row[1] != c) continue;
        ++runs;
        if (row[status] != "ok") {
          EXPECT_EQ(row[rho], "");
          EXPECT_EQ(row[lost], "");
          continue;
        }
        ++ok;
        const bool violated = std::stod(row[rho]) < 0;
        EXPECT_EQ(row[lost], violated ? "1" : "0") << "run " << row[0] << " rho " << row[rho];
        losses += violated;
      }
      EXPECT_GT(losses, 0u);
      EXPECT_LT(losses, ok);
      EXPECT_LT(ok, runs);  // faults too
      const auto& s = summary["controllers"][c];
      EXPECT_EQ(s["lost_control"]["count"].get<std::uint64_t>(), losses);
      const auto& k = s["requirements"]["kept_control"];
      EXPECT_EQ(k["formula"], std::string("not always[1,] abs(e_deg) > ") + band);
      EXPECT_EQ(k["violations"].get<std::uint64_t>(), losses + (runs - ok));
    }
    // DIR/study.ini does not write it (the study adds it again from the two keys).
    EXPECT_EQ(ReadText(out + "/study.ini").find("kept_control"), std::string::npos);
  }
}

// A study that defines kept_control itself is refused, naming the file and
// line and the two keys; nothing is written.
TEST(RequirementsStudy, AStudyThatDefinesKeptControlIsRefused) {
  TempDir tmp;
  const std::string text = kLossStudy + "kept_control = always[0,] abs(e_deg) < 5\n";
  const std::string line = std::to_string(std::count(kLossStudy.begin(), kLossStudy.end(), '\n') + 1);
  const std::string out = tmp / "out";
  const tra::testing::CliOutcome o = Tra(StudyArgs(tmp, text, out, {"--no-report"}));
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("study.ini:" + line + ": requirements.kept_control: the name is reserved"), std::string::npos)
      << o.err;
  EXPECT_NE(o.err.find("mc.loss_window and mc.loss_band_deg"), std::string::npos) << o.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // The same from the command line.
  const tra::testing::CliOutcome cli = Tra(StudyArgs(tmp, kLossStudy, out, {"--no-report", "--requirements.kept_control=phi < 1"}));
  EXPECT_EQ(cli.code, 2);
  EXPECT_NE(cli.err.find("--requirements.kept_control: requirements.kept_control: the name is reserved"),
            std::string::npos)
      << cli.err;
}

// kept_control's window starts at a time fixed by the nominal grid: an
// uncertain input of that grid (sim.t_end) is warned about, one that leaves
// the grid alone (the initial roll) is not.
TEST(RequirementsStudy, OnlyAnUncertainGridInputIsWarnedAboutForKeptControl) {
  TempDir tmp;
  const std::string warning = "kept_control counts its window from the end of the nominal run";
  const std::string base = std::string(kLossOfControlStudy) + "sim.phi0_deg = normal(-10, 1)\n";
  const std::string requirements = "\n[requirements]\nbounded = always[0,] abs(e_deg) < 90\n";
  const tra::testing::CliOutcome roll =
      Tra(StudyArgs(tmp, base + requirements, tmp / "roll", {"--no-report"}));
  ASSERT_EQ(roll.code, 0) << roll.err;
  EXPECT_EQ(roll.err.find(warning), std::string::npos) << roll.err;
  const tra::testing::CliOutcome end =
      Tra(StudyArgs(tmp, base + "sim.t_end = uniform(1.4, 1.6)\n" + requirements, tmp / "end",
                    {"--no-report"}));
  ASSERT_EQ(end.code, 0) << end.err;
  EXPECT_NE(end.err.find(warning + " (sim.t_end and the grid step as in the study); with uncertain.sim.t_end"),
            std::string::npos)
      << end.err;
}

// The cells of the Markdown table rows of `md` between `heading` and the next "## ".
std::vector<std::vector<std::string>> TableRows(const std::string& md, const std::string& heading) {
  const size_t from = md.find(heading);
  if (from == std::string::npos) return {};
  const size_t to = md.find("\n## ", from + heading.size());
  std::istringstream in(md.substr(from, to == std::string::npos ? std::string::npos : to - from));
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::istringstream cols(line.substr(1));
    std::string cell;
    while (std::getline(cols, cell, '|')) {
      const size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    rows.push_back(cells);
  }
  return rows;
}

// Whether `shown` is `value` rounded to `digits` significant digits.
void ExpectRounded(const std::string& shown, double value, int digits) {
  if (value == 0) {
    EXPECT_EQ(std::stod(shown), 0) << shown;
    return;
  }
  const double tolerance = 0.5 * std::pow(10.0, std::floor(std::log10(std::fabs(value))) - (digits - 1));
  EXPECT_NEAR(std::stod(shown), value, tolerance * (1 + 1e-9)) << shown;
}

// Whether `shown` ("12.3 %") is the probability `p` in percent to 3 significant digits.
void ExpectPercent(const std::string& shown, double p) {
  ASSERT_GE(shown.size(), 3u) << shown;
  EXPECT_EQ(shown.substr(shown.size() - 2), " %") << shown;
  ExpectRounded(shown.substr(0, shown.size() - 2), 100 * p, 3);
}

// The report's Requirements section: one row per requirement and controller
// whose numbers are summary.json's, a headline per controller (k = 0: the
// Wilson bound), a violation figure per requirement.
TEST(RequirementsStudy, TheReportsRequirementsSectionShowsSummaryJson) {
  TempDir tmp;
  const std::string out = tmp / "mc";
  const tra::testing::CliOutcome o = Tra(StudyArgs(tmp, kStudy, out));
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string md = ReadText(out + "/report.md");
  const auto summary = nlohmann::json::parse(ReadText(out + "/summary.json"));
  const auto rows = TableRows(md, "\n## Requirements\n");
  ASSERT_EQ(rows.size(), 4u * 2u);  // small, track, start, kept_control x PID, AISMC
  size_t row = 0;
  for (const char* name : {"small", "track", "start", "kept_control"}) {
    SCOPED_TRACE(name);
    for (const char* c : {"pid", "aismc"}) {
      const auto& r = summary["controllers"][c]["requirements"][name];
      const auto& cells = rows[row++];
      ASSERT_EQ(cells.size(), 9u);
      EXPECT_EQ(cells[0], std::string("`") + name + "`");
      EXPECT_EQ(cells[1], std::string(c) == "pid" ? "PID" : "AISMC");
      EXPECT_EQ(cells[2], std::to_string(r["violations"].get<std::uint64_t>()) + " / " +
                              std::to_string(r["runs"].get<std::uint64_t>()));
      ExpectPercent(cells[3], r["p_violation"].get<double>());
      const size_t comma = cells[4].find(',');
      ASSERT_EQ(cells[4].front(), '[');
      ExpectPercent(cells[4].substr(1, comma - 1), r["p_violation_ci"][0].get<double>());
      ExpectPercent(cells[4].substr(comma + 2, cells[4].size() - comma - 3), r["p_violation_ci"][1].get<double>());
      ExpectRounded(cells[5], r["p5"].get<double>(), 4);
      ExpectRounded(cells[6], r["p50"].get<double>(), 4);
      ExpectRounded(cells[7], r["p95"].get<double>(), 4);
      EXPECT_EQ(cells[8], std::to_string(r["infinite"].get<std::uint64_t>()));
    }
    EXPECT_TRUE(std::filesystem::exists(out + "/figures/violation_" + std::string(name) + ".png"));
  }
  // small is met by every run: its headline bounds p by the Wilson interval's upper end.
  const auto& small = summary["controllers"]["pid"]["requirements"]["small"];
  ASSERT_EQ(small["violations"], 0);
  double lo = 0, hi = 0;
  WilsonInterval(0, 48, kZ95, lo, hi);
  EXPECT_DOUBLE_EQ(small["p_violation_ci"][1].get<double>(), hi);
  const std::string headline = "**PID**: no violation in 48 runs: p < ";
  const size_t at = md.find("`small = always[0,] abs(e_deg) < 50`: " + headline);
  ASSERT_NE(at, std::string::npos) << md.substr(md.find("## Requirements"), 3000);
  const std::string bound = md.substr(at + std::string("`small = always[0,] abs(e_deg) < 50`: ").size() + headline.size());
  ExpectRounded(bound.substr(0, bound.find(' ')), 100 * hi, 3);
  // A requirement with violations states them with its interval.
  const auto& track = summary["controllers"]["pid"]["requirements"]["track"];
  ASSERT_GT(track["violations"].get<std::uint64_t>(), 0u);
  EXPECT_NE(md.find("**PID**: violated by " + std::to_string(track["violations"].get<std::uint64_t>()) + " of 48 runs, p = "),
            std::string::npos);
  // A study without requirements has no such section.
  const std::string plain = tmp / "plain";
  ASSERT_EQ(Tra(StudyArgs(tmp, kSixInputStudy, plain)).code, 0);
  EXPECT_EQ(ReadText(plain + "/report.md").find("## Requirements\n"), std::string::npos);
}

// mc.sensitivity=sobol: the indices of every rho_NAME column in summary.json,
// equal to the estimator applied to the runs.csv column; for rho = l_init + 10
// (a function of one input) the known indices: Jansen's first-order index of
// mass.l_init is 1, every other input's first-order and total indices 0.
TEST(RequirementsStudy, SobolIndicesOfEveryRobustnessColumn) {
  TempDir tmp;
  const std::string out = tmp / "sobol";
  const tra::testing::CliOutcome o = Tra(StudyArgs(tmp, kStudy, out, {"--mc.sensitivity=sobol", "--mc.bootstrap=100"}));
  ASSERT_EQ(o.code, 0) << o.err;
  const auto summary = nlohmann::json::parse(ReadText(out + "/summary.json"));
  std::vector<std::string> header;
  const auto rows = CsvRows(out + "/runs.csv", &header);
  const std::vector<std::string> inputs = {"mass.m", "mass.l_init", "mass.mu_k", "sensor.noise_std_deg",
                                           "mass.friction", "actuator.u_max"};
  for (const char* controller : {"pid", "aismc"}) {
    for (const char* name : {"small", "track", "start", "kept_control"}) {
      SCOPED_TRACE(std::string(controller) + " " + name);
      const std::string column = std::string("rho_") + name;
      const auto& j = summary["sobol"]["controllers"][controller][column];
      ASSERT_TRUE(j.is_object());
      std::vector<double> by_run;
      const size_t k = Column(header, column), status = Column(header, "status");
      for (const auto& row : rows)
        if (row[1] == controller)
          by_run.push_back(row[status] == "ok" && row[k] != "inf" && row[k] != "-inf" ? std::stod(row[k]) : NAN);
      const SobolIndices expected = SobolFromRuns(by_run, inputs.size(), 100, 3);
      EXPECT_EQ(j["n"].get<std::uint64_t>(), expected.n);
      // summary.json writes NaN as null.
      const auto same = [](const nlohmann::json& shown, double value) {
        return shown.is_null() ? std::isnan(value) : shown.get<double>() == value;
      };
      for (size_t i = 0; i < inputs.size(); ++i) {
        EXPECT_TRUE(same(j["first"][inputs[i]], expected.first[i])) << inputs[i];
        EXPECT_TRUE(same(j["total"][inputs[i]], expected.total[i])) << inputs[i];
        EXPECT_TRUE(same(j["first_jansen"][inputs[i]], expected.first_jansen[i])) << inputs[i];
        EXPECT_TRUE(same(j["first_ci95"][inputs[i]][0], expected.first_lo[i])) << inputs[i];
        EXPECT_TRUE(same(j["total_ci95"][inputs[i]][1], expected.total_hi[i])) << inputs[i];
      }
      if (std::string(name) != "small") {
        EXPECT_TRUE(std::isfinite(expected.total[1]));  // some are numbers
      }
    }
    const auto& start = summary["sobol"]["controllers"][controller]["rho_start"];
    EXPECT_EQ(start["n"], 6);
    EXPECT_NEAR(start["first_jansen"]["mass.l_init"].get<double>(), 1, 1e-12);
    for (const std::string& input : inputs) {
      if (input == "mass.l_init") continue;
      EXPECT_NEAR(start["first"][input].get<double>(), 0, 1e-12) << input;
      EXPECT_NEAR(start["total"][input].get<double>(), 0, 1e-12) << input;
    }
  }
  // The report shows them.
  const std::string md = ReadText(out + "/report.md");
  EXPECT_NE(md.find("### Sobol indices of `rho_track`"), std::string::npos);
  EXPECT_NE(md.find("### Sobol indices of `rho_kept_control`"), std::string::npos);
}

}  // namespace
}  // namespace tra::montecarlo
