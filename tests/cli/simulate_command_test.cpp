// `tra simulate` end to end, in-process through tra::cli::Run (and once
// through the real executable): the files it writes, determinism, noise
// replay, bad input (exit 2) and integrator failure (exit 3), each leaving an
// earlier run's files untouched.
#include "cli/commands.hpp"

#include <gtest/gtest.h>

#include "support/cli_runner.hpp"
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/noise_file.hpp"
#include "model/options.hpp"
#include "model/noise.hpp"
#include "model/params.hpp"
#include "support/process.hpp"
#include "support/time_guard.hpp"

#include "support/scratch_dir.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const char* kHeader = "t,phi,phi_dot,l_m,l_m_dot,phi_ref,phi_meas,u_cmd,u,s,f_hat,f_r,mass_mode";

using RunResult = tra::testing::CliOutcome;
using tra::testing::Tra;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::vector<std::string> Split(const std::string& line, char sep = ',') {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) fields.push_back(field);
  return fields;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// Every regular file of a folder with its bytes (and so also the set of names).
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::directory_iterator(dir))
    files[entry.path().filename().string()] = entry.is_regular_file() ? ReadBytes(entry.path()) : "<not a file>";
  return files;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class CliTest : public testing::ScratchDirTest {
 protected:

  // `tra simulate ARGS --out DIR/out_name`; expects success.
  fs::path Simulate(const std::string& out_name, std::vector<std::string> args) {
    const fs::path out = dir_ / out_name;
    args.insert(args.begin(), "simulate");
    args.push_back("--out");
    args.push_back(out.string());
    const RunResult r = Tra(args);
    EXPECT_EQ(r.code, cli::kExitOk) << r.err;
    EXPECT_EQ(r.err, "");
    return out;
  }

};

TEST_F(CliTest, DefaultRunWritesTrajectoryAndSummary) {
  const fs::path out = Simulate("default", {});
  const std::vector<std::string> lines = Lines(ReadBytes(out / "trajectory.csv"));
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], kHeader);
  ASSERT_EQ(lines.size(), 1u + 10001u) << "N + 1 = 10001 rows for t_end 10, Ts 0.001";
  const size_t columns = Split(kHeader).size();
  for (size_t k = 0; k + 1 < lines.size(); ++k) {
    const std::vector<std::string> f = Split(lines[k + 1]);
    ASSERT_EQ(f.size(), columns) << "row " << k;
    // t_k from the integer k, never accumulated: exactly k * Ts as doubles.
    ASSERT_EQ(std::strtod(f[0].c_str(), nullptr), static_cast<double>(k) * 0.001) << "row " << k << ": " << f[0];
    for (size_t c = 1; c + 1 < columns; ++c) {
      char* end = nullptr;
      const double v = std::strtod(f[c].c_str(), &end);
      ASSERT_TRUE(*end == '\0' && std::isfinite(v)) << "row " << k << " column " << c << ": " << f[c];
    }
    const std::string& mode = f.back();
    ASSERT_TRUE(mode == "-1" || mode == "0" || mode == "1") << "row " << k << ": " << mode;
  }
  // Row 0 holds the initial state.
  const std::vector<std::string> row0 = Split(lines[1]);
  EXPECT_EQ(std::strtod(row0[1].c_str(), nullptr), DegToRad(-10.0));
  EXPECT_EQ(std::strtod(row0[3].c_str(), nullptr), -0.1);
  EXPECT_EQ(std::strtod(row0[5].c_str(), nullptr), DegToRad(-5.0));

  const json j = json::parse(ReadBytes(out / "summary.json"));
  for (const char* key : {"rmse_rad", "rmse_deg", "effort", "tv_u", "max_abs_u", "saturated_fraction",
                          "overshoot_pct", "settling_time"}) {
    ASSERT_TRUE(j["metrics"].contains(key)) << key;
    EXPECT_TRUE(j["metrics"][key].is_number()) << key << " (constant reference: all are numbers)";
  }
  EXPECT_NEAR(j["metrics"]["rmse_deg"].get<double>(), RadToDeg(j["metrics"]["rmse_rad"].get<double>()), 1e-12);
  EXPECT_LE(j["metrics"]["max_abs_u"].get<double>(), 30.0);
  EXPECT_EQ(j["parameters"], ResolvedParameters(Params{})) << "every option, as used";
  for (const auto& o : ModelOptions().options()) {
    const size_t dot = o.name.find('.');
    // The realistic actuator's options (docs/model.md 7) are written only when set.
    const bool written = !o.in_json || o.in_json(Params{});
    EXPECT_EQ(j["parameters"][o.name.substr(0, dot)].contains(o.name.substr(dot + 1)), written) << o.name;
  }
  ASSERT_TRUE(j["events"].is_array());
  EXPECT_FALSE(j["events"].empty()) << "the mass leaves -0.1 m on a -10 deg tilt: it must at least hit a stop";
  const std::set<std::string> kinds = {"stick", "reverse", "break+", "break-", "stop+", "stop-"};
  double last = 0;
  for (const auto& e : j["events"]) {
    ASSERT_TRUE(e["t"].is_number());
    EXPECT_EQ(kinds.count(e["kind"].get<std::string>()), 1u) << e;
    EXPECT_GE(e["t"].get<double>(), last);
    EXPECT_LE(e["t"].get<double>(), 10.0);
    last = e["t"].get<double>();
  }
  for (const char* key : {"steps", "rhs_evals", "root_evals", "reinits", "err_test_fails"}) {
    ASSERT_TRUE(j["solver"].contains(key)) << key;
    ASSERT_TRUE(j["solver"][key].is_number_integer()) << key;
    EXPECT_GE(j["solver"][key].get<long>(), 0) << key;
  }
  EXPECT_GT(j["solver"]["steps"].get<long>(), 0);
  EXPECT_GT(j["solver"]["rhs_evals"].get<long>(), 0);
  // No temporary or partial files are left.
  for (const auto& [name, bytes] : Snapshot(out)) EXPECT_TRUE(name == "trajectory.csv" || name == "summary.json") << name;
}

TEST_F(CliTest, TheMetricsArePrintedWithTheirUnits) {
  const fs::path out = dir_ / "units";
  const RunResult r = Tra({"simulate", "--sim.t_end=2", "--out", out.string()});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  for (const char* part : {"RMSE ", " deg (", " rad), effort ", " rad^2/s^3, TV(u) ", " rad/s^2, max |u| ",
                           " % of the time", ", overshoot ", " mass event"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << " in " << r.out;
  // Case 1 for 2 s with the AISMC settles (within 2 % of the step) before its end; the PID does not.
  EXPECT_NE(r.out.find(", settled at "), std::string::npos) << r.out;
  const RunResult pid = Tra({"simulate", "--sim.t_end=2", "--controller.type=pid", "--out", out.string()});
  EXPECT_NE(pid.out.find(", not settled"), std::string::npos) << pid.out;
}

TEST_F(CliTest, PlotDrawsTheTrajectoryFigure) {
  const fs::path out = dir_ / "plot";
  const RunResult r = Tra({"simulate", "--sim.t_end=2", "--plot", "--out", out.string()});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  EXPECT_NE(r.out.find("wrote " + out.string() + "/trajectory.png and " + out.string() + "/trajectory.svg"),
            std::string::npos)
      << r.out;
  const std::string png = ReadBytes(out / "trajectory.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string svg = ReadBytes(out / "trajectory.svg");
  for (const char* part : {"<svg", "(a) roll angle", "(b) input as applied", "(c) sliding mass"})
    EXPECT_NE(svg.find(part), std::string::npos) << part;
  // Without gnuplot the command stops before it simulates (exit 1, saying what to do), writing nothing.
  const RunResult missing =
      Tra({"simulate", "--sim.t_end=1", "--plot", "--gnuplot=/nonexistent/gnuplot", "--out", (dir_ / "np").string()});
  EXPECT_EQ(missing.code, cli::kExitFailure) << missing.err;
  EXPECT_NE(missing.err.find("gnuplot"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir_ / "np" / "summary.json"));
}

TEST_F(CliTest, ShortRunHasNPlusOneRows) {
  const fs::path out = Simulate("short", {"--sim.t_end=2", "--controller.sample_time=0.002"});
  EXPECT_EQ(Lines(ReadBytes(out / "trajectory.csv")).size(), 1u + 1001u);
}

TEST_F(CliTest, ThePaperStudiesRun) {
  const std::string studies = std::string(TRA_SOURCE_DIR) + "/studies/";
  const fs::path one = Simulate("case1", {studies + "case1.ini"});
  const json j1 = json::parse(ReadBytes(one / "summary.json"));
  EXPECT_EQ(j1["parameters"]["reference"]["type"], "constant");
  EXPECT_EQ(j1["parameters"], ResolvedParameters(Params{})) << "case1.ini is the default";
  EXPECT_EQ(Lines(ReadBytes(one / "trajectory.csv")).size(), 10002u);

  const fs::path two = Simulate("case2", {studies + "case2.ini"});
  const json j2 = json::parse(ReadBytes(two / "summary.json"));
  EXPECT_EQ(j2["parameters"]["reference"]["type"], "cosine");
  EXPECT_EQ(j2["parameters"]["reference"]["amplitude_deg"], 5.0);
  EXPECT_EQ(j2["parameters"]["reference"]["omega"], 1.0);
  EXPECT_EQ(Lines(ReadBytes(two / "trajectory.csv")).size(), 10002u);
  EXPECT_TRUE(j2["metrics"]["overshoot_pct"].is_null()) << "constant reference only";
  EXPECT_TRUE(j2["metrics"]["settling_time"].is_null()) << "constant reference only";
  EXPECT_TRUE(j2["metrics"]["rmse_rad"].is_number());
  double last = 0;
  for (const auto& e : j2["events"]) {
    EXPECT_GE(e["t"].get<double>(), last);
    last = e["t"].get<double>();
  }
  // The file with the PID from the command line.
  const fs::path pid = Simulate("case2_pid", {studies + "case2.ini", "--controller.type=pid", "--sim.t_end=2"});
  EXPECT_EQ(json::parse(ReadBytes(pid / "summary.json"))["parameters"]["controller"]["type"], "pid");
}

TEST_F(CliTest, SameSeedIsByteIdenticalOtherSeedDiffers) {
  const fs::path a = Simulate("a", {"--sim.t_end=2"});
  const fs::path b = Simulate("b", {"--sim.t_end=2"});
  EXPECT_EQ(ReadBytes(a / "trajectory.csv"), ReadBytes(b / "trajectory.csv"));
  EXPECT_EQ(ReadBytes(a / "summary.json"), ReadBytes(b / "summary.json"));
  const fs::path c = Simulate("c", {"--sim.t_end=2", "--sensor.seed=2"});
  EXPECT_NE(ReadBytes(a / "trajectory.csv"), ReadBytes(c / "trajectory.csv"));
  // Already the row at k = 0 differs: its phi_meas carries the first noise sample.
  EXPECT_NE(Lines(ReadBytes(a / "trajectory.csv"))[1], Lines(ReadBytes(c / "trajectory.csv"))[1]);
  // The PID too.
  const fs::path d = Simulate("d", {"--sim.t_end=2", "--controller.type=pid"});
  const fs::path e = Simulate("e", {"--sim.t_end=2", "--controller.type=pid"});
  EXPECT_EQ(ReadBytes(d / "trajectory.csv"), ReadBytes(e / "trajectory.csv"));
}

TEST_F(CliTest, ReplayedNoiseGivesTheSameTrajectory) {
  for (const std::string rate : {"0", "0.3"}) {
    SCOPED_TRACE("rate noise " + rate);
    Params p;
    p.sim.t_end = 2;
    p.sensor.rate_noise_std_deg = std::stod(rate);
    const fs::path noise = dir_ / ("noise" + rate + ".csv");
    WriteNoiseFile(noise.string(), GenerateNoise(p));
    const std::vector<std::string> common = {"--sim.t_end=2", "--sensor.rate_noise_std_deg=" + rate};
    const fs::path generated = Simulate("gen" + rate, common);
    std::vector<std::string> replay_args = common;
    replay_args.push_back("--sensor.noise_file=" + noise.string());
    const fs::path replayed = Simulate("replay" + rate, replay_args);
    EXPECT_EQ(ReadBytes(generated / "trajectory.csv"), ReadBytes(replayed / "trajectory.csv"));
    const json j = json::parse(ReadBytes(replayed / "summary.json"));
    EXPECT_EQ(j["parameters"]["sensor"]["noise_file"], noise.string());
  }
}

TEST_F(CliTest, ReplayedNoiseReplacesTheSeed) {
  Params p;
  p.sim.t_end = 1;
  const fs::path noise = dir_ / "noise.csv";
  WriteNoiseFile(noise.string(), GenerateNoise(p));
  const fs::path a = Simulate("a", {"--sim.t_end=1", "--sensor.noise_file=" + noise.string()});
  const fs::path b = Simulate("b", {"--sim.t_end=1", "--sensor.seed=99", "--sensor.noise_file=" + noise.string()});
  EXPECT_EQ(ReadBytes(a / "trajectory.csv"), ReadBytes(b / "trajectory.csv"));
}

// One bad input: exit 2, one line on err naming the option or file:line, the
// earlier run in `out` untouched (same names, same bytes). Each is refused
// before any simulation starts, so none needs a short sim.t_end.
struct BadInput {
  std::string what;
  std::vector<std::string> args;
  std::vector<std::string> message_parts;
};

TEST_F(CliTest, BadInputExitsTwoAndLeavesEarlierFilesUntouched) {
  const fs::path out = Simulate("out", {"--sim.t_end=2"});
  const std::map<std::string, std::string> before = Snapshot(out);
  ASSERT_EQ(before.size(), 2u);

  const fs::path inputs = dir_ / "inputs";
  fs::create_directory(inputs);
  const std::string bad_key = (inputs / "bad_key.ini").string();
  WriteText(bad_key, "[sim]\nt_end = 2\nbogus = 1\n");
  const std::string bad_value = (inputs / "bad_value.ini").string();
  WriteText(bad_value, "# comment\n[controller]\nkP = 1O0\n");
  const std::string malformed_ini = (inputs / "malformed.ini").string();
  WriteText(malformed_ini, "[sim]\nt_end 2\n");
  const std::string missing_ini = (inputs / "missing.ini").string();
  const std::string missing_noise = (inputs / "missing_noise.csv").string();
  const std::string malformed_noise = (inputs / "malformed_noise.csv").string();
  WriteText(malformed_noise, "k,n_phi,n_rate\n0,0.001,0\n1,abc,0\n");
  const std::string wrong_fields_noise = (inputs / "fields_noise.csv").string();
  WriteText(wrong_fields_noise, "0,0.001\n");
  const std::string short_noise = (inputs / "short_noise.csv").string();
  {
    Params p;
    p.sim.t_end = 0.1;  // 101 rows, the run needs 2001
    WriteNoiseFile(short_noise, GenerateNoise(p));
  }

  const std::vector<BadInput> cases = {
      {"unknown option", {"--sim.bogus=1"}, {"sim.bogus"}},
      {"unknown plain option", {"--bogus"}, {"bogus"}},
      {"unknown INI key", {bad_key}, {bad_key + ":3", "sim.bogus"}},
      {"non-numeric INI value", {bad_value}, {bad_value + ":3", "controller.kP", "'1O0'"}},
      {"malformed INI line", {malformed_ini}, {malformed_ini + ":2"}},
      {"missing study file", {missing_ini}, {missing_ini}},
      {"two study files", {bad_key, bad_value}, {"one study file"}},
      {"non-numeric value", {"--sim.t_end=abc"}, {"sim.t_end", "must be a number"}},
      {"empty value", {"--plant.l", ""}, {"plant.l", "must be a number"}},
      {"NaN", {"--controller.kP=nan"}, {"controller.kP", "finite"}},
      {"infinity", {"--controller.kD=inf"}, {"controller.kD", "finite"}},
      {"overflow", {"--plant.g=1e999"}, {"plant.g", "finite"}},
      {"unknown enum value", {"--controller.type=lqr"}, {"controller.type", "pid|aismc"}},
      {"negative seed", {"--sensor.seed=-1"}, {"sensor.seed", "non-negative"}},
      {"zero where positive is needed", {"--plant.l=0"}, {"plant.l must be > 0, is 0"}},
      {"negative where positive is needed", {"--controller.Gamma=-0.5"}, {"controller.Gamma must be > 0, is -0.5"}},
      {"negative end time", {"--sim.t_end=-2"}, {"sim.t_end must be > 0"}},
      {"Ts not dividing t_end", {"--sim.t_end=10", "--controller.sample_time=0.003"},
       {"controller.sample_time must divide sim.t_end"}},
      {"noise with the continuous controller", {"--controller.sample_time=0"},
       {"sensor.noise_std_deg", "continuous controller"}},
      {"noise file with the continuous controller",
       {"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--sensor.noise_file=" + short_noise},
       {"sensor.noise_file", "continuous controller"}},
      {"sign switching with the continuous controller",
       {"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--controller.switching=sign"},
       {"controller.switching", "continuous controller"}},
      {"mu_s below mu_k", {"--mass.mu_s=0.01"}, {"mass.mu_s"}},
      {"mass outside the stops", {"--mass.l_init=0.7"}, {"mass.l_init"}},
      {"unreadable noise file", {"--sensor.noise_file=" + missing_noise}, {"sensor.noise_file", missing_noise}},
      {"noise file is a folder", {"--sensor.noise_file=" + inputs.string()}, {"sensor.noise_file", inputs.string()}},
      {"malformed noise file", {"--sensor.noise_file=" + malformed_noise}, {malformed_noise + ":3", "'abc'"}},
      {"noise file with two fields", {"--sensor.noise_file=" + wrong_fields_noise},
       {wrong_fields_noise + ":1", "3 fields"}},
      {"too-short noise file", {"--sim.t_end=2", "--sensor.noise_file=" + short_noise},
       {short_noise, "has 101 rows", "needs 2001"}},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.what);
    std::vector<std::string> args = {"simulate"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.push_back("--out");
    args.push_back(out.string());
    const RunResult r = Tra(args);
    EXPECT_EQ(r.code, cli::kExitUsage) << r.err;
    EXPECT_EQ(r.out, "");
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    for (const auto& part : c.message_parts) EXPECT_TRUE(Contains(r.err, part)) << part << " in: " << r.err;
    EXPECT_EQ(Snapshot(out), before) << "the earlier run's files changed";
  }
}

TEST_F(CliTest, OutputFolderNotWritable) {
  // Tests may run as root, where permission bits do not stop a write: a
  // folder under a regular file can never be created.
  const fs::path earlier = Simulate("earlier", {"--sim.t_end=1"});
  const std::map<std::string, std::string> before = Snapshot(earlier);
  const fs::path file = dir_ / "regular_file";
  WriteText(file, "keep me\n");
  for (const fs::path& target : {file / "sub", file}) {
    SCOPED_TRACE(target.string());
    const RunResult r = Tra({"simulate", "--sim.t_end=1", "--out", target.string()});
    EXPECT_EQ(r.code, cli::kExitUsage) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_TRUE(Contains(r.err, "--out")) << r.err;
    EXPECT_TRUE(Contains(r.err, target.string())) << r.err;
    EXPECT_EQ(ReadBytes(file), "keep me\n");
  }
  EXPECT_EQ(Snapshot(earlier), before);
  // A missing --out is a usage error too.
  const RunResult r = Tra({"simulate", "--sim.t_end=1"});
  EXPECT_EQ(r.code, cli::kExitUsage);
  EXPECT_TRUE(Contains(r.err, "--out")) << r.err;
}

TEST_F(CliTest, OutputFolderIsCreated) {
  const fs::path out = Simulate("deep/er/folder", {"--sim.t_end=0.5"});
  EXPECT_TRUE(fs::is_regular_file(out / "trajectory.csv"));
  EXPECT_TRUE(fs::is_regular_file(out / "summary.json"));
}

// CVODE refuses tolerances below what double precision can deliver: with
// rtol = atol = 1e-300 its first step fails with CV_TOO_MUCH_ACC ("too much
// accuracy requested") at t = 0, which Params::Validate does not forbid (any
// positive tolerance is a valid input; only the integrator can judge it).
TEST_F(CliTest, IntegratorFailureExitsThreeAndKeepsThePartialTrajectory) {
  const fs::path out = Simulate("out", {"--sim.t_end=2"});
  const std::map<std::string, std::string> before = Snapshot(out);
  const RunResult r = Tra({"simulate", "--sim.t_end=2", "--sim.rtol=1e-300", "--sim.atol=1e-300", "--out",
                           out.string()});
  ASSERT_EQ(r.code, cli::kExitSolver) << r.err;
  EXPECT_TRUE(Contains(r.err, "t = 0")) << r.err;
  EXPECT_TRUE(Contains(r.err, "CVode")) << r.err;
  EXPECT_TRUE(Contains(r.err, "too much accuracy")) << "CVODE's own message: " << r.err;
  EXPECT_TRUE(Contains(r.err, "trajectory.partial.csv")) << r.err;
  ASSERT_TRUE(fs::is_regular_file(out / "trajectory.partial.csv"));
  const std::vector<std::string> partial = Lines(ReadBytes(out / "trajectory.partial.csv"));
  ASSERT_GE(partial.size(), 2u) << "the header and the row at t = 0";
  EXPECT_EQ(partial[0], kHeader);
  EXPECT_EQ(Split(partial[1])[0], "0");
  // The earlier run's files are byte-identical.
  EXPECT_EQ(ReadBytes(out / "trajectory.csv"), before.at("trajectory.csv"));
  EXPECT_EQ(ReadBytes(out / "summary.json"), before.at("summary.json"));
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_FALSE(Contains(entry.path().filename().string(), ".tmp-")) << entry.path();
}

TEST_F(CliTest, ASuccessfulRunRemovesAnEarlierFailuresPartialFiles) {
  const fs::path out = dir_ / "out";
  const RunResult failed = Tra({"simulate", "--sim.t_end=1", "--sim.rtol=1e-300", "--sim.atol=1e-300", "--out",
                                out.string()});
  ASSERT_EQ(failed.code, cli::kExitSolver) << failed.err;
  ASSERT_TRUE(fs::exists(out / "trajectory.partial.csv"));
  ASSERT_TRUE(fs::exists(out / "summary.partial.json"));
  Simulate("out", {"--sim.t_end=1"});
  EXPECT_FALSE(fs::exists(out / "trajectory.partial.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.partial.json"));
  EXPECT_TRUE(fs::exists(out / "trajectory.csv"));
}

// A failure after the start: a continuous run (thin boundary layer, about
// 2e4 steps) over a step budget of 1000 stops a few tens of ms into the run.
// The rows computed up to there are kept.
TEST_F(CliTest, IntegratorFailureAfterTheStartKeepsTheRowsComputed) {
  const fs::path out = Simulate("out", {"--sim.t_end=1"});
  const std::map<std::string, std::string> before = Snapshot(out);
  const RunResult r = Tra({"simulate", "--sim.t_end=1", "--controller.sample_time=0", "--sensor.noise_std_deg=0",
                           "--controller.Gamma=0.01", "--sim.max_steps=1000", "--out", out.string()});
  ASSERT_EQ(r.code, cli::kExitSolver) << r.err;
  EXPECT_TRUE(Contains(r.err, "took sim.max_steps = 1000 steps")) << r.err;
  const size_t at = r.err.find("reached t = ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const double t_fail = std::strtod(r.err.c_str() + at + 12, nullptr);
  EXPECT_GT(t_fail, 0.0) << r.err;
  const std::vector<std::string> partial = Lines(ReadBytes(out / "trajectory.partial.csv"));
  ASSERT_GE(partial.size(), 3u) << "the header and the rows at t = 0 and 0.001";
  EXPECT_EQ(partial[0], kHeader);
  for (size_t k = 1; k < partial.size(); ++k) {
    EXPECT_EQ(std::strtod(Split(partial[k])[0].c_str(), nullptr), static_cast<double>(k - 1) * 0.001);
    EXPECT_LE(std::strtod(Split(partial[k])[0].c_str(), nullptr), t_fail);
  }
  EXPECT_EQ(ReadBytes(out / "trajectory.csv"), before.at("trajectory.csv"));
  EXPECT_EQ(ReadBytes(out / "summary.json"), before.at("summary.json"));
}

TEST_F(CliTest, HelpListsEveryOptionWithUnitAndDefault) {
  const RunResult r = Tra({"simulate", "--help"});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  EXPECT_TRUE(Contains(r.out, "--out")) << r.out;
  // Each option's entry: from its "--name" to the next line that starts a new
  // option, whitespace collapsed (the help text is wrapped).
  const std::vector<std::string> lines = Lines(r.out);
  const Params defaults;
  for (const auto& o : ModelOptions().options()) {
    SCOPED_TRACE(o.name);
    std::string entry;
    for (size_t i = 0; i < lines.size() && entry.empty(); ++i) {
      const std::string& line = lines[i];
      const size_t start = line.find_first_not_of(' ');
      if (start == std::string::npos || line.compare(start, o.name.size() + 3, "--" + o.name + " ") != 0) continue;
      entry = line;
      for (size_t j = i + 1; j < lines.size(); ++j) {
        const size_t s = lines[j].find_first_not_of(' ');
        if (s == std::string::npos || lines[j].compare(s, 2, "--") == 0) break;  // "-u_max" may continue a line
        entry += " " + lines[j];
      }
    }
    ASSERT_FALSE(entry.empty()) << r.out;
    std::string collapsed;
    for (char c : entry)
      if (!(c == ' ' && !collapsed.empty() && collapsed.back() == ' ')) collapsed += c;
    EXPECT_TRUE(Contains(collapsed, "[" + o.unit + "]")) << collapsed;
    const std::string def = o.get(defaults);
    EXPECT_TRUE(Contains(collapsed, "(default: " + (def.empty() ? std::string("none") : def) + ")")) << collapsed;
    if (!o.choices.empty()) {
      EXPECT_TRUE(Contains(collapsed, o.choices)) << collapsed;
    }
  }
}

// The real executable, through the shell: exit codes reach the caller.
TEST_F(CliTest, ExecutableExitCodes) {
  const std::string exe = TRA_EXECUTABLE;
  ASSERT_TRUE(fs::is_regular_file(exe)) << exe;
  const fs::path out = dir_ / "exe_out";
  const std::string quiet = " >'" + (dir_ / "stdout.txt").string() + "' 2>'" + (dir_ / "stderr.txt").string() + "'";

  int status = std::system(("'" + exe + "' simulate --sim.bogus=1 --out '" + out.string() + "'" + quiet).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string err = ReadBytes(dir_ / "stderr.txt");
  EXPECT_TRUE(Contains(err, "sim.bogus")) << err;
  EXPECT_FALSE(fs::exists(out / "trajectory.csv"));

  status = std::system(("'" + exe + "' simulate --sim.t_end=0.2 --out '" + out.string() + "'" + quiet).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << ReadBytes(dir_ / "stderr.txt");
  EXPECT_EQ(Lines(ReadBytes(out / "trajectory.csv")).size(), 1u + 201u);

  status = std::system(("'" + exe + "'" + quiet).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

TEST_F(CliTest, AnEndStopTooCloseToTheCentreIsRefusedNotRunForEver) {
  // l_max = 1e-290 used to loop for ever in the event loop; 1e-300 let the mass through its stop.
  for (const char* l_max : {"1e-290", "1e-300"}) {
    const RunResult r = tra::testing::WithinSeconds(30, std::string("tra simulate --mass.l_max=") + l_max, [&] {
      return Tra({"simulate", std::string("--mass.l_max=") + l_max, "--mass.l_init=0", "--out", (dir_ / "o").string()});
    });
    EXPECT_EQ(r.code, cli::kExitUsage) << r.err;
    EXPECT_TRUE(Contains(r.err, std::string("mass.l_max must be >= 0.0001, is ") + l_max)) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "o"));
  }
}

TEST_F(CliTest, AnOptionWhereAValueBelongsIsNotTakenForTheValue) {
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  const RunResult r = Tra({"simulate", "--out", "--help"});
  fs::current_path(cwd);
  EXPECT_EQ(r.code, cli::kExitUsage) << r.err;
  EXPECT_TRUE(Contains(r.err, "--out needs a value, found the option '--help'")) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "--help"));
}

TEST_F(CliTest, TheSummaryIsRenamedIntoPlaceAfterTheTrajectory) {
  // summary.json describes trajectory.csv: the new one is the newer file.
  const fs::path out = Simulate("out", {"--sim.t_end=0.5"});
  Simulate("out", {"--sim.t_end=0.6"});
  EXPECT_GE(fs::last_write_time(out / "summary.json"), fs::last_write_time(out / "trajectory.csv"));
  EXPECT_EQ(nlohmann::json::parse(ReadBytes(out / "summary.json"))["rows"], Lines(ReadBytes(out / "trajectory.csv")).size() - 1);
}

// A signal in the middle of a long run: the process ends by the signal, the
// temporary trajectory it was writing is removed, and the earlier run's
// files are left as they were.
TEST_F(CliTest, ASignalDuringARunLeavesNoTemporaryAndTheEarlierFiles) {
  for (int signal : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal);
    const fs::path out = Simulate("out" + std::to_string(signal), {"--sim.t_end=0.3"});
    const auto before = Snapshot(out);
    ASSERT_EQ(before.size(), 2u);
    const pid_t pid = testing::Spawn({TRA_EXECUTABLE, "simulate", "--sim.t_end=20000", "--out", out.string()}, {},
                                     (dir_ / "stdout.txt").string(), (dir_ / "stderr.txt").string());
    ASSERT_GT(pid, 0);
    // Wait (at most 60 s) until its temporary trajectory has rows in it.
    bool writing = false;
    for (const auto start = std::chrono::steady_clock::now();
         !writing && std::chrono::steady_clock::now() - start < std::chrono::seconds(60);) {
      for (const auto& entry : fs::directory_iterator(out))
        if (Contains(entry.path().filename().string(), ".tmp-") && fs::file_size(entry.path()) > 100000) writing = true;
      if (!writing) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(writing) << "no temporary trajectory appeared in " << out;
    ASSERT_EQ(::kill(pid, signal), 0);
    EXPECT_EQ(testing::Wait(pid), 128 + signal) << ReadBytes(dir_ / "stderr.txt");
    const auto after = Snapshot(out);
    std::string names;
    for (const auto& [name, bytes] : after) names += " " + name;
    EXPECT_TRUE(after == before) << "files after the signal:" << names;
  }
}

// [requirements]: each one's robustness printed and in summary.json, equal
// to its closed form over trajectory.csv's rows (always[0,] abs(e_deg) < 10
// is 10 - max_k |e_deg(t_k)|), an empty window's -inf written as "-inf"; a
// formula refused exits 2 naming file, line and position, the earlier run intact.
TEST_F(CliTest, RequirementsRobustnessInTheTerminalAndSummary) {
  const fs::path study = dir_ / "req.ini";
  WriteText(study, "[sim]\nt_end = 2\n\n[requirements]\nsmall = always[0,] abs(e_deg) < 10\n"
                   "after = eventually[5,] phi > 0\n");
  const fs::path out = dir_ / "req";
  const RunResult r = Tra({"simulate", study.string(), "--requirements.late=always[1,] abs(e_deg) < 1e-9", "--out",
                           out.string()});
  ASSERT_EQ(r.code, cli::kExitOk) << r.err;
  const std::vector<std::string> lines = Lines(ReadBytes(out / "trajectory.csv"));
  double max_e = 0;
  const double to_deg = 180.0 / 3.14159265358979323846;
  for (size_t k = 1; k < lines.size(); ++k) {
    const std::vector<std::string> f = Split(lines[k]);
    max_e = std::max(max_e, std::abs((std::stod(f[1]) - std::stod(f[5])) * to_deg));
  }
  const json summary = json::parse(ReadBytes(out / "summary.json"));
  const json& req = summary.at("requirements");
  EXPECT_EQ(req.at("small").at("formula"), "always[0,] abs(e_deg) < 10");
  EXPECT_EQ(req.at("small").at("robustness").get<double>(), 10 - max_e);
  EXPECT_EQ(req.at("after").at("robustness"), "-inf");
  EXPECT_LT(req.at("late").at("robustness").get<double>(), 0);
  EXPECT_TRUE(Contains(r.out, "requirement small (always[0,] abs(e_deg) < 10): rho = ")) << r.out;
  EXPECT_TRUE(Contains(r.out, "requirement after (eventually[5,] phi > 0): rho = -inf, violated\n")) << r.out;
  EXPECT_TRUE(Contains(r.out, ", met\n")) << r.out;

  const std::map<std::string, std::string> before = Snapshot(out);
  WriteText(study, "[requirements]\nsmall = always[0, abs(e_deg) < 10\n");
  const RunResult bad = Tra({"simulate", study.string(), "--out", out.string()});
  EXPECT_EQ(bad.code, cli::kExitUsage);
  EXPECT_EQ(bad.err, "tra simulate: error: " + study.string() + ":2: requirements.small: at 11: expected a number or ']'\n");
  EXPECT_EQ(Snapshot(out), before);
  // Without requirements, summary.json has no such key.
  const json plain = json::parse(ReadBytes(Simulate("plain", {"--sim.t_end=0.5"}) / "summary.json"));
  EXPECT_FALSE(plain.contains("requirements"));
}

}  // namespace
}  // namespace tra
