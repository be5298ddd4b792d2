// Reading a study (src/io/study.cpp): defaults, then the INI file, then the
// command line; every bad input is a UsageError naming the option, or the
// file and line; and the rules between fields (Params::Validate) with their
// exact messages.
#include "io/study.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/options.hpp"
#include "model/params.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

class StudyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (int attempt = 0;; ++attempt) {
      dir_ = fs::temp_directory_path() / ("tra-study-test-" + name + "-" + std::to_string(rd()) + std::to_string(rd()));
      if (fs::create_directory(dir_)) break;
      ASSERT_LT(attempt, 100) << "cannot create a temporary folder";
    }
    command_.add_options()("help,h", "help")("out,o", po::value<std::string>(), "output folder");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Writes `text` to DIR/name and returns the path.
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary);
    out << text;
    return path.string();
  }

  StudyArgs Parse(const std::vector<std::string>& args) { return ParseStudyArgs(args, command_); }

  // The message of the UsageError ParseStudyArgs throws, or a failure.
  std::string UsageMessage(const std::vector<std::string>& args) {
    try {
      Parse(args);
    } catch (const UsageError& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a UsageError: " << e.what();
      return "";
    }
    ADD_FAILURE() << "the arguments were accepted";
    return "";
  }

  fs::path dir_;
  po::options_description command_;
};

std::string Values(const Params& p) {
  std::string s;
  for (const auto& o : SimulateOptions()) s += o.name + "=" + o.get(p) + "\n";
  return s;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST_F(StudyTest, ANoiseFileInAStudyIsFoundBesideTheStudy) {
  fs::create_directory(dir_ / "sub");
  const std::string study = Write("sub/s.ini", "[sensor]\nnoise_file = noise.csv\n");
  EXPECT_EQ(Parse({study}).params.sensor.noise_file, (dir_ / "sub" / "noise.csv").string());
  // On the command line a relative path is relative to the current folder.
  EXPECT_EQ(Parse({study, "--sensor.noise_file=n.csv"}).params.sensor.noise_file, "n.csv");
  const std::string absolute = Write("abs.ini", "[sensor]\nnoise_file = /tmp/x.csv\n");
  EXPECT_EQ(Parse({absolute}).params.sensor.noise_file, "/tmp/x.csv");
}

TEST_F(StudyTest, TheStudyFileIsPositionalOnly) {
  const std::string study = Write("s.ini", "[sim]\nt_end = 2\n");
  const std::string m = UsageMessage({"--study", study});
  EXPECT_TRUE(Contains(m, "--study")) << m;
}

TEST_F(StudyTest, NoArgumentsGiveTheDefaults) {
  const StudyArgs a = Parse({});
  EXPECT_EQ(Values(a.params), Values(Params{}));
  EXPECT_TRUE(a.study_file.empty());
  EXPECT_EQ(a.command.count("out"), 0u);
  EXPECT_TRUE(a.passthrough.empty());
}

TEST_F(StudyTest, FileOverridesDefaultsAndCommandLineOverridesFile) {
  const std::string file = Write("study.ini",
                                 "# a study\n"
                                 "[controller]\n"
                                 "type = pid\n"
                                 "Gamma = 0.7   # trailing comment\n"
                                 "kP = 111\n"
                                 "\n"
                                 "[sim]\n"
                                 "t_end = 5\n"
                                 "phi0_deg = -12\n"
                                 "[reference]\n"
                                 "type = cosine\n");
  const StudyArgs a = Parse({file, "--sim.t_end=2", "--controller.kP", "300", "--reference.omega=2", "--out", "D"});
  EXPECT_EQ(a.study_file, file);
  // the file over the defaults
  EXPECT_EQ(a.params.controller.type, ControllerType::kPid);
  EXPECT_EQ(a.params.controller.Gamma, 0.7);
  EXPECT_EQ(a.params.sim.phi0_deg, -12.0);
  EXPECT_EQ(a.params.reference.type, ReferenceType::kCosine);
  // the command line over the file, in both forms
  EXPECT_EQ(a.params.sim.t_end, 2.0);
  EXPECT_EQ(a.params.controller.kP, 300.0);
  // the command line over the defaults
  EXPECT_EQ(a.params.reference.omega, 2.0);
  // the rest untouched
  EXPECT_EQ(a.params.plant.l, 0.5);
  EXPECT_EQ(a.params.controller.k1, 15.0);
  ASSERT_EQ(a.command.count("out"), 1u);
  EXPECT_EQ(a.command["out"].as<std::string>(), "D");
}

TEST_F(StudyTest, CommandLineFormsAndPositionAreEquivalent) {
  const std::string file = Write("s.ini", "[mass]\nm = 2\n");
  const StudyArgs a = Parse({"--mass.m", "4", file});         // option before the file still wins
  const StudyArgs b = Parse({file, "--mass.m=4"});
  EXPECT_EQ(a.params.mass.m, 4.0);
  EXPECT_EQ(Values(a.params), Values(b.params));
}

TEST_F(StudyTest, OutIsReturnedInCommand) {
  const StudyArgs a = Parse({"--out=some/dir"});
  ASSERT_EQ(a.command.count("out"), 1u);
  EXPECT_EQ(a.command["out"].as<std::string>(), "some/dir");
  const StudyArgs b = Parse({"-o", "x"});
  EXPECT_EQ(b.command["out"].as<std::string>(), "x");
  EXPECT_EQ(Values(a.params), Values(Params{}));
  EXPECT_EQ(Parse({"--help"}).command.count("help"), 1u);
}

TEST_F(StudyTest, UnknownIniKeyNamesFileLineAndKey) {
  const std::string file = Write("bad_key.ini",
                                 "# line 1\n"
                                 "[controller]\n"
                                 "Gamma = 0.7\n"
                                 "\n"
                                 "bogus = 1\n"
                                 "kP = 1\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":5")) << m;
  EXPECT_TRUE(Contains(m, "controller.bogus")) << m;
  EXPECT_TRUE(Contains(m, "unknown")) << m;
}

TEST_F(StudyTest, UnknownSectionIsAnUnknownKey) {
  const std::string file = Write("bad_section.ini", "[plant]\nl = 0.5\n[plnat]\nl = 0.5\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":4")) << m;
  EXPECT_TRUE(Contains(m, "plnat.l")) << m;
}

TEST_F(StudyTest, KeyOutsideASectionIsUnknown) {
  const std::string file = Write("no_section.ini", "t_end = 2\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":1")) << m;
  EXPECT_TRUE(Contains(m, "t_end")) << m;
}

TEST_F(StudyTest, NonNumericIniValueNamesFileLineAndOption) {
  const std::string file = Write("bad_value.ini", "[plant]\nl = 0.5\n[sim]\nt_end = ten\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":4")) << m;
  EXPECT_TRUE(Contains(m, "sim.t_end")) << m;
  EXPECT_TRUE(Contains(m, "must be a number")) << m;
  EXPECT_TRUE(Contains(m, "'ten'")) << m;
}

TEST_F(StudyTest, NanAndInfinityInIniNameFileLineAndOption) {
  const std::string nan_file = Write("nan.ini", "[controller]\nkP = nan\n");
  std::string m = UsageMessage({nan_file});
  EXPECT_TRUE(Contains(m, nan_file + ":2")) << m;
  EXPECT_TRUE(Contains(m, "controller.kP must be a finite number")) << m;
  const std::string inf_file = Write("inf.ini", "[controller]\n\nkD = -inf\n");
  m = UsageMessage({inf_file});
  EXPECT_TRUE(Contains(m, inf_file + ":3")) << m;
  EXPECT_TRUE(Contains(m, "controller.kD must be a finite number")) << m;
}

TEST_F(StudyTest, EmptyIniValueIsAnError) {
  const std::string file = Write("empty.ini", "[sim]\nt_end =\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":2")) << m;
  EXPECT_TRUE(Contains(m, "sim.t_end")) << m;
}

TEST_F(StudyTest, BadEnumInIniListsTheChoices) {
  const std::string file = Write("enum.ini", "[controller]\ntype = lqr\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":2")) << m;
  EXPECT_TRUE(Contains(m, "controller.type must be one of pid|aismc")) << m;
}

TEST_F(StudyTest, MalformedLineNamesTheLine) {
  const std::string file = Write("malformed.ini", "[sim]\nt_end = 2\nphi0_deg -10\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":3")) << m;
  EXPECT_TRUE(Contains(m, "phi0_deg -10")) << m;
}

TEST_F(StudyTest, MalformedSectionHeaderNamesTheLine) {
  const std::string file = Write("header.ini", "[sim]\nt_end = 2\n[mass\nm = 1\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":3")) << m;
}

TEST_F(StudyTest, BlanksInsideASectionHeaderNameTheLine) {
  const std::string file = Write("blank_header.ini", "# x\n[ sim ]\nt_end = 2\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":2")) << m;
  EXPECT_TRUE(Contains(m, "section header")) << m;
  const std::string empty = Write("empty_header.ini", "[]\nt_end = 2\n");
  EXPECT_TRUE(Contains(UsageMessage({empty}), empty + ":1"));
}

TEST_F(StudyTest, BlanksAroundKeysAndValuesAreAllowed) {
  const std::string file = Write("blanks.ini", "  [sim]  \n   t_end   =   2.5  \n\tphi0_deg=-3\n");
  const Params p = Parse({file}).params;
  EXPECT_EQ(p.sim.t_end, 2.5);
  EXPECT_EQ(p.sim.phi0_deg, -3.0);
}

TEST_F(StudyTest, SemicolonLineNamesTheLine) {
  // Boost's INI parser has only '#' comments; a ';' line must still be
  // reported with its line number.
  const std::string file = Write("semicolon.ini", "[sim]\n; not a comment\nt_end = 2\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":2")) << m;
}

TEST_F(StudyTest, DuplicatedKeyNamesBothLines) {
  const std::string file = Write("twice.ini", "[sim]\nt_end = 5\nphi0_deg = -10\n\nt_end = 6\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":5")) << m;
  EXPECT_TRUE(Contains(m, "line 2")) << m;
  EXPECT_TRUE(Contains(m, "sim.t_end")) << m;
}

TEST_F(StudyTest, DuplicatedKeyInTwoBlocksOfTheSameSection) {
  const std::string file = Write("twice2.ini", "[mass]\nm = 1\n[sim]\nt_end = 5\n[mass]\nm = 2\n");
  const std::string m = UsageMessage({file});
  EXPECT_TRUE(Contains(m, file + ":6")) << m;
  EXPECT_TRUE(Contains(m, "line 2")) << m;
  EXPECT_TRUE(Contains(m, "mass.m")) << m;
}

TEST_F(StudyTest, UnknownCommandLineOptionFails) {
  std::string m = UsageMessage({"--sim.bogus=1"});
  EXPECT_TRUE(Contains(m, "sim.bogus")) << m;
  m = UsageMessage({"--bogus"});
  EXPECT_TRUE(Contains(m, "bogus")) << m;
  // No guessing of abbreviations either.
  m = UsageMessage({"--sim.t_en=2"});
  EXPECT_TRUE(Contains(m, "sim.t_en")) << m;
}

TEST_F(StudyTest, BadCommandLineValueNamesTheOption) {
  std::string m = UsageMessage({"--sim.t_end=abc"});
  EXPECT_TRUE(Contains(m, "--sim.t_end must be a number")) << m;
  m = UsageMessage({"--controller.kP", "nan"});
  EXPECT_TRUE(Contains(m, "--controller.kP must be a finite number")) << m;
  m = UsageMessage({"--sensor.seed=-3"});
  EXPECT_TRUE(Contains(m, "--sensor.seed must be a non-negative integer")) << m;
  m = UsageMessage({"--sim.t_end"});  // no value
  EXPECT_TRUE(Contains(m, "sim.t_end")) << m;
}

TEST_F(StudyTest, OptionGivenTwiceOnTheCommandLineFails) {
  const std::string m = UsageMessage({"--sim.t_end=2", "--sim.t_end=3"});
  EXPECT_TRUE(Contains(m, "sim.t_end")) << m;
}

TEST_F(StudyTest, TwoStudyFilesFail) {
  const std::string a = Write("a.ini", "[sim]\nt_end = 2\n");
  const std::string b = Write("b.ini", "[sim]\nt_end = 3\n");
  const std::string m = UsageMessage({a, b});
  EXPECT_TRUE(Contains(m, "one study file")) << m;
}

TEST_F(StudyTest, MissingStudyFileNamesThePath) {
  const std::string missing = (dir_ / "no_such_study.ini").string();
  const std::string m = UsageMessage({missing});
  EXPECT_TRUE(Contains(m, missing)) << m;
}

TEST_F(StudyTest, PassthroughSectionsAreReturned) {
  const std::string file = Write("pt.ini", "[sim]\nt_end = 2\n[uncertain]\nmass.m = 1..5\n");
  const StudyArgs a = ParseStudyArgs({file}, command_, {"uncertain"});
  ASSERT_EQ(a.passthrough.size(), 1u);
  EXPECT_EQ(a.passthrough[0].first, "uncertain.mass.m");
  EXPECT_EQ(a.passthrough[0].second, "1..5");
  EXPECT_EQ(a.params.sim.t_end, 2.0);
}

TEST_F(StudyTest, LoadStudyFileAppliesOnTopOfBase) {
  Params base;
  base.plant.l = 0.25;
  const std::string file = Write("load.ini", "[mass]\nm = 5\n");
  const Params p = LoadStudyFile(file, base);
  EXPECT_EQ(p.mass.m, 5.0);
  EXPECT_EQ(p.plant.l, 0.25);
  EXPECT_THROW(LoadStudyFile((dir_ / "missing.ini").string()), UsageError);
}

TEST_F(StudyTest, ThePaperStudiesParse) {
  const std::string root = TRA_SOURCE_DIR;
  const Params case1 = Parse({root + "/studies/case1.ini"}).params;
  EXPECT_NO_THROW(case1.Validate());
  EXPECT_EQ(Values(case1), Values(Params{})) << "case1.ini is the built-in default, Case 1";
  const Params case2 = Parse({root + "/studies/case2.ini"}).params;
  EXPECT_NO_THROW(case2.Validate());
  EXPECT_EQ(case2.reference.type, ReferenceType::kCosine);
  EXPECT_EQ(case2.reference.amplitude_deg, 5.0);
  EXPECT_EQ(case2.reference.omega, 1.0);
  EXPECT_EQ(case2.reference.offset_deg, 0.0);
}

// ---- Params::Validate: the rules and their exact messages -------------------

// The message Validate() throws for the study given by `args`, or a failure.
std::string ValidateMessage(const std::vector<std::string>& args) {
  po::options_description none;
  const Params p = ParseStudyArgs(args, none).params;
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "validated";
  return "";
}

TEST(ParamsValidate, PositiveNeeded) {
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.Gamma=-0.5"}), "controller.Gamma must be > 0, is -0.5"));
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.Gamma=0"}), "controller.Gamma must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--plant.l=0"}), "plant.l must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--plant.g=-9.81"}), "plant.g must be > 0, is -9.81"));
  EXPECT_TRUE(Contains(ValidateMessage({"--mass.J_m=0"}), "mass.J_m must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--mass.l_max=-0.5"}), "mass.l_max must be > 0, is -0.5"));
  EXPECT_TRUE(Contains(ValidateMessage({"--actuator.u_max=0"}), "actuator.u_max must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.k1=-15"}), "controller.k1 must be > 0, is -15"));
  EXPECT_TRUE(Contains(ValidateMessage({"--sim.t_end=0"}), "sim.t_end must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--sim.t_end=-10"}), "sim.t_end must be > 0, is -10"));
  EXPECT_TRUE(Contains(ValidateMessage({"--sim.rtol=0"}), "sim.rtol must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--sim.atol=-1e-12"}), "sim.atol must be > 0, is -1e-12"));
  EXPECT_TRUE(Contains(ValidateMessage({"--sim.output_dt=0", "--controller.sample_time=0",
                                        "--sensor.noise_std_deg=0"}),
                       "sim.output_dt must be > 0, is 0"));
}

TEST(ParamsValidate, NonNegativeNeeded) {
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.sample_time=-0.001"}),
                       "controller.sample_time must be >= 0, is -0.001"));
  EXPECT_TRUE(Contains(ValidateMessage({"--sensor.noise_std_deg=-0.1"}), "sensor.noise_std_deg must be >= 0, is -0.1"));
  EXPECT_TRUE(Contains(ValidateMessage({"--mass.mu_k=-0.08", "--mass.mu_s=0.08"}), "mass.mu_k must be >= 0, is -0.08"));
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.type=pid", "--controller.kP=-1"}),
                       "controller.kP must be >= 0, is -1"));
}

TEST(ParamsValidate, SampleTimeMustDivideEndTime) {
  const std::string m = ValidateMessage({"--controller.sample_time=0.003", "--sim.t_end=10"});
  EXPECT_TRUE(Contains(m, "controller.sample_time must divide sim.t_end = 10 into a whole number of samples, is 0.003"))
      << m;
  // Decimal inputs that divide up to rounding are accepted.
  Params p;
  p.controller.sample_time = 0.001;
  p.sim.t_end = 0.3;
  EXPECT_NO_THROW(p.Validate());
  EXPECT_EQ(p.GridIntervals(), 300);
  p.controller.sample_time = 0.002;
  p.sim.t_end = 2.5;
  EXPECT_NO_THROW(p.Validate());
  p.sim.t_end = 0.001;  // shorter than one sample
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(ParamsValidate, OutputStepMustDivideEndTimeInContinuousMode) {
  const std::string m = ValidateMessage(
      {"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--sim.output_dt=0.003", "--sim.t_end=10"});
  EXPECT_TRUE(Contains(m, "sim.output_dt must divide sim.t_end = 10")) << m;
}

TEST(ParamsValidate, NoiseWithTheContinuousController) {
  std::string m = ValidateMessage({"--controller.sample_time=0"});  // default noise 0.115 deg
  EXPECT_TRUE(Contains(m, "sensor.noise_std_deg must be empty/0 with the continuous controller")) << m;
  m = ValidateMessage({"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--sensor.rate_noise_std_deg=0.1"});
  EXPECT_TRUE(Contains(m, "sensor.rate_noise_std_deg must be empty/0 with the continuous controller")) << m;
  m = ValidateMessage({"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--sensor.noise_file=n.csv"});
  EXPECT_TRUE(Contains(m, "sensor.noise_file must be empty/0 with the continuous controller")) << m;
  // Without noise the continuous controller is fine.
  po::options_description none;
  EXPECT_NO_THROW(
      ParseStudyArgs({"--controller.sample_time=0", "--sensor.noise_std_deg=0"}, none).params.Validate());
}

TEST(ParamsValidate, SignSwitchingWithTheContinuousController) {
  const std::string m =
      ValidateMessage({"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--controller.switching=sign"});
  EXPECT_TRUE(Contains(m, "controller.switching must be sat with the continuous controller")) << m;
  // Sign switching is fine when sampled, and irrelevant for the PID.
  po::options_description none;
  EXPECT_NO_THROW(ParseStudyArgs({"--controller.switching=sign"}, none).params.Validate());
  EXPECT_NO_THROW(ParseStudyArgs({"--controller.sample_time=0", "--sensor.noise_std_deg=0",
                                  "--controller.switching=sign", "--controller.type=pid"},
                                 none)
                      .params.Validate());
}

TEST(ParamsValidate, StaticFrictionBelowKineticWithCoulomb) {
  const std::string m = ValidateMessage({"--mass.mu_s=0.05", "--mass.mu_k=0.08"});
  EXPECT_TRUE(Contains(m, "mass.mu_s must be >= mass.mu_k = 0.08 with mass.friction=coulomb")) << m;
  EXPECT_TRUE(Contains(m, "is 0.05")) << m;
  // The literal paper law has no static friction: allowed there.
  po::options_description none;
  EXPECT_NO_THROW(
      ParseStudyArgs({"--mass.mu_s=0.05", "--mass.mu_k=0.08", "--mass.friction=paper"}, none).params.Validate());
}

TEST(ParamsValidate, InitialPositionWithinTheStops) {
  std::string m = ValidateMessage({"--mass.l_init=-0.6"});
  EXPECT_TRUE(Contains(m, "mass.l_init must lie within the end stops, |l_init| <= mass.l_max = 0.5, is -0.6")) << m;
  m = ValidateMessage({"--mass.l_init=0.3", "--mass.l_max=0.2"});
  EXPECT_TRUE(Contains(m, "mass.l_init must lie within the end stops, |l_init| <= mass.l_max = 0.2, is 0.3")) << m;
  // At the stop is allowed, moving outward from it is not.
  po::options_description none;
  EXPECT_NO_THROW(ParseStudyArgs({"--mass.l_init=0.5"}, none).params.Validate());
  m = ValidateMessage({"--mass.l_init=0.5", "--mass.v_init=0.1"});
  EXPECT_TRUE(Contains(m, "mass.v_init must not point outward")) << m;
}

TEST(ParamsValidate, NonFiniteFieldsSetDirectly) {
  // SetOption refuses NaN, but a Params built in code can hold one.
  Params p;
  p.reference.omega = std::numeric_limits<double>::quiet_NaN();
  try {
    p.Validate();
    ADD_FAILURE() << "validated";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "reference.omega must be a finite number")) << e.what();
  }
  Params q;
  q.controller.kP = std::numeric_limits<double>::infinity();  // the unused PID's gain
  EXPECT_THROW(q.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace tra
