// Reading a Monte Carlo study: [uncertain] and [mc] with their errors
// (file and line, or the option), the resolved study.ini round trip, and
// the parameters of run i.
#include "montecarlo/study.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "base/errors.hpp"
#include "cli/command_line.hpp"
#include "io/study.hpp"
#include "model/options.hpp"
#include "montecarlo/run.hpp"
#include "model/unset.hpp"
#include "sim/result.hpp"
#include "montecarlo/random.hpp"

namespace tra::montecarlo {
namespace {

namespace po = boost::program_options;

std::string WriteStudy(const std::string& name, const std::string& text) {
  const std::string dir = ::testing::TempDir() + "/tra_mc_study_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The study of `tra montecarlo ARGS`: the command line parsed, the study file read, the study made.
Study Parse(std::vector<std::string> args) {
  po::options_description command;
  command.add_options()("out", po::value<std::string>());
  StudyInput input;
  cli::Invocation inv = cli::ParseArgs(args, command, input.groups());
  inv.Load(input.groups());
  return MakeStudy(inv, input);
}

std::string ErrorOf(std::vector<std::string> args) {
  try {
    Parse(args);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "no error";
}

const char* kStudy =
    "[sim]\n"
    "t_end = 0.5\n"
    "\n"
    "[mc]\n"
    "runs = 40\n"
    "seed = 9\n"
    "sampling = lhs\n"
    "fail_if = rmse_deg > 1.5, max_abs_phi_deg >= 30\n"
    "\n"
    "[uncertain]\n"
    "# Why: the set as a whole.\n"
    "\n"
    "# The payload is weighed to 0.1 kg.\n"
    "mass.m = uniform(2.9, 3.1)\n"
    "mass.l_init = normal(-0.1, 0.02)   # placed by hand\n"
    "mass.friction = choice(coulomb, paper)\n"
    "actuator.u_max = choice(25, 30)\n";

TEST(McStudyTest, ReadsUncertainAndMc) {
  const std::string path = WriteStudy("a.ini", kStudy);
  const Study s = Parse({path});
  EXPECT_EQ(s.base.sim.t_end, 0.5);
  EXPECT_EQ(s.mc.runs, 40u);
  EXPECT_EQ(s.mc.seed, 9u);
  EXPECT_EQ(s.mc.sampling, Sampling::kLhs);
  ASSERT_EQ(s.mc.fail_if.size(), 2u);
  EXPECT_EQ(s.mc.fail_if[1].text, "max_abs_phi_deg >= 30");
  EXPECT_TRUE(s.mc.fail_if[1].Violated(30));
  EXPECT_FALSE(s.mc.fail_if[1].Violated(29.9));
  EXPECT_TRUE(s.mc.fail_if[0].Violated(kUnset));  // a missing value fails
  ASSERT_EQ(s.inputs.size(), 4u);
  EXPECT_EQ(s.inputs[0].option, "mass.m");
  EXPECT_EQ(s.inputs[0].source, path + ":14");
  EXPECT_EQ(s.inputs[0].note, "The payload is weighed to 0.1 kg.");
  EXPECT_EQ(s.inputs[1].note, "placed by hand");
  EXPECT_EQ(s.uncertain_note, "Why: the set as a whole.");
  EXPECT_FALSE(s.inputs[2].numeric_choice);
  EXPECT_TRUE(s.inputs[3].numeric_choice);
  EXPECT_EQ(s.inputs[2].NumericValue("paper"), 1.0);
  EXPECT_EQ(s.inputs[3].NumericValue("25"), 25.0);
  EXPECT_EQ(s.mc.origin, path);
}

TEST(McStudyTest, CommandLineOverridesTheFile) {
  const std::string path = WriteStudy("b.ini", kStudy);
  const Study s = Parse({path, "--mc.runs=7", "--uncertain.mass.m=normal(3, 0.05)", "--uncertain.mass.friction=none",
                         "--uncertain.plant.l", "uniform(0.45, 0.55)", "--mass.mu_k=0.07"});
  EXPECT_EQ(s.mc.runs, 7u);
  EXPECT_EQ(s.base.mass.mu_k, 0.07);
  ASSERT_EQ(s.inputs.size(), 4u);
  EXPECT_EQ(s.inputs[0].distribution.ToString(), "normal(3, 0.05)");
  EXPECT_EQ(s.inputs[0].source, "--uncertain.mass.m");
  EXPECT_EQ(s.inputs[2].option, "actuator.u_max");
  EXPECT_EQ(s.inputs[3].option, "plant.l");
}

// ReadStudy (the study file alone, without a command line) gives the study
// `tra montecarlo FILE` reads, and the same errors.
TEST(McStudyTest, ReadStudyIsTheStudyFileAlone) {
  const std::string path = WriteStudy("r.ini", kStudy);
  const Study read = ReadStudy(path);
  EXPECT_EQ(read.mc.runs, 40u);
  ASSERT_EQ(read.inputs.size(), 4u);
  EXPECT_EQ(read.inputs[0].source, path + ":14");
  EXPECT_EQ(read.mc.origin, path);
  EXPECT_EQ(StudyIni(read), StudyIni(Parse({path})));
  const std::string bad = WriteStudy("r_bad.ini", "[mc]\nruns = 0\n");
  try {
    ReadStudy(bad);
    ADD_FAILURE() << "runs = 0 was accepted";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), bad + ":2: mc.runs must be >= 1, is 0");
    EXPECT_EQ(std::string(e.what()), ErrorOf({bad}));
  }
}

TEST(McStudyTest, ErrorsNameTheFileAndLine) {
  auto with = [](const std::string& name, const std::string& uncertain) {
    return WriteStudy(name, "[mc]\nruns = 5\n\n[uncertain]\n" + uncertain + "\n");
  };
  std::string p = with("e1.ini", "mass.m = uniform(3, 2)");
  EXPECT_EQ(ErrorOf({p}), p + ":5: uncertain.mass.m: uniform(a, b) needs a < b, has 'uniform(3, 2)'");
  p = with("e2.ini", "mass.mass = uniform(2, 3)");
  EXPECT_EQ(ErrorOf({p}), p + ":5: uncertain.mass.mass: unknown option 'mass.mass' (any option of tra simulate --help)");
  p = with("e3.ini", "mass.friction = uniform(2, 3)");
  EXPECT_EQ(ErrorOf({p}), p + ":5: uncertain.mass.friction: uniform(2, 3) needs a real-valued option; use choice(...) "
                              "for mass.friction");
  p = with("e4.ini", "mass.friction = choice(coulomb, viscous)");
  EXPECT_EQ(ErrorOf({p}), p + ":5: uncertain.mass.friction: choice value 'viscous' is refused: mass.friction must be "
                              "one of coulomb|paper, is 'viscous'");
  p = with("e5.ini", "controller.type = choice(pid, aismc)");
  EXPECT_EQ(ErrorOf({p}), p + ":5: uncertain.controller.type: the controllers are chosen by mc.controllers, not sampled");
  p = with("e6.ini", "sensor.seed = choice(1, 2)");
  EXPECT_EQ(ErrorOf({p}),
            p + ":5: uncertain.sensor.seed: the noise seed of run i is derived from (mc.seed, i); it cannot be sampled");
  p = WriteStudy("e7.ini", "[mc]\nruns = many\n");
  EXPECT_EQ(ErrorOf({p}), p + ":2: mc.runs must be a non-negative integer, is 'many'");
  p = WriteStudy("e7b.ini", "[mc]\n\nruns = 0\n");
  EXPECT_EQ(ErrorOf({p}), p + ":3: mc.runs must be >= 1, is 0");
  p = WriteStudy("e8.ini", "[mc]\nfail_if = rmse > 1\n");
  const std::string prefix = p + ":2: mc.fail_if clause 'rmse > 1': unknown metric 'rmse' (one of rmse_deg, ";
  EXPECT_EQ(ErrorOf({p}).substr(0, prefix.size()), prefix);
  p = WriteStudy("e9.ini", "[mc]\nsampling = halton\n");
  EXPECT_EQ(ErrorOf({p}), p + ":2: mc.sampling must be one of random|lhs|sobol, is 'halton'");
  p = WriteStudy("e10.ini", "[mc]\ncontrollers = pid, lqr\n");
  EXPECT_EQ(ErrorOf({p}), p + ":2: mc.controllers must list pid and/or aismc separated by commas, has 'lqr'");
}

TEST(McStudyTest, CommandLineErrorsNameTheOption) {
  EXPECT_EQ(ErrorOf({"--mc.runs=0"}), "mc.runs must be >= 1, is 0");
  EXPECT_EQ(ErrorOf({"--mc.fail_if=rmse_deg >> 2"}),
            "--mc.fail_if clause 'rmse_deg >> 2': the threshold must be a number, is '> 2'");
  EXPECT_EQ(ErrorOf({"--uncertain.mass.m=normal(3)"}),
            "--uncertain.mass.m: normal(mu, sigma) takes 2 numbers, found 1 in 'normal(3)'");
  EXPECT_EQ(ErrorOf({"--uncertain.mass.m"}), "the required argument for option '--uncertain.mass.m' is missing");
  EXPECT_EQ(ErrorOf({"--uncertain.mass.q=u(1,2)"}),
            "--uncertain.mass.q: unknown option 'mass.q' (any option of tra simulate --help)");
  EXPECT_EQ(ErrorOf({"--mc.controllers=pid,pid"}), "--mc.controllers lists pid twice");
  EXPECT_EQ(ErrorOf({"--reference.type=cosine", "--mc.fail_if=overshoot_pct > 10"}),
            "mc.fail_if clause 'overshoot_pct > 10': overshoot_pct is defined for a constant reference only "
            "(reference.type is cosine)");
}

TEST(McStudyTest, WarnsWhenARangeReachesInvalidParameters) {
  const Study s = Parse({"--uncertain.mass.J_m=normal(1.25, 0.5)"});
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("mass.J_m must be > 0"), std::string::npos) << s.warnings[0];
  EXPECT_TRUE(Parse({"--uncertain.mass.J_m=uniform(1, 1.5)"}).warnings.empty());
}

// Every input is drawn: a rule between two options is judged on the values
// both can take, not against the study's fixed value of the other one.
TEST(McStudyTest, RangeWarningsJudgeTheInputsTogether) {
  // The study's mu_s (0.08, the default) is below mu_k's range, but mu_s is
  // drawn too, always at or above mu_k: no run is invalid.
  EXPECT_TRUE(Parse({"--uncertain.mass.mu_k=uniform(0.04, 0.1)", "--uncertain.mass.mu_s=uniform(0.1, 0.3)"})
                  .warnings.empty());
  // Each range alone is valid at the other's median (0.07 vs 0.19), but the
  // corner mu_k = 0.1, mu_s = 0.08 is not.
  const Study corner =
      Parse({"--uncertain.mass.mu_k=uniform(0.04, 0.1)", "--uncertain.mass.mu_s=uniform(0.08, 0.3)"});
  ASSERT_EQ(corner.warnings.size(), 1u);
  EXPECT_NE(corner.warnings[0].find("uncertain.mass.mu_k = uniform(0.04, 0.1) together with uncertain.mass.mu_s"),
            std::string::npos)
      << corner.warnings[0];
  EXPECT_NE(corner.warnings[0].find("mass.mu_s must be >= mass.mu_k"), std::string::npos) << corner.warnings[0];
  // mu_k alone above the study's fixed mu_s is a real fault.
  const Study alone = Parse({"--uncertain.mass.mu_k=uniform(0.04, 0.1)"});
  ASSERT_EQ(alone.warnings.size(), 1u);
  EXPECT_NE(alone.warnings[0].find("uncertain.mass.mu_k = uniform(0.04, 0.1) reaches invalid parameters"),
            std::string::npos)
      << alone.warnings[0];
}

TEST(McStudyTest, ResolvedStudyReadsBackToTheSameStudy) {
  const std::string path = WriteStudy("c.ini", kStudy);
  // Every [mc] key away from its default, so that a key StudyIni leaves out
  // reads back as the default and differs.
  const Study s = Parse({path, "--mc.title=A title", "--plant.l=0.55", "--mc.controllers=aismc,pid",
                         "--mc.envelope_points=51", "--mc.worst=2", "--mc.threads=3"});
  const std::string ini = StudyIni(s);
  const std::string again_path = WriteStudy("c_resolved.ini", ini);
  const Study again = Parse({again_path});
  // The model options, against the values given.
  EXPECT_EQ(again.base.sim.t_end, 0.5);
  EXPECT_EQ(again.base.plant.l, 0.55);
  EXPECT_EQ(ToIni(again.base), ToIni(s.base));
  // [mc], against the values given.
  EXPECT_EQ(again.mc.runs, 40u);
  EXPECT_EQ(again.mc.seed, 9u);
  EXPECT_EQ(again.mc.sampling, Sampling::kLhs);
  EXPECT_EQ(again.mc.title, "A title");
  EXPECT_EQ(again.mc.controllers, (std::vector<ControllerType>{ControllerType::kAismc, ControllerType::kPid}));
  EXPECT_EQ(again.mc.envelope_points, 51);
  EXPECT_EQ(again.mc.worst, 2);
  EXPECT_EQ(again.mc.threads, 0) << "mc.threads is not part of the study";
  EXPECT_EQ(again.mc.origin, path) << "the origin survives the round trip";
  ASSERT_EQ(again.mc.fail_if.size(), 2u);
  EXPECT_EQ(again.mc.fail_if[0].metric, kRmseDeg);
  EXPECT_EQ(again.mc.fail_if[0].op, ">");
  EXPECT_EQ(again.mc.fail_if[0].threshold, 1.5);
  EXPECT_EQ(again.mc.fail_if[1].metric, kMaxAbsPhiDeg);
  EXPECT_EQ(again.mc.fail_if[1].op, ">=");
  EXPECT_EQ(again.mc.fail_if[1].threshold, 30.0);
  // [uncertain], against the file: options, laws, notes, in order.
  EXPECT_EQ(again.uncertain_note, "Why: the set as a whole.");
  ASSERT_EQ(again.inputs.size(), 4u);
  const char* options[] = {"mass.m", "mass.l_init", "mass.friction", "actuator.u_max"};
  const char* laws[] = {"uniform(2.9, 3.1)", "normal(-0.1, 0.02)", "choice(coulomb, paper)", "choice(25, 30)"};
  const char* notes[] = {"The payload is weighed to 0.1 kg.", "placed by hand", "", ""};
  for (size_t j = 0; j < 4; ++j) {
    EXPECT_EQ(again.inputs[j].option, options[j]) << j;
    EXPECT_EQ(again.inputs[j].distribution.ToString(), laws[j]) << j;
    EXPECT_EQ(again.inputs[j].note, notes[j]) << j;
    EXPECT_EQ(again.inputs[j].numeric_choice, j == 3) << j;
    EXPECT_EQ(again.inputs[j].source.rfind(again_path + ":", 0), 0u) << again.inputs[j].source;
  }
  EXPECT_EQ(again.inputs[0].distribution.parameters(), (std::vector<double>{2.9, 3.1}));
  EXPECT_EQ(again.inputs[1].distribution.parameters(), (std::vector<double>{-0.1, 0.02}));
  // And the resolved file of the resolved study is the same file.
  EXPECT_EQ(StudyIni(again), ini);
}

TEST(McStudyTest, SampleParamsAreAFunctionOfSeedAndRun) {
  const Study s = Parse({WriteStudy("d.ini", kStudy)});
  const Sampler sampler(s.mc.sampling, s.mc.seed, s.mc.runs, s.inputs.size());
  // Run 17 after other runs and from a sampler of its own: the same texts.
  std::vector<std::string> texts, other, alone;
  SampleParams(s, sampler, 3, other);
  const Params p = SampleParams(s, sampler, 17, texts);
  SampleParams(s, Sampler(Sampling::kLhs, 9, 40, 4), 17, alone);
  EXPECT_EQ(alone, texts);
  EXPECT_NE(other, texts);
  // The values are the laws' quantiles at run 17's point of the cube:
  // uniform(2.9, 3.1) at u is 2.9 + 0.2 u; normal(-0.1, 0.02) at u is the z
  // with Phi((z + 0.1) / 0.02) = u; a choice of two takes value floor(2 u).
  const std::vector<double> u = sampler.Point(17);
  EXPECT_NEAR(p.mass.m, 2.9 + 0.2 * u[0], 4e-15);  // a few ulp of 3
  EXPECT_NEAR(0.5 * std::erfc(-(p.mass.l_init + 0.1) / 0.02 / std::sqrt(2.0)), u[1], 1e-12);
  EXPECT_EQ(texts[2], u[2] < 0.5 ? "coulomb" : "paper");
  EXPECT_EQ(p.mass.friction, u[2] < 0.5 ? Friction::kCoulomb : Friction::kPaper);
  EXPECT_EQ(p.actuator.u_max, u[3] < 0.5 ? 25.0 : 30.0);
  EXPECT_EQ(FormatDouble(p.mass.m), texts[0]);
  EXPECT_EQ(FormatDouble(p.mass.l_init), texts[1]);
  // What is not uncertain stays as the base has it; the noise seed is run 17's.
  EXPECT_EQ(p.sim.t_end, 0.5);
  EXPECT_EQ(p.mass.mu_k, s.base.mass.mu_k);
  EXPECT_EQ(p.sensor.seed, RunNoiseSeed(9, 17));
  EXPECT_NE(p.sensor.seed, s.base.sensor.seed);
  // Another seed: other values for the same run.
  Study reseeded = s;
  reseeded.mc.seed = 10;
  std::vector<std::string> reseeded_texts;
  const Params q = SampleParams(reseeded, Sampler(Sampling::kLhs, 10, 40, 4), 17, reseeded_texts);
  EXPECT_NE(q.mass.m, p.mass.m);
  EXPECT_EQ(q.sensor.seed, RunNoiseSeed(10, 17));
  EXPECT_EQ(WithController(p, ControllerType::kPid).controller.type, ControllerType::kPid);
  EXPECT_EQ(WithController(p, ControllerType::kAismc).controller.type, ControllerType::kAismc);
}

// mc.lost_control_deg, the former peak-error criterion, is refused from a
// study file (with its line) and from the command line, naming its replacements.
TEST(McStudyTest, TheRetiredLossOfControlOptionIsRefused) {
  const std::string p = WriteStudy("retired.ini", "[mc]\nruns = 5\nlost_control_deg = 25\n");
  const std::string from_file = ErrorOf({p});
  EXPECT_EQ(from_file.rfind(p + ":3: mc.lost_control_deg is no longer an option", 0), 0u) << from_file;
  for (const std::string& message : {from_file, ErrorOf({"--mc.lost_control_deg=25"})}) {
    EXPECT_NE(message.find("mc.loss_band_deg"), std::string::npos) << message;
    EXPECT_NE(message.find("mc.loss_window"), std::string::npos) << message;
  }
  EXPECT_EQ(ErrorOf({"--mc.loss_band_deg=0"}), "mc.loss_band_deg must be > 0, is 0");
  EXPECT_EQ(Parse({"--mc.loss_window=1.5", "--mc.loss_band_deg=7"}).mc.loss_band_deg, 7.0);
}

// StudyHash tells the folders of one study from those of another: how the
// inputs are sampled and summarised does not change it (a study and its Sobol
// study have the same hash); what is studied does.
TEST(McStudyTest, StudyHashIsOfWhatIsStudied) {
  const std::string path = WriteStudy("h.ini", kStudy);
  const std::string hash = StudyHash(Parse({path}));
  ASSERT_EQ(hash.size(), 16u);
  EXPECT_EQ(hash.find_first_not_of("0123456789abcdef"), std::string::npos) << hash;
  EXPECT_EQ(StudyHash(ReadStudy(path)), hash);
  // 4 inputs: a Saltelli design of N = 10 base rows is 10 (4 + 2) runs.
  for (const std::vector<std::string>& same :
       {std::vector<std::string>{"--mc.sensitivity=sobol", "--mc.runs=60"}, {"--mc.seed=3"}, {"--mc.sampling=random"},
        {"--mc.title=Another title"}, {"--mc.threads=2"}, {"--mc.bootstrap=200"}, {"--mc.worst=1"}}) {
    std::vector<std::string> args = {path};
    args.insert(args.end(), same.begin(), same.end());
    EXPECT_EQ(StudyHash(Parse(args)), hash) << same[0];
  }
  for (const std::string other :
       {"--plant.l=0.55", "--sim.t_end=0.6", "--mc.controllers=pid", "--mc.fail_if=rmse_deg > 1.5",
        "--mc.loss_band_deg=6", "--mc.loss_window=1", "--uncertain.mass.m=uniform(2.9, 3.2)",
        "--uncertain.mass.m=none", "--uncertain.plant.l=uniform(0.45, 0.55)"})
    EXPECT_NE(StudyHash(Parse({path, other})), hash) << other;
}

// In the Saltelli design the sensor noise is common within a base row: the
// A, B and A_B^i runs of base row n share the noise seed of (mc.seed, n), and
// rows differ; a plain study gives every run its own.
TEST(McStudyTest, SaltelliRunsOfOneBaseRowShareTheirNoise) {
  const std::string path = WriteStudy("noise.ini", kStudy);
  const Study sobol = Parse({path, "--mc.sensitivity=sobol", "--mc.runs=60"});  // 4 inputs: 6 runs per row
  const Sampler sampler = StudySampler(sobol);
  std::vector<std::string> texts;
  for (std::uint64_t n = 0; n < 10; ++n)
    for (std::uint64_t s = 0; s < 6; ++s) {
      const std::uint64_t run = n * 6 + s;
      EXPECT_EQ(SampleParams(sobol, sampler, run, texts).sensor.seed, RunNoiseSeed(9, n)) << run;
      EXPECT_EQ(StudyNoiseSeed(sobol, run), RunNoiseSeed(9, n)) << run;
    }
  EXPECT_NE(RunNoiseSeed(9, 0), RunNoiseSeed(9, 1));
  const Study plain = Parse({path});
  for (std::uint64_t run : {0, 1, 6, 7}) EXPECT_EQ(StudyNoiseSeed(plain, run), RunNoiseSeed(9, run)) << run;
}

}  // namespace
}  // namespace tra::montecarlo

namespace tra::montecarlo {
namespace {

// [requirements] belong to what is studied: they change the hash (a study
// without them keeps its hash) and come back from DIR/study.ini.
TEST(McStudyTest, RequirementsAreInTheHashAndTheStudyIni) {
  const std::string plain = WriteStudy("noreq.ini", kStudy);
  const std::string with = WriteStudy("req.ini", std::string(kStudy) +
                                                     "\n[requirements]\n# small after the transient\n"
                                                     "track = always[0.2,]abs(e_deg)<0.5\n");
  const Study a = Parse({plain}), b = Parse({with});
  EXPECT_TRUE(a.requirements.empty());
  ASSERT_EQ(b.requirements.size(), 2u);  // and the loss-of-control rule, last
  EXPECT_EQ(b.requirements[0].text, "always[0.2,] abs(e_deg) < 0.5");
  EXPECT_EQ(b.requirements[1].name(), "kept_control");
  EXPECT_EQ(b.requirements[1].text, LossOfControlRequirement(b).text);
  EXPECT_EQ(StudyIni(b).find("kept_control"), std::string::npos);  // added again when it is read
  EXPECT_EQ(StudyIni(a).find("[requirements]"), std::string::npos);
  EXPECT_NE(StudyHash(a), StudyHash(b));
  EXPECT_NE(StudyHash(Parse({with, "--requirements.track=always[0.2,] abs(e_deg) < 0.6"})), StudyHash(b));
  EXPECT_EQ(StudyHash(Parse({plain, "--requirements.track=always[0.2,] abs(e_deg) < 0.5"})), StudyHash(b));
  const std::string ini = StudyIni(b);
  EXPECT_NE(ini.find("[requirements]\n# small after the transient\ntrack = always[0.2,] abs(e_deg) < 0.5\n"),
            std::string::npos)
      << ini;
  const Study again = ReadStudy(WriteStudy("req_again.ini", ini));
  EXPECT_EQ(StudyIni(again), ini);
  EXPECT_EQ(StudyHash(again), StudyHash(b));
  EXPECT_EQ(ErrorOf({with, "--requirements.track=phi <"}), "--requirements.track: at 6: expected a number");
}

}  // namespace
}  // namespace tra::montecarlo
