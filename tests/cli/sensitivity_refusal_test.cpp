// sim.sensitivity asks for derivatives, which only `tra simulate` computes:
// every other command refuses it (exit 2, nothing written) rather than run
// without them, from the command line and from a study file alike.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/scratch_dir.hpp"

namespace tra {
namespace {

using testing::Tra;

class SensitivityRefusal : public testing::ScratchDirTest {
 protected:
  void ExpectRefused(std::vector<std::string> args, const std::string& command) {
    const std::string out = (dir_ / "out").string();
    args.insert(args.end(), {"--out", out});
    const auto o = Tra(args);
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_NE(o.err.find("sim.sensitivity = 'mass.mu_k': derivatives are computed by tra simulate only; " + command),
              std::string::npos)
        << o.err;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "out")) << "a refused command wrote into its folder";
  }
};

TEST_F(SensitivityRefusal, EveryCommandButSimulateRefusesIt) {
  const std::string study = std::string(TRA_SOURCE_DIR) + "/studies/robustness.ini";
  const std::string flag = "--sim.sensitivity=mass.mu_k";
  ExpectRefused({"montecarlo", study, "--mc.runs=4", flag}, "a study (tra montecarlo, tra worstcase)");
  ExpectRefused({"worstcase", study, flag}, "a study (tra montecarlo, tra worstcase)");
  ExpectRefused({"linearize", flag}, "tra linearize");
  ExpectRefused({"optimize", "--optimize.max_evals=2", flag}, "tra optimize");
  ExpectRefused({"fit", "--fit.params=mass.J_m", "--fit.target.study.pid.rmse_deg=1", flag}, "tra fit");
}

TEST_F(SensitivityRefusal, AStudyFileCannotSlipItIn) {
  const std::string study = Write("study.ini",
                                  "[sim]\nmethod = dopri5\nsensitivity = mass.mu_k\n[uncertain]\nmass.m = uniform(2, 4)\n");
  ExpectRefused({"montecarlo", study, "--mc.runs=4"}, "a study (tra montecarlo, tra worstcase)");
  ExpectRefused({"optimize", Write("opt.ini", "[sim]\nmethod = dopri5\nsensitivity = mass.mu_k\n"),
                 "--optimize.max_evals=2"},
                "tra optimize");
  ExpectRefused({"linearize", Write("model.ini", "[sim]\nmethod = dopri5\nsensitivity = mass.mu_k\n")}, "tra linearize");
}

TEST_F(SensitivityRefusal, SimulateTakesIt) {
  const auto o = Tra({"simulate", "--sim.method=dopri5", "--sim.t_end=0.1", "--sim.sensitivity=mass.mu_k", "--out",
                      (dir_ / "s").string()});
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "s" / "sensitivity.csv"));
}

}  // namespace
}  // namespace tra
