// `tra linearize` end to end, in-process: linear.json, the table, the
// figures, and the refusals (exit 2) where no linearisation exists.
#include "cli/commands.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;
using tra::testing::Tra;

fs::path TempDir() {
  std::random_device rd;
  fs::path p = fs::temp_directory_path() / ("tra-linearize-test-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(p);
  return p;
}

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

TEST(LinearizeCommand, WritesTheAnalysisOfTheCase1EndState) {
  const fs::path dir = TempDir();
  const auto r = Tra({"linearize", "--controller.type=pid", "--no-figures", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("phase margin"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("closed loop stable"), std::string::npos) << r.out;
  const nlohmann::json j = ReadJson(dir / "linear.json");
  EXPECT_EQ(j["operating_point"]["t"], 10.0);
  EXPECT_NEAR(j["operating_point"]["l_m"].get<double>(), -0.5, 1e-12);  // the mass at the stop
  EXPECT_TRUE(j["stable"].get<bool>());
  EXPECT_TRUE(j["margins"]["upper_gain_margin_db"].is_number());
  EXPECT_TRUE(j["margins"]["phase_margin_deg"].is_number());
  EXPECT_TRUE(j["margins"]["delay_margin_samples"].is_number());
  EXPECT_TRUE(j["noise_to_input_gain"].is_number());
  EXPECT_EQ(j["plant"]["A"].size(), 2u);
  EXPECT_EQ(j["poles"].size(), 3u);  // plant (2) + the PID's integral
  EXPECT_EQ(j["linearize"]["t_op"], nullptr);
  EXPECT_FALSE(fs::exists(dir / "bode.png"));
  fs::remove_all(dir);
}

// A study's [requirements] section is read by every command that reads a study:
// tra linearize analyses the study as without it, and linearize, fit and pareto
// refuse a formula that does not parse, naming the file, line and position.
TEST(LinearizeCommand, AStudyWithRequirementsIsReadAndABadFormulaRefused) {
  const fs::path dir = TempDir();
  const fs::path study = dir / "study.ini";
  std::ofstream(study) << "[controller]\ntype = pid\n[requirements]\ntrack = always[2,] abs(e_deg) < 0.5\n";
  const auto with = Tra({"linearize", study.string(), "--no-figures", "--out", (dir / "with").string()});
  ASSERT_EQ(with.code, 0) << with.err;
  const auto without = Tra({"linearize", "--controller.type=pid", "--no-figures", "--out", (dir / "without").string()});
  ASSERT_EQ(without.code, 0) << without.err;
  EXPECT_EQ(ReadJson(dir / "with" / "linear.json")["margins"], ReadJson(dir / "without" / "linear.json")["margins"]);
  const fs::path bad = dir / "bad.ini";
  std::ofstream(bad) << "[requirements]\ntrack = always[2, abs(e_deg) < 0.5\n";
  for (const char* command : {"linearize", "fit", "pareto"}) {
    const auto r = Tra({command, bad.string(), "--out", (dir / command).string()});
    EXPECT_EQ(r.code, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("bad.ini:2: requirements.track: at 11: expected a number or ']'"), std::string::npos)
        << command << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / command)) << command;
  }
  fs::remove_all(dir);
}

TEST(LinearizeCommand, TimeOfTheOperatingPointAndTheRealisticActuator) {
  const fs::path dir = TempDir();
  const auto r = Tra({"linearize", "--linearize.t_op=0", "--actuator.tau=0.02", "--controller.delay_samples=2",
                      "--no-figures", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = ReadJson(dir / "linear.json");
  EXPECT_EQ(j["operating_point"]["t"], 0.0);
  EXPECT_NEAR(j["operating_point"]["l_m"].get<double>(), -0.1, 1e-15);
  EXPECT_EQ(j["plant"]["A"].size(), 3u);  // with u_a
  // plant 3 + AISMC (I, f_hat) 2 + delay line 2
  EXPECT_EQ(j["poles"].size(), 7u);
  fs::remove_all(dir);
}

TEST(LinearizeCommand, RefusesWhereNoLinearisationExists) {
  const fs::path dir = TempDir();
  auto r = Tra({"linearize", "--controller.switching=sign", "--no-figures", "--out", dir.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("controller.switching=sign has no linearisation"), std::string::npos) << r.err;
  // From -40 deg the start is far outside the linear range: the input limited or |s| >= Gamma.
  r = Tra({"linearize", "--linearize.t_op=0.005", "--sim.phi0_deg=-40", "--no-figures", "--out", dir.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.err.find("outside its boundary layer") != std::string::npos ||
              r.err.find("the input is limited") != std::string::npos)
      << r.err;
  r = Tra({"linearize", "--controller.sample_time=0", "--sensor.noise_std_deg=0", "--controller.delay_samples=1",
           "--no-figures", "--out", dir.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("controller.delay_samples must be 0 with the continuous controller"), std::string::npos)
      << r.err;
  r = Tra({"linearize", "--linearize.t_op=11", "--no-figures", "--out", dir.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("linearize.t_op must lie in [0, sim.t_end = 10]"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "linear.json"));
  fs::remove_all(dir);
}

TEST(LinearizeCommand, FrequencyOptionsHaveSaneBounds) {
  // At w = 1e-308, e^(j w Ts) is 1 exactly and L infinite there: such a range is refused, not analysed.
  const fs::path dir = TempDir();
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"--linearize.w_min=1e-308", "linearize.w_min must be >= 1e-06, is 1e-308"},
      {"--linearize.w_min=1e-7", "linearize.w_min must be >= 1e-06, is 1e-07"},
      {"--linearize.w_max=1e10", "linearize.w_max must be <= 1000000000, is 10000000000"}};
  for (const auto& [option, message] : refused) {
    const auto r = Tra({"linearize", option, "--no-figures", "--out", dir.string()});
    EXPECT_EQ(r.code, 2) << option;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "linear.json"));
  const auto ok = Tra({"linearize", "--linearize.w_min=1e-6", "--no-figures", "--out", dir.string()});
  ASSERT_EQ(ok.code, 0) << ok.err;
  const nlohmann::json j = ReadJson(dir / "linear.json");
  EXPECT_TRUE(j["margins"]["peak_sensitivity"].is_number());
  fs::remove_all(dir);
}

TEST(LinearizeCommand, ReportsTheStableEffectivenessRange) {
  // The paper's AISMC at the end of Case 1 is conditionally stable (it has a lower gain margin): the range
  // is bounded below, and its ends are the two gain margins.
  const fs::path dir = TempDir();
  const auto r = Tra({"linearize", "--actuator.effectiveness=1.2", "--no-figures", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("stable for actuator.effectiveness in ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("conditionally stable"), std::string::npos) << r.out;
  const nlohmann::json j = ReadJson(dir / "linear.json");
  const double lower = j["stable_gain_range"]["lower"], upper = j["stable_gain_range"]["upper"];
  EXPECT_NEAR(20 * std::log10(lower), j["margins"]["lower_gain_margin_db"].get<double>(), 1e-6);
  EXPECT_NEAR(20 * std::log10(upper), j["margins"]["upper_gain_margin_db"].get<double>(), 1e-6);
  EXPECT_DOUBLE_EQ(j["stable_effectiveness"]["lower"].get<double>(), 1.2 * lower);
  EXPECT_DOUBLE_EQ(j["stable_effectiveness"]["upper"].get<double>(), 1.2 * upper);
  fs::remove_all(dir);
}

TEST(LinearizeCommand, ContinuousControllerHasMarginsInSeconds) {
  const fs::path dir = TempDir();
  const auto r = Tra({"linearize", "--controller.sample_time=0", "--sensor.noise_std_deg=0", "--no-figures", "--out",
                      dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = ReadJson(dir / "linear.json");
  EXPECT_TRUE(j["margins"]["delay_margin_s"].is_number());
  EXPECT_EQ(j["margins"]["delay_margin_samples"], nullptr);
  EXPECT_EQ(j["noise_to_input_gain"], nullptr);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tra
