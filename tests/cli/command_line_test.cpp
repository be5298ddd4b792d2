// Reading a command line and its study (src/cli/command_line.cpp, src/config/settings.cpp):
// defaults, then the INI file, then the command line; every bad input is a
// UsageError naming the option, or the file and line.
#include "cli/command_line.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "base/errors.hpp"
#include "io/study.hpp"
#include "model/options.hpp"
#include "model/params.hpp"

#include "support/scratch_dir.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

class StudyTest : public testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    command_.add_options()("help,h", "help")("out,o", po::value<std::string>(), "output folder");
  }

  struct Parsed {
    Params params;
    cli::Invocation inv;
  };
  // The model options of `args` (with --help and --out as the command's flags), as a command reads them.
  Parsed Parse(const std::vector<std::string>& args) {
    Parsed p;
    config::TableGroup<Params> model(ModelOptions(), p.params);
    p.inv = cli::ParseArgs(args, command_, {&model});
    p.inv.Load({&model});
    return p;
  }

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

  po::options_description command_;
};

std::string Values(const Params& p) {
  std::string s;
  for (const auto& o : ModelOptions().options()) s += o.name + "=" + o.get(p) + "\n";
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
  const Parsed a = Parse({});
  EXPECT_EQ(Values(a.params), Values(Params{}));
  EXPECT_TRUE(a.inv.study_file.empty());
  EXPECT_EQ(a.inv.flags.count("out"), 0u);
  EXPECT_TRUE(a.inv.command_line.empty());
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
  const Parsed a = Parse({file, "--sim.t_end=2", "--controller.kP", "300", "--reference.omega=2", "--out", "D"});
  EXPECT_EQ(a.inv.study_file, file);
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
  ASSERT_EQ(a.inv.flags.count("out"), 1u);
  EXPECT_EQ(a.inv.Flag("out"), "D");
}

TEST_F(StudyTest, CommandLineFormsAndPositionAreEquivalent) {
  const std::string file = Write("s.ini", "[mass]\nm = 2\n");
  const Parsed a = Parse({"--mass.m", "4", file});         // option before the file still wins
  const Parsed b = Parse({file, "--mass.m=4"});
  EXPECT_EQ(a.params.mass.m, 4.0);
  EXPECT_EQ(Values(a.params), Values(b.params));
}

TEST_F(StudyTest, OutIsReturnedInCommand) {
  const Parsed a = Parse({"--out=some/dir"});
  ASSERT_EQ(a.inv.flags.count("out"), 1u);
  EXPECT_EQ(a.inv.Flag("out"), "some/dir");
  const Parsed b = Parse({"-o", "x"});
  EXPECT_EQ(b.inv.Flag("out"), "x");
  EXPECT_EQ(Values(a.params), Values(Params{}));
  EXPECT_EQ(Parse({"--help"}).inv.flags.count("help"), 1u);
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

TEST_F(StudyTest, ARawSectionKeepsItsKeysInOrderAndTheCommandLineReplacesThem) {
  const std::string file =
      Write("pt.ini", "[sim]\nt_end = 2\n[uncertain]\n# why\nmass.m = 1..5\nmass.J_m = u(1, 2)\n");
  Params params;
  config::TableGroup<Params> model(ModelOptions(), params);
  config::RawGroup raw("uncertain.", {"mass.m", "mass.J_m"});
  cli::Invocation inv =
      cli::ParseArgs({file, "--uncertain.mass.m=2..3", "--uncertain.plant.l=x"}, command_, {&model, &raw});
  inv.Load({&model, &raw});
  ASSERT_EQ(raw.settings().size(), 3u);
  EXPECT_EQ(raw.settings()[0].key, "uncertain.mass.m");
  EXPECT_EQ(raw.settings()[0].value, "2..3");        // the command line's value
  EXPECT_EQ(raw.settings()[0].source, "--uncertain.mass.m");
  EXPECT_EQ(raw.settings()[0].note, std::vector<std::string>{"why"});  // the file's note stays
  EXPECT_EQ(raw.settings()[1].source, file + ":6");
  EXPECT_EQ(raw.settings()[2].key, "uncertain.plant.l");  // an open-ended key, checked by its user
  EXPECT_EQ(params.sim.t_end, 2.0);
}

TEST_F(StudyTest, SourcesOfTheValues) {
  const std::string file = Write("src.ini", "[sim]\nt_end = 2\n\nphi0_deg = -3\n");
  const Parsed a = Parse({file, "--sim.phi0_deg=-4"});
  EXPECT_EQ(a.inv.SourceOf("sim.t_end"), file + ":2");
  EXPECT_EQ(a.inv.SourceOf("sim.phi0_deg"), "--sim.phi0_deg");
  EXPECT_EQ(a.inv.SourceOf("plant.l"), "");
}

TEST_F(StudyTest, ARuleBrokenByAFileValueNamesTheFileAndLine) {
  const std::string file = Write("rule.ini", "[controller]\n\nGamma = -1\n");
  Parsed a = Parse({file});
  try {
    a.inv.Check([&] { a.params.Validate(); });
    ADD_FAILURE() << "validated";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), file + ":3: controller.Gamma must be > 0, is -1");
  }
  Parsed b = Parse({"--controller.Gamma=-1"});
  try {
    b.inv.Check([&] { b.params.Validate(); });
    ADD_FAILURE() << "validated";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "controller.Gamma must be > 0, is -1");
  }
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

TEST_F(StudyTest, AHugeValueIsRefusedWithoutBeingEchoed) {
  const std::string study = Write("huge.ini", "[controller]\nkP = " + std::string(3000000, '7') + "\n");
  const std::string m = UsageMessage({study});
  EXPECT_TRUE(Contains(m, study + ":2: controller.kP must be at most 4096 characters long, is 3000000")) << m.substr(0, 300);
  EXPECT_LT(m.size(), 400u);
  const std::string c = UsageMessage({"--controller.kP=" + std::string(100000, '7')});
  EXPECT_TRUE(Contains(c, "--controller.kP must be at most 4096 characters long")) << c.substr(0, 300);
  EXPECT_LT(c.size(), 400u);
}

TEST_F(StudyTest, ARuleBrokenByAStudyFileValueNamesTheFileAndLine) {
  const std::string study = Write("s.ini", "[sim]\nt_end = 10\n\n[mass]\nl_max = 1e-290\nl_init = 0\n");
  Parsed p = Parse({study});
  try {
    p.inv.Check([&] { p.params.Validate(); });
    ADD_FAILURE() << "validated";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), study + ":5: mass.l_max must be >= 0.0001, is 1e-290");
  }
}

TEST_F(StudyTest, AFlagFollowedByAnOptionIsRefused) {
  EXPECT_TRUE(Contains(UsageMessage({"--out", "--help"}), "--out needs a value, found the option '--help'"));
  EXPECT_NO_THROW(Parse({"--out=--odd-name"}));  // the = form says it is the value
}

}  // namespace
}  // namespace tra
