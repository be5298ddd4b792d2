// `tra optimize` with requirement constraints (optimize.max_violation.NAME, optimize.min_robustness.NAME):
// the values on constructed sample outcomes, a design whose constraint is re-checked by simulating its gains
// with `tra simulate` on every training sample, an infeasible constraint reported as such, and bad input.
#include "cli/commands.hpp"

#include <gtest/gtest.h>

#include "support/cli_runner.hpp"
#include "support/scratch_dir.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/files.hpp"
#include "optimize/objective.hpp"

#ifndef TRA_SOURCE_DIR
#define TRA_SOURCE_DIR "."
#endif

namespace tra {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using tra::testing::Tra;

std::string Read(const fs::path& p) { return ReadFile(p.string()); }

const char* kFormula = "always[0,] e_deg < 0.8";  // the roll overshoots its reference by less than 0.8 deg
const char* kMasses[] = {"2.4", "2.8", "3.2", "3.6"};

std::string ScenarioName(int i) { return "m" + std::to_string(i); }

class OptimizeRequirements : public tra::testing::ScratchDirTest {
 protected:
  // Four scenarios: case 1 with the moving mass 2.4, 2.8, 3.2 and 3.6 kg (the lighter, the more the PID
  // optimum overshoots), one seed each, 2 s; the PID tuned; the requirement "overshoot".
  fs::path WriteStudy();
};

fs::path OptimizeRequirements::WriteStudy() {
  const std::string case1 = Read(fs::path(TRA_SOURCE_DIR) / "studies/case1.ini");
  const size_t at = case1.find("\nm = 3\n");
  EXPECT_NE(at, std::string::npos);
  std::string scenarios;
  for (int i = 0; i < 4; ++i) {
    std::string text = case1;
    text.replace(at, 7, std::string("\nm = ") + kMasses[i] + "\n");
    Write(ScenarioName(i) + ".ini", text);
    scenarios += (i ? ", " : "") + ScenarioName(i) + ".ini";
  }
  return Write("study.ini", "[controller]\ntype = pid\n\n[optimize]\nscenarios = " + scenarios +
                   "\nseeds = 1\nvalidate = false\ncrosscheck = 0\n\n[requirements]\novershoot = " + kFormula + "\n");
}

std::vector<std::string> Optimize(const fs::path& study, const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> args = {"optimize", study.string(), "--sim.t_end=2", "--no-figures", "--out", out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// rho of the requirement on each training sample of the design in `dir`, by `tra simulate` of its
// best_<scenario>.ini (the scenario's only seed with the best gains), the requirement given on the command line.
std::vector<double> SimulatedRho(const fs::path& dir) {
  std::vector<double> rho;
  for (int i = 0; i < 4; ++i) {
    const fs::path out = dir / ("simulate_" + ScenarioName(i));
    const auto r = Tra({"simulate", (dir / ("best_" + ScenarioName(i) + ".ini")).string(),
                        std::string("--requirements.overshoot=") + kFormula, "--out", out.string()});
    EXPECT_EQ(r.code, 0) << r.err;
    rho.push_back(json::parse(Read(out / "summary.json"))["requirements"]["overshoot"]["robustness"].get<double>());
  }
  return rho;
}

double Fraction(const std::vector<double>& rho) {
  double violated = 0;
  for (double v : rho) violated += v < 0;
  return violated / static_cast<double>(rho.size());
}

json RequirementConstraint(const json& result) {
  EXPECT_EQ(result["requirement_constraints"]["constraints"].size(), 1u);
  return result["requirement_constraints"]["constraints"][0];
}

TEST(RequirementConstraintValue, CountsAFailedRunAsAViolationAndItsRhoAsUnknown) {
  using Kind = optimize::ConstraintSpec::Kind;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<optimize::SampleOutcome> samples(5);
  const double rho[] = {0.5, -0.1, 0.0, 2.0, nan};
  for (size_t i = 0; i < 5; ++i) {
    samples[i].status = Status::kOk;
    samples[i].robustness = {7.0, rho[i]};  // the constraint reads the second requirement
  }
  optimize::ConstraintSpec fraction{Kind::kMaxViolation, -1, 0.4, 1.0, "max_violation[b]", 1};
  // rho -0.1 and the NaN of a run that did not complete violate; rho 0 is on the boundary, not violated
  EXPECT_DOUBLE_EQ(optimize::RequirementConstraintValue(fraction, samples), 2.0 / 5.0);
  EXPECT_TRUE(optimize::RequirementConstraintHolds(fraction, 0.4));
  samples[3].status = Status::kSolverFailure;  // a failed simulation violates whatever its rho
  EXPECT_DOUBLE_EQ(optimize::RequirementConstraintValue(fraction, samples), 3.0 / 5.0);
  EXPECT_FALSE(optimize::RequirementConstraintHolds(fraction, 0.6));

  optimize::ConstraintSpec least{Kind::kMinRobustness, -1, -0.2, 1.0, "min_robustness[b]", 1};
  EXPECT_TRUE(std::isnan(optimize::RequirementConstraintValue(least, samples))) << "a run did not complete";
  samples.resize(3);
  EXPECT_DOUBLE_EQ(optimize::RequirementConstraintValue(least, samples), -0.1);
  EXPECT_TRUE(optimize::RequirementConstraintHolds(least, -0.1));
  least.limit = 0;
  EXPECT_FALSE(optimize::RequirementConstraintHolds(least, -0.1));
}

TEST_F(OptimizeRequirements, ConstrainedDesignsMeetTheirRequirementAsTraSimulateFindsIt) {
  const fs::path dir = dir_;
  const fs::path study = WriteStudy();

  // Unconstrained (BOBYQA to convergence): the optimum overshoots beyond 0.8 deg on the training samples.
  // The requirement is simulated through a constraint that every design meets (at most all samples violate).
  const auto free = Tra(Optimize(study, dir / "free",
                                 {"--optimize.algorithm=LN_BOBYQA", "--optimize.max_evals=600"}));
  ASSERT_EQ(free.code, 0) << free.err;
  const json free_result = json::parse(Read(dir / "free/result.json"));
  const double J_free = free_result["best"]["J"].get<double>();
  const std::vector<double> rho_free = SimulatedRho(dir / "free");
  EXPECT_GT(Fraction(rho_free), 0.25) << "the unconstrained optimum must violate the requirement to test it";

  // At most a quarter of the samples may violate it.
  const auto mv = Tra(Optimize(study, dir / "max_violation",
                               {"--optimize.algorithm=LN_COBYLA", "--optimize.max_evals=300",
                                "--optimize.max_violation.overshoot=0.25"}));
  ASSERT_EQ(mv.code, 0) << mv.err;
  const json mv_result = json::parse(Read(dir / "max_violation/result.json"));
  EXPECT_EQ(mv_result["status"], "ok");
  EXPECT_TRUE(mv_result["best"]["feasible"].get<bool>());
  const std::vector<double> rho_mv = SimulatedRho(dir / "max_violation");
  EXPECT_LE(Fraction(rho_mv), 0.25);
  const json c = RequirementConstraint(mv_result);
  EXPECT_EQ(c["name"], "max_violation[overshoot]");
  EXPECT_EQ(c["training"]["value"].get<double>(), Fraction(rho_mv));
  EXPECT_TRUE(c["training"]["holds"].get<bool>());
  EXPECT_TRUE(c["held_out"].is_null()) << "optimize.validate = false: no held-out samples";
  for (size_t i = 0; i < 4; ++i)  // the samples' rho in result.json are the simulated ones, bit for bit
    EXPECT_EQ(mv_result["best"]["samples"][i]["robustness"]["overshoot"].get<double>(), rho_mv[i]) << i;
  EXPECT_GE(mv_result["best"]["J"].get<double>(), J_free);
  EXPECT_NE(mv.out.find("requirement constraint max_violation[overshoot]"), std::string::npos) << mv.out;

  // Every sample's rho at least 0: no sample overshoots by 0.8 deg.
  const auto mr = Tra(Optimize(study, dir / "min_robustness",
                               {"--optimize.algorithm=LN_COBYLA", "--optimize.max_evals=300",
                                "--optimize.min_robustness.overshoot=0", "--optimize.validate=true"}));
  ASSERT_EQ(mr.code, 0) << mr.err;
  const json mr_result = json::parse(Read(dir / "min_robustness/result.json"));
  EXPECT_EQ(mr_result["status"], "ok");
  const std::vector<double> rho_mr = SimulatedRho(dir / "min_robustness");
  double least = HUGE_VAL;
  for (double v : rho_mr) {
    EXPECT_GE(v, 0.0);
    least = std::min(least, v);
  }
  const json m = RequirementConstraint(mr_result);
  EXPECT_EQ(m["training"]["value"].get<double>(), least);
  EXPECT_TRUE(m["training"]["holds"].get<bool>());
  ASSERT_TRUE(m["held_out"].is_object()) << "the held-out samples' value is reported";
  EXPECT_EQ(m["held_out"]["samples"].get<long>(), mr_result["validation"]["samples"].get<long>());
  EXPECT_EQ(m["held_out"]["holds"].get<bool>(), m["held_out"]["value"].get<double>() >= 0);
  EXPECT_EQ(mr_result["validation"]["best_feasible"].get<bool>(), m["held_out"]["holds"].get<bool>());
  EXPECT_GE(mr_result["best"]["J"].get<double>(), J_free);

  // optimize.ini holds the constraint and the requirement: --evaluate gives the same value.
  const auto again = Tra({"optimize", (dir / "min_robustness/optimize.ini").string(), "--evaluate",
                          (dir / "min_robustness/best.ini").string()});
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("min_robustness[overshoot]"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("training samples, holds"), std::string::npos) << again.out;
}

// The section `name` of a study file's text, from its header to the next one.
std::string Section(const std::string& text, const std::string& name) {
  const size_t at = text.find("\n[" + name + "]\n");
  EXPECT_NE(at, std::string::npos) << name;
  const size_t end = text.find("\n[", at + 1);
  return text.substr(at + 1, end == std::string::npos ? std::string::npos : end - at);
}

// The column `name` of runs.csv, as numbers (NaN for an empty cell: the run did not complete).
std::vector<double> Column(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  auto cells = [](const std::string& row) {
    std::vector<std::string> out(1);
    for (char ch : row) {
      if (ch == ',') out.emplace_back();
      else out.back().push_back(ch);
    }
    return out;
  };
  const std::vector<std::string> header = cells(line);
  const size_t k = static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  EXPECT_LT(k, header.size()) << name;
  std::vector<double> out;
  while (std::getline(in, line) && k < header.size()) {
    const std::string cell = cells(line).at(k);
    out.push_back(cell.empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(cell));
  }
  return out;
}

TEST_F(OptimizeRequirements, ARobustDesignsConstraintsAreThoseTraMontecarloFindsForItsGains) {
  const fs::path dir = dir_;
  const std::string src = TRA_SOURCE_DIR;
  const auto r = Tra({"optimize", src + "/studies/requirements.ini", "--optimize.controller=pid",
                      "--optimize.scenarios=" + src + "/studies/case1.ini",
                      "--optimize.uncertain=" + src + "/studies/robustness.ini", "--optimize.uncertain_samples=8",
                      "--optimize.seeds=1", "--optimize.max_evals=30", "--optimize.algorithm=LN_COBYLA",
                      "--optimize.max_violation.track=0.5", "--optimize.min_robustness.bounded=0", "--sim.t_end=4",
                      "--optimize.validate=false", "--optimize.crosscheck=0", "--no-figures", "--out",
                      (dir / "opt").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json result = json::parse(Read(dir / "opt/result.json"));
  // The Monte Carlo of the best gains over the same 8 uncertain samples (Sobol, seed = optimize.uncertain_seed):
  // its run d is training sample d, noise seed included.
  Write("mc.ini", Read(dir / "opt/best_case1.ini") + "\n[mc]\nruns = 8\nseed = 1\nsampling = sobol\n"
                            "controllers = pid\n\n" + Section(Read(src + "/studies/robustness.ini"), "uncertain") +
                            "\n" + Section(Read(src + "/studies/requirements.ini"), "requirements"));
  const auto mc = Tra({"montecarlo", (dir / "mc.ini").string(), "--no-report", "--no-progress", "--out",
                       (dir / "mc").string()});
  ASSERT_EQ(mc.code, 0) << mc.err;
  const std::string runs = Read(dir / "mc/runs.csv");
  const std::vector<double> track = Column(runs, "rho_track"), bounded = Column(runs, "rho_bounded");
  ASSERT_EQ(track.size(), 8u);
  double violated = 0, least = HUGE_VAL;
  for (size_t i = 0; i < 8; ++i) {
    violated += !(track[i] >= 0);
    least = std::min(least, bounded[i]);
    EXPECT_EQ(result["best"]["samples"][i]["robustness"]["track"].get<double>(), track[i]) << i;
  }
  const json& cons = result["requirement_constraints"]["constraints"];
  ASSERT_EQ(cons.size(), 2u);
  EXPECT_EQ(cons[0]["name"], "max_violation[track]");
  EXPECT_EQ(cons[0]["training"]["value"].get<double>(), violated / 8);
  EXPECT_EQ(cons[0]["training"]["holds"].get<bool>(), violated / 8 <= 0.5);
  EXPECT_EQ(cons[1]["name"], "min_robustness[bounded]");
  EXPECT_EQ(cons[1]["training"]["value"].get<double>(), least);
  EXPECT_EQ(cons[1]["training"]["holds"].get<bool>(), least >= 0);
  EXPECT_EQ(result["status"], violated / 8 <= 0.5 && least >= 0 ? "ok" : "infeasible");
}

TEST_F(OptimizeRequirements, ARobustnessNoDesignReachesIsReportedInfeasible) {
  const fs::path dir = dir_;
  const fs::path study = WriteStudy();
  // rho = 0.8 - max e_deg <= 0.8 + 5 (the run starts 5 deg below its reference): 10 cannot be met.
  const auto r = Tra(Optimize(study, dir / "out",
                              {"--optimize.algorithm=LN_COBYLA", "--optimize.max_evals=15",
                               "--optimize.min_robustness.overshoot=10"}));
  ASSERT_EQ(r.code, 0) << r.err;  // as any design that meets no constraint: exit 0, a warning, status infeasible
  EXPECT_NE(r.err.find("no evaluated point met every constraint"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("NO FEASIBLE POINT FOUND"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("min_robustness[overshoot]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("does NOT hold"), std::string::npos) << r.out;
  const json result = json::parse(Read(dir / "out/result.json"));
  EXPECT_EQ(result["status"], "infeasible");
  EXPECT_FALSE(result["best"]["feasible"].get<bool>());
  const json c = RequirementConstraint(result);
  EXPECT_FALSE(c["training"]["holds"].get<bool>());
  EXPECT_LT(c["training"]["value"].get<double>(), 10.0);
}

TEST_F(OptimizeRequirements, HelpDescribesBothKeys) {
  const auto r = Tra({"optimize", "--help"});
  ASSERT_EQ(r.code, 0);
  for (const char* key : {"optimize.max_violation.NAME = P", "optimize.min_robustness.NAME = r",
                          "a gradient algorithm (LD_SLSQP, LD_MMA, LD_CCSAQ)"})
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
}

TEST_F(OptimizeRequirements, BadInputExitsTwoNamingTheOptionAndWritesNothing) {
  const fs::path dir = dir_;
  const fs::path study = WriteStudy();
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"--optimize.max_violation.nosuch=0.1"},
       "optimize.max_violation.nosuch: the study has no requirement nosuch (its requirements: overshoot)"},
      {{"--optimize.min_robustness.nosuch=0"}, "optimize.min_robustness.nosuch: the study has no requirement nosuch"},
      {{"--optimize.max_violation.overshoot=1.5"}, "optimize.max_violation.overshoot must be in [0, 1]"},
      {{"--optimize.max_violation.overshoot=-0.1"}, "optimize.max_violation.overshoot must be in [0, 1]"},
      {{"--optimize.max_violation.overshoot=half"}, "optimize.max_violation.overshoot must be a number"},
      {{"--optimize.min_robustness.overshoot=x"}, "optimize.min_robustness.overshoot must be a number"},
      {{"--optimize.algorithm=LD_SLSQP", "--optimize.max_violation.overshoot=0.25"},
       "optimize.max_violation: the gradient algorithm LD_SLSQP cannot take a requirement constraint"},
      {{"--optimize.algorithm=LD_MMA", "--optimize.min_robustness.overshoot=0"},
       "optimize.min_robustness: the gradient algorithm LD_MMA cannot take a requirement constraint"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args = extra;
    if (extra.front().rfind("--optimize.algorithm", 0) != 0) args.push_back("--optimize.algorithm=LN_COBYLA");
    const auto r = Tra(Optimize(study, dir / "out", args));
    EXPECT_EQ(r.code, 2) << extra.front() << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out/result.json")) << extra.front();
  }
}

}  // namespace
}  // namespace tra
