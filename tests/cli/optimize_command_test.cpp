// `tra optimize` and `tra pareto` end to end, in-process through
// tra::cli::Run: the files written, best.ini reproducing J and the runs bit
// for bit, the [optimize] section of a study file, bad input (exit 2 with a
// message naming the option) and a small Pareto sweep.
#include "cli/commands.hpp"

#include <gtest/gtest.h>

#include "support/cli_runner.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plot/gnuplot.hpp"

#ifndef TRA_SOURCE_DIR
#define TRA_SOURCE_DIR "."
#endif

namespace tra {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using RunResult = tra::testing::CliOutcome;
using tra::testing::Tra;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json ReadJson(const fs::path& p) { return json::parse(Read(p)); }

void Write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tra_optimize_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A short optimisation: case 1 and case 2 for 0.5 s, 2 seeds, 2 gains.
std::vector<std::string> ShortRun(const fs::path& out) {
  return {"optimize",           "--sim.t_end=0.5",           "--optimize.seeds=2", "--optimize.params=k1,k2",
          "--optimize.max_evals=12", "--no-figures", "--out", out.string()};
}

double ParseJ(const std::string& text) {
  const size_t at = text.find("\nJ = ");
  EXPECT_NE(at, std::string::npos) << text;
  return std::strtod(text.c_str() + at + 5, nullptr);
}

TEST(OptimizeCommand, WritesItsFilesAndBestIniReproducesJBitForBit) {
  const fs::path dir = TempDir("roundtrip");
  const RunResult r = Tra(ShortRun(dir / "run"));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"result.json", "history.csv", "best.ini", "best_case1.ini", "best_case2.ini", "optimize.ini",
                        "scenarios/case1.ini", "scenarios/case2.ini"})
    EXPECT_TRUE(fs::exists(dir / "run" / f)) << f;
  const json result = ReadJson(dir / "run/result.json");
  EXPECT_EQ(result["controller"], "aismc");
  EXPECT_EQ(result["best"]["samples"].size(), 4u);
  EXPECT_EQ(result["objective"]["w_tv"].get<double>(), 0.1) << "TV(u) is weighed by default";
  EXPECT_EQ(result["start"]["J"].get<double>(), 1.1) << "w_rmse + w_tv with statistic = mean";
  EXPECT_TRUE(result["chattering"]["tv_u_ratio"].is_number());
  EXPECT_TRUE(result["bounds"]["k1"]["best_flag"].is_string());
  // The held-out check: 4 x the 4 training samples, on seeds the training never used in that scenario.
  const json& v = result["validation"];
  ASSERT_TRUE(v.is_object());
  EXPECT_EQ(v["samples"].get<long>(), 16);
  ASSERT_EQ(v["best"]["samples"].size(), 16u);
  for (const auto& sample : v["best"]["samples"]) {
    for (const auto& sc : result["scenarios"]) {
      if (sc["name"] != sample["scenario"]) continue;
      for (const auto& seed : sc["seeds"]) EXPECT_NE(seed, sample["seed"]) << sample.dump();
    }
  }
  EXPECT_TRUE(v["validated"].is_boolean());
  EXPECT_EQ(v["train_J_start"].get<double>(), 1.1);
  EXPECT_TRUE(result["stages"][0]["result"].is_string());
  EXPECT_GT(result["evaluations_per_second"].get<double>(), 0);

  // J again, from the written set-up and best.ini: bit for bit.
  const RunResult e = Tra({"optimize", (dir / "run/optimize.ini").string(), "--evaluate", (dir / "run/best.ini").string()});
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(ParseJ(e.out), result["best"]["J"].get<double>()) << e.out;

  // Every run: best_<i>.ini through tra simulate with the sample's seed.
  const RunResult s = Tra({"simulate", (dir / "run/best_case2.ini").string(), "--sensor.seed=2", "--out",
                           (dir / "sim").string()});
  ASSERT_EQ(s.code, 0) << s.err;
  const json metrics = ReadJson(dir / "sim/summary.json")["metrics"];
  json sample;
  for (const auto& x : result["best"]["samples"])
    if (x["scenario"] == "case2" && x["seed"] == 2) sample = x["metrics"];
  ASSERT_FALSE(sample.is_null());
  for (const char* m : {"rmse_rad", "effort", "tv_u", "max_abs_u", "saturated_fraction"})
    EXPECT_EQ(metrics[m].get<double>(), sample[m].get<double>()) << m;

  // The set-up repeats the whole optimisation: the same history, byte for byte.
  const RunResult again = Tra({"optimize", (dir / "run/optimize.ini").string(), "--no-figures", "--optimize.threads=1",
                               "--out", (dir / "again").string()});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(Read(dir / "run/history.csv"), Read(dir / "again/history.csv"));
  fs::remove_all(dir);
}

// A budget that runs out while J still falls is a warning on the terminal and
// converged: false in result.json, with the stage, its stop reason and J's
// fall over its last evaluations; a search that stops by its tolerance converged.
// --check-gradient: the exact gradient beside central differences, agreeing, exit 0; no output folder.
// With LD_SLSQP the run says how its gradients were computed (exact, none by differences).
TEST(OptimizeCommand, CheckGradientAndAGradientAlgorithm) {
  const fs::path dir = TempDir("gradient");
  const RunResult check = Tra({"optimize", "--sim.t_end=0.5", "--optimize.seeds=2", "--optimize.params=k1,k2,Gamma",
                               "--check-gradient"});
  ASSERT_EQ(check.code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("exact dJ/dgain"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("of the largest component: agree"), std::string::npos) << check.out;
  std::vector<std::string> args = ShortRun(dir / "ld");
  args.push_back("--optimize.algorithm=LD_SLSQP");
  const RunResult r = Tra(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(" exact (the samples' derivatives), 0 by central differences"), std::string::npos) << r.out;
  std::ifstream in((dir / "ld/result.json").string());
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_GT(j.at("gradients").at("exact").get<long>(), 0);
  EXPECT_EQ(j.at("gradients").at("differences").get<long>(), 0);
}

// With CVODE's methods the exact gradient comes from CVODES's sensitivities: the same gradient as dopri5's
// (to 1e-6 of it), and LD_SLSQP takes J from the runs with derivatives (their values are the plain runs').
// At the default tolerance, BDF's central differences move with its step sequence and disagree: the check
// says so beside its verdict; at a tight tolerance they agree.
TEST(OptimizeCommand, CheckGradientWithCvode) {
  const std::vector<std::string> base = {"optimize", "--sim.t_end=2", "--optimize.seeds=1", "--check-gradient"};
  auto gradient = [](const std::string& out) {
    std::vector<double> g;
    std::istringstream in(out.substr(out.find("step\n") + 5));
    std::string gain;
    double value = 0, exact = 0, difference = 0, step = 0;
    while (in >> gain >> value >> exact >> difference >> step) g.push_back(exact);
    return g;
  };
  std::vector<std::string> args = base;
  args.push_back("--sim.method=dopri5");
  const RunResult dopri5 = Tra(args);
  ASSERT_EQ(dopri5.code, 0) << dopri5.out << dopri5.err;
  args.back() = "--sim.method=bdf";
  const RunResult bdf = Tra(args);
  EXPECT_EQ(bdf.code, 1) << bdf.out;
  EXPECT_NE(bdf.out.find("DISAGREE"), std::string::npos) << bdf.out;
  EXPECT_NE(bdf.out.find("note: with sim.method=bdf the central differences carry CVODE's step sequence"),
            std::string::npos)
      << bdf.out;
  EXPECT_EQ(dopri5.out.find("note: with sim.method"), std::string::npos);
  const std::vector<double> a = gradient(dopri5.out), b = gradient(bdf.out);
  ASSERT_EQ(a.size(), 5u) << dopri5.out;
  ASSERT_EQ(b.size(), a.size()) << bdf.out;
  for (size_t j = 0; j < a.size(); ++j) EXPECT_NEAR(b[j], a[j], 1e-6 * std::fabs(a[j])) << j;
  args.insert(args.end(), {"--sim.rtol=1e-13", "--sim.atol=1e-15"});
  const RunResult tight = Tra(args);
  EXPECT_EQ(tight.code, 0) << tight.out;
  EXPECT_NE(tight.out.find("of the largest component: agree"), std::string::npos) << tight.out;
}

// A robust design (a quantile over uncertain samples) with constraints: --check-gradient checks J's and
// each constraint's exact gradient against central differences; LD_SLSQP runs on them, and result.json
// counts the exact and the fall-back gradients and the runs with derivatives among the simulations.
TEST(OptimizeCommand, RobustConstrainedDesignOnExactGradients) {
  const fs::path dir = TempDir("gradient-robust");
  const std::vector<std::string> robust = {"--optimize.uncertain=" TRA_SOURCE_DIR "/studies/robustness.ini",
                                           "--optimize.uncertain_samples=4", "--optimize.statistic=quantile",
                                           "--optimize.algorithm=LD_SLSQP", "--optimize.max_tv_u=3000",
                                           "--optimize.max_mean_effort=150"};
  std::vector<std::string> check = {"optimize", "--sim.t_end=0.5", "--optimize.seeds=1",
                                    "--optimize.params=k1,k2,Gamma", "--check-gradient"};
  check.insert(check.end(), robust.begin(), robust.end());
  const RunResult c = Tra(check);
  ASSERT_EQ(c.code, 0) << c.out << c.err;
  EXPECT_NE(c.out.find("gradient of the constraint max_tv_u[case2]"), std::string::npos) << c.out;
  EXPECT_EQ(c.out.find("DISAGREE"), std::string::npos) << c.out;
  EXPECT_EQ(c.out.find("no exact gradient"), std::string::npos) << c.out;
  std::vector<std::string> args = ShortRun(dir / "ld");
  args.insert(args.end(), robust.begin(), robust.end());
  args.push_back("--optimize.validate=false");
  const RunResult r = Tra(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gradients of the constraints: "), std::string::npos) << r.out;
  std::ifstream in((dir / "ld/result.json").string());
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& g = j.at("gradients");
  const long exact = g.at("exact").get<long>(), samples = 2 * 4 * 2;
  EXPECT_GT(exact, 0);
  EXPECT_EQ(exact + g.at("differences").get<long>(), g.at("constraints").at("exact").get<long>() / 3 +
                                                         g.at("constraints").at("differences").get<long>() / 3)
      << "three constraints (max_tv_u in two scenarios, the mean effort) per gradient";
  // One run with derivatives per sample and gradient; the plain runs are those of the evaluations not asked
  // with a gradient, and of the start.
  EXPECT_EQ(g.at("differentiated_simulations").get<long>(), samples * (exact + g.at("differences").get<long>()));
  EXPECT_GT(j.at("simulations").get<long>(), g.at("differentiated_simulations").get<long>());
}

TEST(OptimizeCommand, AResultSaysWhetherItConverged) {
  const fs::path dir = TempDir("converged");
  const RunResult cut = Tra(ShortRun(dir / "cut"));
  ASSERT_EQ(cut.code, 0) << cut.err;
  const json j = ReadJson(dir / "cut/result.json");
  EXPECT_FALSE(j.at("converged").get<bool>());
  const json& stage = j.at("convergence").at("stages").at(0);
  EXPECT_EQ(stage.at("stop_reason"), "MAXEVAL_REACHED");
  EXPECT_EQ(stage.at("stop_reason"), j.at("stages").at(0).at("result"));
  EXPECT_EQ(stage.at("evaluations").get<long>(), 12);
  EXPECT_EQ(stage.at("window").get<long>(), 11);
  EXPECT_GT(stage.at("relative_change").get<double>(), j.at("convergence").at("threshold").get<double>());
  EXPECT_NE(cut.out.find("WARNING: NOT converged: main LN_BOBYQA stopped at MAXEVAL_REACHED with the best J still "
                         "falling"),
            std::string::npos)
      << cut.out;
  EXPECT_NE(cut.err.find("tra optimize: warning: NOT converged"), std::string::npos) << cut.err;

  std::vector<std::string> args = ShortRun(dir / "tol");
  *std::find(args.begin(), args.end(), "--optimize.max_evals=12") = "--optimize.max_evals=400";
  args.push_back("--optimize.xtol_rel=0.05");
  const RunResult tol = Tra(args);
  ASSERT_EQ(tol.code, 0) << tol.err;
  const json k = ReadJson(dir / "tol/result.json");
  EXPECT_NE(k.at("stages").at(0).at("result"), "MAXEVAL_REACHED") << "stopped by its tolerance";
  EXPECT_TRUE(k.at("converged").get<bool>());
  EXPECT_NE(tol.out.find("\n  converged\n"), std::string::npos) << tol.out;
  EXPECT_EQ(tol.err.find("NOT converged"), std::string::npos) << tol.err;
  fs::remove_all(dir);
}

TEST(OptimizeCommand, StudyFileOptionsAndScenarioPathsRelativeToIt) {
  const fs::path dir = TempDir("ini");
  fs::copy_file(TRA_SOURCE_DIR "/studies/case1.ini", dir / "c1.ini");
  Write(dir / "study.ini",
        "[controller]\ntype = pid\nkP = 200\n\n[optimize]\nscenarios = c1.ini\nseeds = 1\nparams = kP, kD\n"
        "max_evals = 6\nlower.kP = 100\nupper.kP = 400\n");
  const RunResult r = Tra({"optimize", (dir / "study.ini").string(), "--sim.t_end=0.4", "--optimize.seeds=2",
                           "--no-figures", "--out", (dir / "out").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json result = ReadJson(dir / "out/result.json");
  EXPECT_EQ(result["controller"], "pid");
  EXPECT_EQ(result["start"]["gains"]["kP"].get<double>(), 200.0) << "the start is the study's [controller]";
  EXPECT_EQ(result["bounds"]["kP"]["upper"].get<double>(), 400.0);
  EXPECT_EQ(result["scenarios"].size(), 1u);
  EXPECT_EQ(result["scenarios"][0]["seeds"].size(), 2u) << "the command line wins over the file";
  EXPECT_EQ(result["scenarios"][0]["t_end"].get<double>(), 0.4) << "model options apply to every scenario";
  fs::remove_all(dir);
}

TEST(OptimizeCommand, FiguresAreDrawnWhenGnuplotIsThere) {
  try {
    plot::CheckGnuplot();
  } catch (const plot::GnuplotError& e) {
    GTEST_SKIP() << e.what();
  }
  const fs::path dir = TempDir("figures");
  std::vector<std::string> args = ShortRun(dir);
  args.erase(std::find(args.begin(), args.end(), "--no-figures"));
  *std::find(args.begin(), args.end(), "--optimize.max_evals=12") = "--optimize.max_evals=4";
  const RunResult r = Tra(args);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"convergence.png", "convergence.svg", "trajectories_case1.png", "trajectories_case2.svg"})
    EXPECT_GT(fs::file_size(dir / f), 1000u) << f;
  fs::remove_all(dir);
}

struct BadInput {
  std::vector<std::string> args;
  std::string message;
};

TEST(OptimizeCommand, BadInputExitsTwoWithAMessageNamingTheOption) {
  const fs::path dir = TempDir("bad");
  Write(dir / "broken.ini", "[sim]\nt_end = abc\n");
  Write(dir / "unknown.ini", "[optimize]\nfoo = 1\n");
  const std::string broken = (dir / "broken.ini").string();
  const std::string case2 = TRA_SOURCE_DIR "/studies/case2.ini";
  const std::vector<BadInput> cases = {
      {{"--optimize.algorithm=FOO"}, "optimize.algorithm: unknown NLopt algorithm 'FOO'; the derivative-free ones are: "},
      {{"--optimize.algorithm=LD_LBFGS", "--optimize.max_abs_u=20"},
       "optimize.algorithm: LD_LBFGS takes no inequality constraints (optimize.max_overshoot_pct, "},
      {{"--optimize.max_fail_probability=0.1"}, "optimize.max_fail_probability needs optimize.fail_if"},
      {{"--optimize.fail_if=rmse_deg > 1"}, "optimize.fail_if needs optimize.uncertain"},
      {{"--optimize.uncertain=" + broken}, "optimize.uncertain: "},
      {{"--optimize.starts=3", "--optimize.algorithm=GN_DIRECT_L"}, "optimize.starts: 3 starts need a local"},
      {{"--optimize.params=k1,foo"}, "optimize.params: unknown gain 'foo'"},
      {{"--optimize.params=k1,,k2"}, "optimize.params must not hold an empty item (two commas, or one at an end), is 'k1,,k2'"},
      {{"--optimize.params=k1,"}, "optimize.params must not hold an empty item"},
      {{"--optimize.params=kP"}, "optimize.params: kP is a gain of the pid controller, the optimised one is aismc"},
      {{"--optimize.params=Gamma", "--controller.switching=sign"}, "Gamma has no effect with controller.switching = sign"},
      {{"--optimize.lower.foo=1"}, "unrecognised option '--optimize.lower.foo' (options of optimize.lower.*: "},
      {{"--optimize.lower.k1=20", "--optimize.upper.k1=10"}, "optimize.lower.k1 = 20 is above optimize.upper.k1 = 10"},
      {{"--optimize.lower.k1=20"}, "the start controller.k1 = 15 lies outside the bounds [optimize.lower.k1 = 20"},
      {{"--optimize.lower.k1=0"}, "optimize.lower.k1 = 0 is not a valid gain: controller.k1 must be > 0"},
      {{"--optimize.w_rmse=0", "--optimize.w_tv=0"}, "optimize.w_rmse, optimize.w_effort, optimize.w_tv are all 0"},
      {{"--optimize.w_tv=-1"}, "optimize.w_tv must be >= 0"},
      {{"--optimize.scenarios=" + broken}, "optimize.scenarios: " + broken + ":2: sim.t_end must be a number"},
      {{"--optimize.scenarios=" + (dir / "missing.ini").string()}, "optimize.scenarios: "},
      {{"--optimize.max_abs_u=20"}, "optimize.algorithm: LN_BOBYQA cannot take the constraints"},
      {{"--optimize.max_abs_u=20", "--optimize.algorithm=GN_DIRECT_L"}, "LN_COBYLA"},
      {{"--optimize.max_overshoot_pct=5", "--optimize.algorithm=LN_COBYLA", "--optimize.scenarios=" + case2},
       "optimize.max_overshoot_pct: no scenario has a constant reference"},
      {{"--optimize.seeds=0"}, "optimize.seeds must be >= 1, is 0"},
      {{"--optimize.statistic=median"}, "optimize.statistic must be one of mean|mean_std|worst"},
      {{"--optimize.xtol_rel=abc"}, "optimize.xtol_rel must be a number"},
      {{"--optimize.algorithm=GN_DIRECT_L", "--optimize.max_evals=0"}, "optimize.max_evals: the global algorithm"},
      {{(dir / "unknown.ini").string()}, "unknown key 'optimize.foo'"},
      {{"--sim.t_end=-1"}, "sim.t_end"},
      // A model option that breaks a rule is named as such, not as a gain bound.
      {{"--sim.rtol=0.1"}, "case1.ini (with the command line's model options and the study's [controller]): "
                           "sim.rtol must be < 0.01, is 0.1"},
      {{"--optimize.crosscheck=-1"}, "optimize.crosscheck must be >= 0"},
      {{"--optimize.min_phase_margin_deg=45"},
       "max_mean_effort, min_gain_margin_db, min_phase_margin_deg, max_violation.NAME, min_robustness.NAME); "},
      {{"--optimize.min_phase_margin_deg=180", "--optimize.algorithm=LN_COBYLA"}, "optimize.min_phase_margin_deg must be < 180"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"optimize"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"--no-figures", "--out", (dir / "out").string()});
    const RunResult r = Tra(args);
    EXPECT_EQ(r.code, 2) << c.args[0] << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << "expected '" << c.message << "' in: " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_FALSE(fs::exists(dir / "out/result.json")) << c.args[0];
  }
  const RunResult no_out = Tra({"optimize"});
  EXPECT_EQ(no_out.code, 2);
  EXPECT_NE(no_out.err.find("--out DIR is required"), std::string::npos);
  fs::remove_all(dir);
}

// The ensemble method by default (dopri5), cross-checked against CVODE on
// optimize.crosscheck of the best gains' training samples; CVODE when asked,
// with no cross-check; a cross-check beyond the contract (here: continuous
// mode at a loose tolerance, where the two integrators part by 6e-5 rad)
// writes its results and exits 1.
TEST(OptimizeCommand, Dopri5ByDefaultCrossCheckedAgainstCvode) {
  const fs::path dir = TempDir("crosscheck");
  const std::vector<std::string> base = {"optimize", "--sim.t_end=2", "--optimize.seeds=2", "--optimize.params=k1,k2",
                                         "--optimize.max_evals=4", "--optimize.validate=false", "--no-figures"};
  auto run = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"--out", (dir / out).string()});
    return Tra(args);
  };
  const RunResult fast = run("fast", {});
  ASSERT_EQ(fast.code, 0) << fast.err;
  const json check = ReadJson(dir / "fast/result.json")["crosscheck"];
  ASSERT_TRUE(check.is_object());
  EXPECT_EQ(check["method"], "dopri5");
  EXPECT_EQ(check["samples"], json::array({0, 1, 2, 3}));
  EXPECT_TRUE(check["passed"].get<bool>());
  EXPECT_LE(check["max_metric_difference"]["rmse_rad"].get<double>(), 1e-6);
  EXPECT_NE(fast.out.find("cross-check of the best gains (sim.method=dopri5) with CVODE Adams on 4 training samples"),
            std::string::npos)
      << fast.out;
  EXPECT_NE(Read(dir / "fast/best_case1.ini").find("method = dopri5"), std::string::npos);

  const RunResult cvode = run("cvode", {"--sim.method=adams"});
  ASSERT_EQ(cvode.code, 0) << cvode.err;
  EXPECT_TRUE(ReadJson(dir / "cvode/result.json")["crosscheck"].is_null());
  EXPECT_EQ(cvode.out.find("cross-check"), std::string::npos);
  // The two methods' J agree to the contract's order, not bit for bit.
  const double j_fast = ReadJson(dir / "fast/result.json")["start"]["J"].get<double>();
  const double j_cvode = ReadJson(dir / "cvode/result.json")["start"]["J"].get<double>();
  EXPECT_NEAR(j_fast, j_cvode, 1e-6);

  const RunResult loose = run("loose", {"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--sim.rtol=9e-3",
                                        "--sim.atol=9e-3", "--optimize.crosscheck=2"});
  EXPECT_EQ(loose.code, 1) << loose.err;
  EXPECT_NE(loose.err.find("the cross-check with CVODE differs beyond the accuracy contract"), std::string::npos)
      << loose.err;
  const json failed = ReadJson(dir / "loose/result.json")["crosscheck"];
  EXPECT_FALSE(failed["passed"].get<bool>());
  EXPECT_GT(failed["max_metric_difference"]["rmse_rad"].get<double>(), 1e-6);
  EXPECT_EQ(failed["samples"].size(), 2u);
  fs::remove_all(dir);
}

// Margins as constraints: the PID's nominal optimum has a phase margin of
// about 64 deg and an upper gain margin of 42 dB, its start 86.5 deg and
// 29.1 dB; asked for 75 deg and 40 dB, the best gains meet both, as
// `tra linearize` of the written best_<scenario>.ini (the study file path,
// not the optimiser's) finds them, and result.json reports the margins of
// start and best in every scenario.
TEST(OptimizeCommand, MarginConstraintsHoldOnTheBestGainsAsTraLinearizeFindsThem) {
  const fs::path dir = TempDir("margins");
  const RunResult r = Tra({"optimize", "--optimize.controller=pid", "--optimize.algorithm=LN_COBYLA",
                           "--optimize.min_phase_margin_deg=75", "--optimize.min_gain_margin_db=40", "--sim.t_end=3",
                           "--optimize.seeds=1", "--optimize.max_evals=60", "--optimize.validate=false", "--no-figures",
                           "--out", (dir / "run").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json result = ReadJson(dir / "run/result.json");
  EXPECT_TRUE(result["best"]["feasible"].get<bool>());
  ASSERT_EQ(result["margins"]["best"].size(), 2u);
  ASSERT_EQ(result["margins"]["start"].size(), 2u);
  EXPECT_LT(result["margins"]["start"][0]["gain_margin_db"].get<double>(), 40) << "the start breaks the constraint";
  for (const char* scenario : {"case1", "case2"}) {
    const RunResult lin = Tra({"linearize", (dir / ("run/best_" + std::string(scenario) + ".ini")).string(), "--out",
                               (dir / ("lin_" + std::string(scenario))).string()});
    ASSERT_EQ(lin.code, 0) << lin.err;
    const json m = ReadJson(dir / ("lin_" + std::string(scenario)) / "linear.json")["margins"];
    EXPECT_GE(m["phase_margin_deg"].get<double>(), 75 * (1 - 1e-5)) << scenario;
    EXPECT_GE(m["upper_gain_margin_db"].get<double>(), 40 * (1 - 1e-5)) << scenario;
    for (const auto& b : result["margins"]["best"])
      if (b["scenario"] == scenario) {
        EXPECT_NEAR(b["phase_margin_deg"].get<double>(), m["phase_margin_deg"].get<double>(), 1e-9) << scenario;
        EXPECT_NEAR(b["gain_margin_db"].get<double>(), m["upper_gain_margin_db"].get<double>(), 1e-9) << scenario;
        // The lower gain margin and the stable effectiveness range, as tra linearize finds them.
        EXPECT_EQ(b["lower_gain_margin_db"].is_null(), m["lower_gain_margin_db"].is_null()) << scenario;
        if (!m["lower_gain_margin_db"].is_null()) {
          EXPECT_NEAR(b["lower_gain_margin_db"].get<double>(), m["lower_gain_margin_db"].get<double>(), 1e-9);
        }
        const json eta = ReadJson(dir / ("lin_" + std::string(scenario)) / "linear.json")["stable_effectiveness"];
        ASSERT_TRUE(eta.is_object()) << scenario;
        EXPECT_NEAR(b["stable_effectiveness"]["lower"].get<double>(), eta["lower"].get<double>(), 1e-12) << scenario;
        EXPECT_EQ(b["conditionally_stable"].get<bool>(), eta["lower"].get<double>() > 0) << scenario;
      }
  }
  EXPECT_NE(r.out.find("margins case1: GM 29.1 dB, lower GM none, PM 86.5 deg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stable for effectiveness in (0, 28.6) (start)"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(OptimizeCommand, HelpListsTheOptionsAndTheirDefaults) {
  const RunResult r = Tra({"optimize", "--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* s : {"optimize.algorithm", "default: LN_BOBYQA", "optimize.lower.k1", "optimize.upper.Gamma",
                        "optimize.max_saturated_fraction", "--evaluate", "sim.t_end", "--resume",
                        "--discard-checkpoint"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  const RunResult pareto = Tra({"pareto", "--help"});
  EXPECT_EQ(pareto.code, 0);
  for (const char* s : {"--resume", "--discard-checkpoint"}) EXPECT_NE(pareto.out.find(s), std::string::npos) << s;
  std::string flowing;  // the help as one line: its wrapping is the terminal's
  for (char c : pareto.out)
    if (!(std::isspace(static_cast<unsigned char>(c)) && !flowing.empty() && flowing.back() == ' '))
      flowing += std::isspace(static_cast<unsigned char>(c)) ? ' ' : c;
  EXPECT_NE(flowing.find("pareto.points counts points 1 to N; each front lists N + 1 points"), std::string::npos)
      << pareto.out;
  const RunResult top = Tra({"--help"});
  EXPECT_NE(top.out.find("optimize"), std::string::npos);
  EXPECT_NE(top.out.find("pareto"), std::string::npos);
}

TEST(ParetoCommand, ASmallSweepOfBothControllers) {
  const fs::path dir = TempDir("pareto");
  const RunResult r = Tra({"pareto", "--sim.t_end=0.3", "--optimize.seeds=1", "--pareto.points=3", "--pareto.max_evals=8", "--pareto.anchor_max_evals=8",
                           "--optimize.params=kP,kD,k1,k2", "--no-figures", "--out", (dir / "p").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = Read(dir / "p/front.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * (1 + 1 + 3)) << "header, per controller the study's gains, the raw least RMSE and 3 points: " << csv;
  EXPECT_EQ(csv.rfind("controller,point,kind,epsilon,feasible,dominated,dominated_by,rmse_rad,", 0), 0u) << csv;
  const json p = ReadJson(dir / "p/pareto.json");
  // What --pareto.points counts is said where the points are: 3 from the knee, point 0 besides.
  EXPECT_NE(p["points_note"].get<std::string>().find("pareto.points = 3 counts the sweep from the knee (point 1) to "
                                                     "the least mean effort (point 3), both included; point 0, the raw "
                                                     "least mean RMSE the knee is found from, is reported besides, so "
                                                     "each front lists 4 points"),
            std::string::npos)
      << p["points_note"];
  for (const auto& front : p["fronts"])
    for (const auto& pt : front["points"])
      EXPECT_EQ(pt["dominated_by"].is_null(), !pt["dominated"].get<bool>()) << pt.dump();
  ASSERT_EQ(p["fronts"].size(), 2u);
  EXPECT_EQ(p["fronts"][0]["controller"], "pid");
  EXPECT_EQ(p["fronts"][0]["gains"].size(), 2u);
  EXPECT_EQ(p["fronts"][1]["points"].size(), 4u);
  // Every point says whether its search converged; 8 evaluations are too few.
  bool all = true;
  for (const auto& front : p["fronts"])
    for (const auto& pt : front["points"]) {
      EXPECT_EQ(pt["convergence"]["stop_reason"], pt["result"]);
      EXPECT_EQ(pt["converged"].get<bool>(), !pt["convergence"]["still_falling"].get<bool>());
      all = all && pt["converged"].get<bool>();
    }
  EXPECT_EQ(p["converged"].get<bool>(), all);
  EXPECT_FALSE(all) << "8 evaluations per point";
  EXPECT_NE(r.out.find("NOT converged"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("tra pareto: warning: "), std::string::npos) << r.err;
  // One seed: the per-seed range is the point itself.
  for (const auto& front : p["fronts"])
    for (const auto& pt : front["points"]) {
      EXPECT_DOUBLE_EQ(pt["rmse_deg_seed_range"][0].get<double>(), pt["rmse_deg"].get<double>());
      EXPECT_DOUBLE_EQ(pt["rmse_deg_seed_range"][1].get<double>(), pt["rmse_deg"].get<double>());
    }
  // dopri5 by default, every front point checked against CVODE on the training samples.
  for (const auto& front : p["fronts"]) {
    ASSERT_TRUE(front["crosscheck"].is_object()) << front.dump();
    EXPECT_EQ(front["crosscheck"]["method"], "dopri5");
    EXPECT_TRUE(front["crosscheck"]["passed"].get<bool>());
    EXPECT_GE(front["crosscheck"]["points"].get<long>(), 1);
  }
  EXPECT_NE(r.out.find("cross-check of the pid front's points (sim.method=dopri5) with CVODE Adams"), std::string::npos)
      << r.out;
  const std::string readme = Read(dir / "p/README.md");
  EXPECT_NE(readme.find("## The paper's claim: at equal effort, which controller tracks better?"), std::string::npos);
  EXPECT_NE(readme.find("Generated by `tra pareto --sim.t_end=0.3"), std::string::npos);

  // front.csv and pareto.json are one set: when front.csv cannot be put in
  // place (a folder in its way), no pareto.json is left beside another sweep's
  // files, and no temporary stays behind.
  fs::remove(dir / "p/front.csv");
  fs::create_directories(dir / "p/front.csv/blocker");
  const RunResult blocked = Tra({"pareto", "--sim.t_end=0.3", "--optimize.seeds=1", "--pareto.points=2",
                                 "--pareto.max_evals=4", "--pareto.anchor_max_evals=4", "--optimize.params=kP,kD,k1,k2",
                                 "--no-figures", "--out", (dir / "p").string()});
  EXPECT_EQ(blocked.code, 1) << blocked.err;
  EXPECT_FALSE(fs::exists(dir / "p/pareto.json")) << "pareto.json of another sweep's set";
  for (const auto& entry : fs::directory_iterator(dir / "p"))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();

  const RunResult bad = Tra({"pareto", "--pareto.points=1", "--out", (dir / "q").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("pareto.points must be >= 2"), std::string::npos) << bad.err;
  const RunResult bad_trade = Tra({"pareto", "--pareto.trade=overshoot", "--out", (dir / "q").string()});
  EXPECT_EQ(bad_trade.code, 2);
  EXPECT_NE(bad_trade.err.find("pareto.trade must be one of effort|tv_u, is 'overshoot'"), std::string::npos)
      << bad_trade.err;
  const RunResult bad_alg = Tra({"pareto", "--pareto.algorithm=LN_BOBYQA", "--out", (dir / "q").string()});
  EXPECT_EQ(bad_alg.code, 2);
  EXPECT_NE(bad_alg.err.find("pareto.algorithm: LN_BOBYQA cannot take the constraints"), std::string::npos)
      << bad_alg.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tra
