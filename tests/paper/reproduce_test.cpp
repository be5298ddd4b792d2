// `tra reproduce`: the committed report's numbers equal a fresh run, and the
// command's Markdown and CSV are byte-identical from one run to the next.
//
// The fresh values are computed here from the core alone (study file,
// controller.type, the overrides as written in robustness.csv, tra::Simulate
// and a loop over the rows), not through the report's code, and compared at
// the precision the committed files print: within half a unit of the last
// printed digit (plus 1e-9 relative, for a platform's last-bit differences).
#include "paper/reproduce.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "base/format.hpp"
#include "cli/commands.hpp"
#include "model/options.hpp"
#include "io/study.hpp"
#include "sim/simulator.hpp"

namespace fs = std::filesystem;

namespace tra::paper {
namespace {

const fs::path kCommitted = fs::path(TRA_SOURCE_DIR) / "reports" / "paper";
constexpr const char* kRegenerate = "regenerate it with `build/src/tra reproduce --out reports/paper`";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}

// The CSV as maps from the header's names to the fields.
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::map<std::string, std::string>> rows;
  std::string line;
  if (!std::getline(in, line)) return rows;
  const std::vector<std::string> header = Split(line, ',');
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = Split(line, ',');
    EXPECT_EQ(fields.size(), header.size()) << path << ": " << line;
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

// Half a unit of the last digit of a printed number ("2.5932" -> 5e-5,
// "1.23457e-07" -> 5e-13, "23193" -> 0.5).
double HalfUnit(const std::string& printed) {
  const size_t e = printed.find_first_of("eE");
  const std::string mantissa = printed.substr(0, e);
  const int exponent = e == std::string::npos ? 0 : std::stoi(printed.substr(e + 1));
  const size_t dot = mantissa.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

void ExpectPrinted(const std::string& printed, double fresh, const std::string& what) {
  if (printed.empty()) {
    EXPECT_TRUE(std::isnan(fresh)) << what << ": printed as missing, fresh " << fresh;
    return;
  }
  const double value = std::stod(printed);
  EXPECT_LE(std::fabs(value - fresh), HalfUnit(printed) * (1 + 1e-9) + 1e-9 * std::fabs(fresh))
      << what << ": committed " << printed << ", fresh " << FormatDouble(fresh) << "; " << kRegenerate;
}

struct Fresh {
  SimResult result;
  double rmse_deg_after = kUnset, max_abs_e_deg_after = kUnset;
};

// One run from the study, the controller and the overrides, with the
// post-transient error computed here from the rows (t >= 2 s).
Fresh FreshRun(const std::string& case_name, const std::string& controller, const std::string& overrides) {
  Params p = LoadStudyFile(std::string(TRA_SOURCE_DIR) + "/studies/" + case_name + ".ini");
  SetOption(p, "controller.type", controller);
  if (!overrides.empty()) {
    for (const std::string& kv : Split(overrides, ';')) {
      const size_t eq = kv.find('=');
      SetOption(p, kv.substr(0, eq), kv.substr(eq + 1));
    }
  }
  p.Validate();
  Fresh f;
  double sum = 0, max_abs = 0;
  long n = 0;
  f.result = Simulate(p, [&](const TrajectoryRow& row) {
    if (row.t < 2.0) return;
    const double e = RadToDeg(row.phi - row.phi_ref);
    sum += e * e;
    max_abs = std::fmax(max_abs, std::fabs(e));
    ++n;
  });
  EXPECT_TRUE(f.result.ok()) << case_name << " " << controller << " " << overrides << ": " << f.result.message;
  f.rmse_deg_after = std::sqrt(sum / static_cast<double>(n));
  f.max_abs_e_deg_after = max_abs;
  return f;
}

TEST(ReproduceCommitted, MetricsCsvEqualsAFreshRun) {
  const fs::path path = kCommitted / "metrics.csv";
  ASSERT_TRUE(fs::exists(path)) << path << " is missing; " << kRegenerate;
  const auto rows = ReadCsv(path);
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows) {
    const std::string what = row.at("case") + " " + row.at("controller");
    const Fresh f = FreshRun(row.at("case"), row.at("controller"), "");
    const Metrics& m = f.result.metrics;
    ExpectPrinted(row.at("rmse_deg"), m.rmse_deg, what + " rmse_deg");
    ExpectPrinted(row.at("rmse_rad"), m.rmse_rad, what + " rmse_rad");
    ExpectPrinted(row.at("effort"), m.effort, what + " effort");
    ExpectPrinted(row.at("tv_u"), m.tv_u, what + " tv_u");
    ExpectPrinted(row.at("max_abs_u"), m.max_abs_u, what + " max_abs_u");
    ExpectPrinted(row.at("saturated_fraction"), m.saturated_fraction, what + " saturated_fraction");
    ExpectPrinted(row.at("overshoot_pct"), m.overshoot_pct.value_or(kUnset), what + " overshoot_pct");
    ExpectPrinted(row.at("settling_time"), m.settling_time.value_or(kUnset), what + " settling_time");
    EXPECT_EQ(row.at("events"), std::to_string(f.result.events.size())) << what;
    ExpectPrinted(row.at("rmse_deg_after_2s"), f.rmse_deg_after, what + " rmse_deg_after_2s");
    ExpectPrinted(row.at("max_abs_e_deg_after_2s"), f.max_abs_e_deg_after, what + " max_abs_e_deg_after_2s");
  }
}

TEST(ReproduceCommitted, RobustnessCsvEqualsFreshRuns) {
  const fs::path path = kCommitted / "robustness.csv";
  ASSERT_TRUE(fs::exists(path)) << path << " is missing; " << kRegenerate;
  const auto rows = ReadCsv(path);
  ASSERT_GE(rows.size(), 40u);
  std::map<std::string, int> per_reading;
  for (const auto& row : rows) {
    ++per_reading[row.at("reading")];
    const std::string what = row.at("reading") + " " + row.at("case") + " " + row.at("controller");
    const Fresh f = FreshRun(row.at("case"), row.at("controller"), row.at("overrides"));
    ExpectPrinted(row.at("rmse_deg"), f.result.metrics.rmse_deg, what + " rmse_deg");
    ExpectPrinted(row.at("rmse_rad"), f.result.metrics.rmse_rad, what + " rmse_rad");
    ExpectPrinted(row.at("rmse_deg_after_2s"), f.rmse_deg_after, what + " rmse_deg_after_2s");
  }
  EXPECT_EQ(per_reading["baseline"], 4);
  EXPECT_EQ(per_reading["omega_2"], 2) << "Case 2 only";
}

TEST(ReproduceCommitted, ReadmeTableOneEqualsAFreshRun) {
  const fs::path path = kCommitted / "README.md";
  ASSERT_TRUE(fs::exists(path)) << path << " is missing; " << kRegenerate;
  const std::string readme = ReadFile(path);
  EXPECT_NE(readme.find("build/src/tra reproduce --out reports/paper"), std::string::npos);
  int checked = 0;
  for (int c = 1; c <= 2; ++c) {
    for (const char* controller : {"PID", "AISMC"}) {
      const std::string prefix = "| Case " + std::to_string(c) + " | " + controller + " |";
      const size_t at = readme.find(prefix);  // the first such row is Table I's
      ASSERT_NE(at, std::string::npos) << prefix;
      const std::string line = readme.substr(at, readme.find('\n', at) - at);
      const std::vector<std::string> cells = Split(line, '|');
      // | case | controller | paper | as deg | as rad | ours deg | ours rad | bound |
      ASSERT_GE(cells.size(), 9u) << line;
      auto trim = [](std::string s) { return s.substr(1, s.size() - 2); };
      const Fresh f = FreshRun("case" + std::to_string(c), controller[0] == 'P' ? "pid" : "aismc", "");
      ExpectPrinted(trim(cells[6]), f.result.metrics.rmse_deg, prefix + " ours [deg]");
      ExpectPrinted(trim(cells[7]), f.result.metrics.rmse_rad, prefix + " ours [rad]");
      ++checked;
    }
  }
  EXPECT_EQ(checked, 4);
}

// The README opens with its answer: the first heading after the title is
// "## Answer", before the regeneration note, the set-up and Table I, and its
// ratios AISMC/PID of the RMSE are those of the committed metrics.csv (which
// MetricsCsvEqualsAFreshRun checks against fresh runs).
TEST(ReproduceCommitted, ReadmeOpensWithItsAnswer) {
  const std::string readme = ReadFile(kCommitted / "README.md");
  ASSERT_FALSE(readme.empty()) << kRegenerate;
  const size_t answer = readme.find("\n## Answer\n");
  ASSERT_NE(answer, std::string::npos);
  EXPECT_EQ(readme.find("\n## "), answer) << "a section before the answer";
  EXPECT_LT(answer, readme.find("Regenerate with"));
  EXPECT_LT(answer, readme.find("## Set-up"));
  const std::string text = readme.substr(answer, readme.find("\n## ", answer + 1) - answer);
  std::map<std::string, double> rmse_rad;
  for (const auto& row : ReadCsv(kCommitted / "metrics.csv"))
    rmse_rad[row.at("case") + " " + row.at("controller")] = std::stod(row.at("rmse_rad"));
  const std::string ratios = "AISMC/PID = " + Sig(rmse_rad.at("case1 aismc") / rmse_rad.at("case1 pid"), 3) +
                             " (Case 1) and " + Sig(rmse_rad.at("case2 aismc") / rmse_rad.at("case2 pid"), 3) +
                             " (Case 2)";
  EXPECT_NE(text.find(ratios), std::string::npos) << ratios << "\n" << text;
  EXPECT_NE(text.find("holds in our runs"), std::string::npos) << text;
}

class ReproduceCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tra-reproduce-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  int Run(const std::vector<std::string>& args) {
    out_.str("");
    err_.str("");
    return cli::Run(args, out_, err_);
  }

  // Every file under `root` (relative path -> bytes), except those under `skip`.
  static std::map<std::string, std::string> Files(const fs::path& root, const std::string& skip = "") {
    std::map<std::string, std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      if (!entry.is_regular_file()) continue;
      const std::string rel = fs::relative(entry.path(), root).string();
      if (!skip.empty() && rel.rfind(skip, 0) == 0) continue;
      files[rel] = ReadFile(entry.path());
    }
    return files;
  }

  fs::path dir_;
  std::ostringstream out_, err_;
};

TEST_F(ReproduceCommand, TwoRunsGiveByteIdenticalMarkdownAndCsv) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(Run({"reproduce", "--out", a.string(), "--no-figures", "--jobs", "1"}), cli::kExitOk) << err_.str();
  EXPECT_NE(out_.str().find("case1  pid"), std::string::npos) << "the metrics table: " << out_.str();
  ASSERT_EQ(Run({"reproduce", "--out", b.string(), "--no-figures", "--full-trajectories"}), cli::kExitOk)
      << err_.str();
  const auto fa = Files(a), fb = Files(b, "full/");
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    ASSERT_EQ(fb.count(name), 1u) << name;
    EXPECT_TRUE(bytes == fb.at(name)) << name << " differs between two runs";
  }
  for (const char* name : {"README.md", "metrics.csv", "robustness.csv", "events.csv", "data/case1_pid.csv",
                           "data/case2_aismc.csv", "data/case1_aismc.summary.json"})
    EXPECT_EQ(fa.count(name), 1u) << name;
  EXPECT_FALSE(fs::exists(a / "figures")) << "--no-figures";
  EXPECT_FALSE(fs::exists(a / "full")) << "full trajectories only on request";
  // The decimated data stay small; the full trajectories go to a git-ignored folder.
  EXPECT_LT(fa.at("data/case1_aismc.csv").size(), 200000u);
  EXPECT_EQ(ReadFile(b / "full" / ".gitignore").find("*\n") != std::string::npos, true);
  const std::string trajectory = ReadFile(b / "full" / "case2_pid" / "trajectory.csv");
  EXPECT_EQ(std::count(trajectory.begin(), trajectory.end(), '\n'), 10002);
  EXPECT_TRUE(fs::exists(b / "full" / "case2_pid" / "summary.json"));
}

TEST_F(ReproduceCommand, MissingGnuplotFailsBeforeAnyWork) {
  EXPECT_EQ(Run({"reproduce", "--out", dir_.string(), "--gnuplot", "tra-no-such-gnuplot"}), cli::kExitFailure);
  EXPECT_NE(err_.str().find("cannot run 'tra-no-such-gnuplot'"), std::string::npos) << err_.str();
  EXPECT_NE(err_.str().find("gnuplot-nox"), std::string::npos) << err_.str();
  EXPECT_NE(err_.str().find("--no-figures"), std::string::npos) << err_.str();
  EXPECT_FALSE(fs::exists(dir_ / "README.md"));
}

// A run that fails before its outputs are written leaves no folder behind
// where none was: neither DIR/ nor DIR/data/.
TEST_F(ReproduceCommand, AFailedRunCreatesNoFolder) {
  const fs::path out = dir_ / "new" / "paper";
  EXPECT_EQ(Run({"reproduce", "--out", out.string(), "--gnuplot", "tra-no-such-gnuplot"}), cli::kExitFailure);
  EXPECT_EQ(Run({"reproduce", "--out", out.string(), "--studies", (dir_ / "nowhere").string(), "--no-figures"}),
            cli::kExitUsage);
  EXPECT_EQ(Run({"reproduce", "--out", out.string(), "--jobs", "-1"}), cli::kExitUsage);
  EXPECT_FALSE(fs::exists(dir_ / "new")) << "a failed run created " << (dir_ / "new");
}

TEST_F(ReproduceCommand, BadOptionsAreUsageErrors) {
  EXPECT_EQ(Run({"reproduce", "--out", dir_.string(), "--jobs", "-1"}), cli::kExitUsage);
  EXPECT_NE(err_.str().find("--jobs must be >= 0"), std::string::npos) << err_.str();
  EXPECT_EQ(Run({"reproduce", "--no-such-option"}), cli::kExitUsage);
  EXPECT_EQ(Run({"reproduce", "--out", dir_.string(), "--studies", (dir_ / "nowhere").string(), "--no-figures"}),
            cli::kExitUsage);
  EXPECT_NE(err_.str().find("case1.ini"), std::string::npos) << err_.str();
  EXPECT_EQ(Run({"reproduce", "--help"}), cli::kExitOk);
  EXPECT_NE(out_.str().find("--full-trajectories"), std::string::npos);
}

TEST(ReproduceOptions, DefaultsValidate) {
  ReproduceOptions o;
  o.studies_dir = "studies";
  EXPECT_NO_THROW(o.Validate());
  EXPECT_EQ(o.out_dir, "reports/paper");
  EXPECT_TRUE(o.figures);
  EXPECT_FALSE(o.full_trajectories);
  o.jobs = -2;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o.jobs = 0;
  o.out_dir.clear();
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace tra::paper
