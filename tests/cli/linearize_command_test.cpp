// `tra linearize` end to end, in-process: linear.json, the table, the
// figures, and the refusals (exit 2) where no linearisation exists.
#include "cli/commands.hpp"

#include <gtest/gtest.h>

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
