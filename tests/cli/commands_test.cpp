// The command table (src/cli/commands.cpp): --version, the top usage, and
// where the built-in studies are found.
#include "cli/commands.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "base/text.hpp"
#include "support/cli_runner.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;
using testing::Tra;

TEST(Commands, VersionNamesTraItsRevisionAndTheLibraries) {
  const auto r = Tra({"--version"});
  EXPECT_EQ(r.code, cli::kExitOk);
  EXPECT_EQ(r.out.rfind("tra 0.1.0 (git ", 0), 0u) << r.out;
  for (const char* part : {"SUNDIALS 6.4", "NLopt 2.7", "Eigen 3.", "Boost 1.", "nlohmann_json 3."})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << " in " << r.out;
}

TEST(Commands, TheTopUsageListsEveryCommandOfTheTable) {
  const auto r = Tra({"--help"});
  EXPECT_EQ(r.code, cli::kExitOk);
  for (const cli::Command& c : cli::Commands()) EXPECT_NE(r.out.find(std::string("  ") + c.name), std::string::npos) << c.name;
  const auto unknown = Tra({"simulat"});
  EXPECT_EQ(unknown.code, cli::kExitUsage);
  EXPECT_NE(unknown.err.find("unknown command 'simulat' (did you mean 'simulate'?)"), std::string::npos) << unknown.err;
  const auto far = Tra({"launch"});
  EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << far.err;
}

TEST(Commands, AMisspeltOptionIsNamedWithTheNearestOnes) {
  // "--ouput out/x" was taken for a flag and a second study file ("only one study file may be given").
  auto r = Tra({"simulate", TRA_SOURCE_DIR "/studies/case1.ini", "--ouput", "out/x"});
  EXPECT_EQ(r.code, cli::kExitUsage);
  EXPECT_NE(r.err.find("unrecognised option '--ouput' (did you mean --out?)"), std::string::npos) << r.err;
  r = Tra({"simulate", "--controler.type=pid", "--out", "x"});
  EXPECT_NE(r.err.find("unrecognised option '--controler.type' (did you mean --controller.type?)"), std::string::npos)
      << r.err;
  r = Tra({"simulate", "--controller.tipe=pid", "--out", "x"});
  EXPECT_NE(r.err.find("(did you mean --controller.type?)"), std::string::npos) << r.err;
  // Nothing near: the options of the section named instead, as before.
  r = Tra({"simulate", "--controller.zzzzzzzzzz=1", "--out", "x"});
  EXPECT_NE(r.err.find("unrecognised option '--controller.zzzzzzzzzz' (options of controller.*: "), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists("x"));
}

TEST(TextNearest, EditDistanceAndTheSuggestions) {
  EXPECT_EQ(EditDistance("ouput", "out"), 2u);
  EXPECT_EQ(EditDistance("simluate", "simulate"), 1u);  // a transposition
  EXPECT_EQ(EditDistance("Simulate", "simulate"), 0u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(Nearest("simulat", {"simulate", "reproduce"}), (std::vector<std::string>{"simulate"}));
  EXPECT_EQ(Nearest("fti", {"fit", "fix"}), (std::vector<std::string>{"fit"}));
  EXPECT_TRUE(Nearest("simulate", {"simulate"}).empty());
  EXPECT_TRUE(Nearest("xyz", {"fit"}).empty());
}

class StudiesDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    old_ = fs::current_path();
    dir_ = fs::path(::testing::TempDir()) / ("tra_studies_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "studies");
    fs::current_path(dir_);
    if (const char* e = std::getenv("TRA_STUDIES_DIR")) saved_env_ = e;
    ::unsetenv("TRA_STUDIES_DIR");
  }
  void TearDown() override {
    fs::current_path(old_);
    fs::remove_all(dir_);
    if (!saved_env_.empty()) ::setenv("TRA_STUDIES_DIR", saved_env_.c_str(), 1);
  }
  fs::path old_, dir_;
  std::string saved_env_;
};

TEST_F(StudiesDirTest, TheEnvironmentThenTheWorkingFolderThenTheBuildTree) {
  // The test executable is BUILD/tests/test_..., beside the source tree's studies/ as BUILD/src/tra is.
  const fs::path source_studies = fs::path(TRA_SOURCE_DIR) / "studies";
  EXPECT_EQ(fs::weakly_canonical(cli::StudiesDir()), fs::weakly_canonical(source_studies))
      << "./studies without case1.ini and case2.ini is not a studies folder";
  std::ofstream(dir_ / "studies" / "case1.ini") << "";
  std::ofstream(dir_ / "studies" / "case2.ini") << "";
  EXPECT_EQ(cli::StudiesDir(), "studies") << "a checkout's (or a copy's) studies/ in the working folder";
  ::setenv("TRA_STUDIES_DIR", "/some/where", 1);
  EXPECT_EQ(cli::StudiesDir(), "/some/where");
  ::unsetenv("TRA_STUDIES_DIR");
}

}  // namespace
}  // namespace tra
