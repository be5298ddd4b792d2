// A study's [requirements]: the section read from a file and the command
// line with its errors (file and line, the position in the formula), its
// study-file text read back, and a run's robustness checked against the
// definitions evaluated by hand over the run's rows.
#include "io/study_requirements.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "base/errors.hpp"
#include "model/options.hpp"
#include "model/params.hpp"
#include "sim/simulator.hpp"

namespace tra::requirements {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string dir = ::testing::TempDir() + "/tra_requirements_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The requirements of a study file and command-line settings.
StudyRequirements Load(const std::string& file, std::vector<config::Setting> command_line = {}) {
  RequirementsGroup group;
  config::Settings settings;
  settings.study_file = file;
  settings.command_line = std::move(command_line);
  settings.Load({&group});
  return group.requirements();
}

std::string ErrorOf(const std::string& file, std::vector<config::Setting> command_line = {}) {
  try {
    Load(file, std::move(command_line));
  } catch (const UsageError& e) {
    return e.what();
  }
  return "no error";
}

config::Setting Flag(const std::string& key, const std::string& value) { return {key, value, "--" + key, 0, {}}; }

TEST(StudyRequirementsTest, ReadsTheSectionInOrderWithCanonicalTextSourceAndNote) {
  const std::string path = WriteFile("read.ini",
                                     "[requirements]\n"
                                     "# after the transient\n"
                                     "track = always[2,]abs(e_deg)<0.5\n"
                                     "bounded = always[0,] (abs(u) < 30 or abs(e_deg) < 2)\n");
  const StudyRequirements r = Load(path);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].name(), "track");
  EXPECT_EQ(r[0].text, "always[2,] abs(e_deg) < 0.5");
  EXPECT_EQ(r[0].source, path + ":3");
  EXPECT_EQ(r[0].note, std::vector<std::string>{"after the transient"});
  EXPECT_EQ(r[1].name(), "bounded");
  EXPECT_EQ(r[1].text, "always[0,] (abs(u) < 30 or abs(e_deg) < 2)");
  // The section as written into a study file reads back to the same requirements.
  const std::string again = WriteFile("again.ini", RequirementsIni(r));
  const StudyRequirements back = Load(again);
  EXPECT_EQ(RequirementsIni(back), RequirementsIni(r));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].note, r[0].note);
  EXPECT_EQ(RequirementsIni({}), "");
}

TEST(StudyRequirementsTest, TheCommandLineAddsOrReplacesInPlace) {
  const std::string path = WriteFile("replace.ini", "[requirements]\n# why\ntrack = phi < 1\nlate = phi > 0\n");
  const StudyRequirements r = Load(path, {Flag("requirements.track", "phi < 2"), Flag("requirements.new", "u < 3")});
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].name(), "track");
  EXPECT_EQ(r[0].text, "phi < 2");
  EXPECT_EQ(r[0].source, "--requirements.track");
  EXPECT_EQ(r[0].note, std::vector<std::string>{"why"});
  EXPECT_EQ(r[1].name(), "late");
  EXPECT_EQ(r[2].name(), "new");
}

TEST(StudyRequirementsTest, ErrorsNameTheFileLineAndPosition) {
  const std::string bad = WriteFile("bad.ini", "[sim]\n\n[requirements]\ntrack = always[2,] abs(e_deg < 0.5\n");
  EXPECT_EQ(ErrorOf(bad), bad + ":4: requirements.track: at 22: expected ')'");
  const std::string window = WriteFile("window.ini", "[requirements]\ntrack = always[2, abs(e_deg) < 0.5\n");
  EXPECT_EQ(ErrorOf(window), window + ":2: requirements.track: at 11: expected a number or ']'");
  EXPECT_EQ(ErrorOf("", {Flag("requirements.track", "always[2,] abs(e_deg) < 0.5 and")}),
            "--requirements.track: at 32: expected a signal, 'abs', 'not', 'always', 'eventually' or '('");
  for (const std::string name : {"Track", "1st", "_x", "a-b", "a.b"})
    EXPECT_EQ(ErrorOf("", {Flag("requirements." + name, "phi < 1")}),
              "--requirements." + name +
                  ": a requirement's name is a lower-case letter followed by lower-case letters, digits or '_' "
                  "([a-z][a-z0-9_]*), is '" + name + "'")
        << name;
  const std::string named = WriteFile("named.ini", "[requirements]\nOk = phi < 1\n");
  EXPECT_NE(ErrorOf(named).find(named + ":2: requirements.Ok: a requirement's name"), std::string::npos);
  for (const std::string name : {"a", "track", "x9_y"}) EXPECT_TRUE(IsRequirementName(name)) << name;
}

TEST(StudyRequirementsTest, FindGivesTheIndexOrNamesTheSettingAndTheStudysRequirements) {
  const StudyRequirements reqs = Load(WriteFile("find.ini", "[requirements]\ntrack = phi < 1\npeak = u < 3\n"));
  EXPECT_EQ(Find(reqs, "worstcase.requirement = track", "track"), 0u);
  EXPECT_EQ(Find(reqs, "worstcase.requirement = peak", "peak"), 1u);
  const auto error = [](const StudyRequirements& r, const std::string& setting, const std::string& name) {
    try {
      Find(r, setting, name);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error(reqs, "optimize.max_violation.Track", "Track"),
            "optimize.max_violation.Track: the study has no requirement Track (its requirements: track, peak)");
  EXPECT_EQ(error({}, "mc.subset.requirement = track", "track"),
            "mc.subset.requirement = track: the study has no requirement track (it has none: a [requirements] "
            "section gives them, NAME = FORMULA)");
}

TEST(StudyRequirementsTest, ColumnsReadAreTheUnionInSignalOrder) {
  const std::string path = WriteFile("columns.ini", "[requirements]\na = abs(u) < 30\nb = e_deg < 1 and phi < 1\n");
  const std::vector<Signal> columns = ColumnsRead(Load(path));
  EXPECT_EQ(columns, (std::vector<Signal>{Signal::kPhi, Signal::kPhiRef, Signal::kU}));
  EXPECT_TRUE(ColumnsRead({}).empty());
}

// Three requirements whose robustness has a closed form in the rows:
// always[0,] abs(e_deg) < 10 is 10 - max_k |e_deg(t_k)|; eventually[2,] phi > 0.1
// is max over t_k >= 2 of phi(t_k) - 0.1; always[0,1] u <= 40 is 40 - max of
// u(t_k) over t_k <= 1; and a window past the run's end is empty.
TEST(StudyRequirementsTest, RunRobustnessEqualsTheDefinitionsOverTheRows) {
  const std::string path = WriteFile("closed.ini",
                                     "[requirements]\n"
                                     "small = always[0,] abs(e_deg) < 10\n"
                                     "reach = eventually[2,] phi > 0.1\n"
                                     "input = always[0,1] u <= 40\n"
                                     "after = eventually[9,] phi > 0\n");
  const StudyRequirements reqs = Load(path);
  Params p;
  p.sim.t_end = 3;
  std::vector<TrajectoryRow> rows;
  Simulate(p, [&](const TrajectoryRow& row) { rows.push_back(row); });
  ASSERT_GT(rows.size(), 100u);
  const double to_deg = 180.0 / 3.14159265358979323846;
  double max_e = 0, max_phi = -std::numeric_limits<double>::infinity(), max_u = max_phi;
  for (const TrajectoryRow& r : rows) {
    max_e = std::max(max_e, std::abs((r.phi - r.phi_ref) * to_deg));
    if (r.t >= 2 - 1e-9 * 3) max_phi = std::max(max_phi, r.phi);
    if (r.t <= 1 + 1e-9 * 3) max_u = std::max(max_u, r.u);
  }
  Simulator simulator;
  SimResult result;
  const std::vector<double> rho = RunRobustness(p, reqs, simulator, &result);
  ASSERT_TRUE(result.ok());
  ASSERT_EQ(rho.size(), 4u);
  EXPECT_EQ(rho[0], 10 - max_e);
  EXPECT_EQ(rho[1], max_phi - 0.1);
  EXPECT_EQ(rho[2], 40 - max_u);
  EXPECT_EQ(rho[3], -std::numeric_limits<double>::infinity());
  // The recorder fed by hand gives the same values, and again after Clear().
  SignalRecorder recorder(reqs);
  for (int pass = 0; pass < 2; ++pass) {
    recorder.Clear();
    for (const TrajectoryRow& r : rows) recorder.Add(r);
    EXPECT_EQ(recorder.Robustness(), rho) << pass;
    // The rows are moved into the signals and back, not copied: they are
    // still there, and give the same values again.
    EXPECT_EQ(recorder.rows(), rows.size()) << pass;
    EXPECT_EQ(recorder.Robustness(), rho) << pass;
  }
  // A refused value (not finite) leaves the rows in place, and later ones come after them.
  TrajectoryRow bad = rows.back();
  bad.t += 1;
  bad.phi = std::numeric_limits<double>::quiet_NaN();
  recorder.Add(bad);
  EXPECT_THROW(recorder.Robustness(), std::invalid_argument);
  EXPECT_EQ(recorder.rows(), rows.size() + 1);
  recorder.Clear();
  for (double v : recorder.Robustness()) EXPECT_TRUE(std::isnan(v));
}

// The run's noise given by the caller: always[0,] phi_meas < 10 is 10 - max_k phi_meas(t_k)
// over the rows of the run with that noise (a constant 0.2 rad offset here, far from the
// seeded noise); the recorder is reused; a run that does not complete gives NaN for each
// requirement; no requirements, no answer.
TEST(StudyRequirementsTest, RunRobustnessTakesTheRunsNoiseAndARecorder) {
  const StudyRequirements reqs =
      Load(WriteFile("noise.ini", "[requirements]\nmeasured = always[0,] phi_meas < 10\nsmall = abs(e_deg) < 90\n"));
  Params p;
  p.sim.t_end = 1;
  const std::vector<NoiseSample> noise(static_cast<size_t>(p.GridIntervals() + 1), NoiseSample{0.2, 0});
  double max_meas = -std::numeric_limits<double>::infinity();
  double first_e = 0;
  bool first = true;
  Simulate(p, [&](const TrajectoryRow& r) {
    max_meas = std::max(max_meas, r.phi_meas);
    if (first) first_e = (r.phi - r.phi_ref) * 180.0 / 3.14159265358979323846;
    first = false;
  }, &noise);
  Simulator simulator;
  SignalRecorder recorder;
  SimResult result;
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<double> rho = RunRobustness(p, reqs, simulator, &noise, recorder, result);
    ASSERT_TRUE(result.ok()) << pass;
    EXPECT_EQ(rho, (std::vector<double>{10 - max_meas, 90 - std::abs(first_e)})) << pass;
  }
  EXPECT_NE(RunRobustness(p, reqs, simulator)[0], 10 - max_meas);  // the seeded noise
  // A thin boundary layer of a continuous run needs about 2e4 steps: a budget of 1000 stops it.
  Params stopped;
  for (const auto& [k, v] : std::vector<std::pair<std::string, std::string>>{
           {"controller.sample_time", "0"}, {"sensor.noise_std_deg", "0"}, {"controller.Gamma", "0.01"},
           {"sim.max_steps", "1000"}})
    SetOption(stopped, k, v);
  const std::vector<double> none = RunRobustness(stopped, reqs, simulator, nullptr, recorder, result);
  EXPECT_EQ(result.status, Status::kSolverFailure);
  ASSERT_EQ(none.size(), 2u);
  for (double v : none) EXPECT_TRUE(std::isnan(v));
  EXPECT_TRUE(RunRobustness(p, {}, simulator, &noise, recorder, result).empty());
  EXPECT_TRUE(result.ok());
}

TEST(StudyRequirementsTest, RobustnessInJsonAndWords) {
  EXPECT_EQ(RobustnessJson(0.25), nlohmann::json(0.25));
  EXPECT_EQ(RobustnessJson(std::numeric_limits<double>::infinity()), nlohmann::json("inf"));
  EXPECT_EQ(RobustnessJson(-std::numeric_limits<double>::infinity()), nlohmann::json("-inf"));
  EXPECT_TRUE(RobustnessJson(std::nan("")).is_null());
  EXPECT_EQ(RobustnessText(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(RobustnessText(0.123456789), "0.123457");
  EXPECT_STREQ(Verdict(1e-300), "met");
  EXPECT_STREQ(Verdict(-1e-300), "violated");
  EXPECT_STREQ(Verdict(0), "on the boundary");
  EXPECT_STREQ(Verdict(std::nan("")), "not evaluated");
}

}  // namespace
}  // namespace tra::requirements
