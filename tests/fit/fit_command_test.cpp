// `tra fit` end to end: a fit to a data file whose fitted.ini reproduces
// the fitted values through `tra simulate`, a fit to a metric target, and
// every rule a user can break: exit 2 with the message naming the file and
// line (or the option) and the rule.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/number.hpp"
#include "model/noise.hpp"
#include "model/options.hpp"
#include "sim/simulator.hpp"
#include "support/cli_runner.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;
using testing::Tra;

// The model every test fits: the PID over 1 s with dopri5, fast and smooth.
const std::vector<std::string> kModel = {"--controller.type=pid", "--sim.t_end=1", "--sim.method=dopri5"};

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class FitCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tra-fit-cmd-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // phi and l_m every 10 ms of the run with mass.J_m = `j_m`, phi with white noise of 0.002 rad.
  std::string WriteData(double j_m, const std::string& name = "data.csv") {
    Params p;
    for (const std::string& a : kModel) SetOption(p, a.substr(2, a.find('=') - 2), a.substr(a.find('=') + 1));
    p.mass.J_m = j_m;
    NormalStream noise(5);
    std::ostringstream csv;
    csv << "t,phi,l_m\n";
    long k = 0;
    Simulate(p, [&](const TrajectoryRow& r) {
      if (k++ % 10 == 0) csv << FormatDouble(r.t) << "," << FormatDouble(r.phi + 0.002 * noise.Next()) << ","
                             << FormatDouble(r.l_m) << "\n";
    });
    return Write(name, csv.str());
  }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return (dir_ / name).string();
  }
  // `tra fit` with the model, the given arguments and --out DIR/out --no-figures.
  testing::CliOutcome Fit(std::vector<std::string> args) {
    std::vector<std::string> all = {"fit"};
    all.insert(all.end(), kModel.begin(), kModel.end());
    all.insert(all.end(), args.begin(), args.end());
    all.insert(all.end(), {"--out", (dir_ / "out").string(), "--no-figures"});
    return Tra(all);
  }
  // The error message of a failing fit, after checking its exit code 2.
  std::string UsageMessage(std::vector<std::string> args) {
    const testing::CliOutcome o = Fit(std::move(args));
    EXPECT_EQ(o.code, 2) << o.out << o.err;
    return o.err;
  }
  std::vector<std::string> JmFit(const std::string& data) {
    return {"--fit.data=" + data, "--fit.params=mass.J_m", "--fit.lower.mass.J_m=0.8", "--fit.upper.mass.J_m=2.5",
            "--fit.sigma.phi=0.002", "--fit.sigma.l_m=0.001"};
  }
  fs::path dir_;
};

TEST_F(FitCommand, FitsDataAndFittedIniReproducesTheFittedValues) {
  const testing::CliOutcome o = Fit(JmFit(WriteData(1.6)));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("mass.J_m"), std::string::npos) << o.out;
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir_ / "out" / "fit.json"));
  const auto& par = j["result"]["parameters"][0];
  EXPECT_EQ(par["name"], "mass.J_m");
  EXPECT_EQ(par["start"], 1.25);
  ASSERT_TRUE(par["identifiable"].get<bool>());
  EXPECT_LE(par["ci95"][0].get<double>(), 1.6);
  EXPECT_GE(par["ci95"][1].get<double>(), 1.6);
  EXPECT_EQ(j["result"]["sigma"], "given");
  EXPECT_EQ(j["result"]["stop"]["algorithm"], "LN_BOBYQA");
  EXPECT_EQ(j["data"]["rows"], 101);
  EXPECT_EQ(j["settings"]["lower.mass.J_m"], "0.8");
  EXPECT_NE(j["runs"][0]["noise"].get<std::string>().find("sensor.seed"), std::string::npos);

  // tra simulate fitted.ini gives the fitted simulation at every data time.
  ASSERT_EQ(Tra({"simulate", (dir_ / "out" / "fitted.ini").string(), "--out", (dir_ / "sim").string()}).code, 0);
  std::map<long, double> phi_at;  // sample k -> phi of trajectory.csv
  std::istringstream traj(ReadText(dir_ / "sim" / "trajectory.csv"));
  std::string line;
  std::getline(traj, line);
  while (std::getline(traj, line)) {
    const size_t c1 = line.find(','), c2 = line.find(',', c1 + 1);
    phi_at[std::lround(std::stod(line.substr(0, c1)) / 0.001)] = std::stod(line.substr(c1 + 1, c2 - c1 - 1));
  }
  std::istringstream res(ReadText(dir_ / "out" / "residuals.csv"));
  std::getline(res, line);
  EXPECT_EQ(line, "what,t,observed,start,fitted,sigma,residual");
  int checked = 0;
  while (std::getline(res, line)) {
    std::vector<std::string> f;
    std::istringstream fields(line);
    for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
    if (f[0] != "phi") continue;
    const long k = std::lround(std::stod(f[1]) / 0.001);
    ASSERT_TRUE(phi_at.count(k)) << f[1];
    EXPECT_EQ(std::stod(f[4]), phi_at[k]) << "t = " << f[1];
    ++checked;
  }
  EXPECT_EQ(checked, 101);
}

TEST_F(FitCommand, FitsACosinePhaseAndFittedIniCarriesIt) {
  // phi_ref of a cosine with a 20 deg phase: its phase is found, and the
  // fitted study (phase_deg is written only when it is not 0) reads back to it.
  Params p;
  SetOption(p, "reference.type", "cosine");
  SetOption(p, "reference.phase_deg", "20");
  p.sim.t_end = 1;
  std::string csv = "t,phi_ref\n";
  for (int i = 0; i <= 10; ++i) {
    const double t = 0.1 * i;
    csv += FormatDouble(t) + "," + FormatDouble(DegToRad(5.0) * std::cos(t + DegToRad(20.0))) + "\n";
  }
  const testing::CliOutcome o = Fit({"--reference.type=cosine", "--fit.data=" + Write("ref.csv", csv),
                                     "--fit.params=reference.phase_deg", "--fit.lower.reference.phase_deg=-90",
                                     "--fit.upper.reference.phase_deg=90"});
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string ini = ReadText(dir_ / "out" / "fitted.ini");
  const size_t at = ini.find("phase_deg = ");
  ASSERT_NE(at, std::string::npos) << ini;
  EXPECT_NEAR(std::stod(ini.substr(at + 12)), 20.0, 1e-4);
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir_ / "out" / "fit.json"));
  EXPECT_EQ(j["result"]["sigma"], "estimated") << "no fit.sigma.phi_ref given";
}

TEST_F(FitCommand, FitsAMetricTarget) {
  // The RMSE of the run with J_m = 1.6 as the target; the fit must find J_m = 1.6 again.
  Params p;
  for (const std::string& a : kModel) SetOption(p, a.substr(2, a.find('=') - 2), a.substr(a.find('=') + 1));
  p.mass.J_m = 1.6;
  const double rmse = Simulate(p).metrics.rmse_deg;
  const testing::CliOutcome o =
      Fit({"--fit.target.study.pid.rmse_deg=" + FormatDouble(rmse), "--fit.sigma.study.pid.rmse_deg=0.01",
           "--fit.params=mass.J_m", "--fit.lower.mass.J_m=1", "--fit.upper.mass.J_m=2.5"});
  ASSERT_EQ(o.code, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir_ / "out" / "fit.json"));
  EXPECT_NEAR(j["result"]["parameters"][0]["value"].get<double>(), 1.6, 1e-3);
  EXPECT_NEAR(j["result"]["targets"][0]["fitted"].get<double>(), rmse, 1e-6);
  EXPECT_EQ(j["result"]["dof"], 0) << "one target, one parameter";
}

TEST_F(FitCommand, BadDataFilesNameTheFileLineAndRule) {
  const std::string bad_t = Write("no_t.csv", "phi,l_m\n0.1,0.2\n");
  EXPECT_NE(UsageMessage(JmFit(bad_t)).find(bad_t + ":1: no column 't'"), std::string::npos);
  const std::string unknown = Write("unknown.csv", "t,phi,bank\n0,0.1,2\n");
  EXPECT_NE(UsageMessage(JmFit(unknown)).find(unknown + ":1: unknown column 'bank'"), std::string::npos);
  const std::string order = Write("order.csv", "t,phi\n0,0.1\n0.5,0.1\n0.25,0.1\n");
  EXPECT_NE(UsageMessage(JmFit(order)).find(order + ":4: t = 0.25 does not come after the previous row's t = 0.5"),
            std::string::npos);
  const std::string nan = Write("nan.csv", "t,phi\n0,0.1\n0.5,NaN\n");
  EXPECT_NE(UsageMessage(JmFit(nan)).find(nan + ":3: column phi must be a finite number, is 'NaN'"),
            std::string::npos);
  const std::string late = Write("late.csv", "t,phi\n0,0.1\n1.5,0.1\n");
  EXPECT_NE(UsageMessage(JmFit(late)).find(late + ":3: t = 1.5 lies outside the simulated span [0, 1] s"),
            std::string::npos);
  EXPECT_NE(UsageMessage(JmFit((dir_ / "none.csv").string())).find("none.csv: cannot be opened for reading"),
            std::string::npos);
  EXPECT_NE(UsageMessage(JmFit("/dev/zero")).find("/dev/zero: is a device, not a fit data file"), std::string::npos);
  const std::string huge = Write("huge.csv", "t,phi\n0,0.1\n0.5,1e308\n");
  EXPECT_NE(UsageMessage(JmFit(huge)).find(huge + ":3: column phi = 1e308 is beyond +-1e+15"), std::string::npos);
  // Before the change a sigma of 1e-300 made the cost overflow (exit 3, "the cost is not finite").
  std::vector<std::string> tiny = JmFit(WriteData(1.25));
  tiny[4] = "--fit.sigma.phi=1e-300";
  EXPECT_NE(UsageMessage(tiny).find("fit.sigma.phi must be in [1e-12, 1e+15]"), std::string::npos);
  EXPECT_NE(UsageMessage({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=0.8", "--fit.upper.mass.J_m=2.5",
                          "--fit.target.study.pid.rmse_deg=-3"})
                .find("fit.target.study.pid.rmse_deg must be >= 0 (rmse_deg is never negative), is -3"),
            std::string::npos);
}

TEST_F(FitCommand, BadParametersAndBoundsNameTheOptionAndRule) {
  const std::string data = WriteData(1.25);
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = {"--fit.data=" + data};
    a.insert(a.end(), extra.begin(), extra.end());
    return UsageMessage(a);
  };
  EXPECT_NE(with({"--fit.params=mass.friction"})
                .find("fit.params: mass.friction is not a number (coulomb|paper): it cannot be fitted; give its "
                      "values to fit.enumerate=mass.friction:coulomb|paper"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=sensor.seed"}).find("fit.params: sensor.seed is not a number"), std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_x"}).find("fit.params: unknown option 'mass.J_x'"), std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.upper.mass.J_m=2"})
                .find("fit.lower.mass.J_m is required: every fitted parameter needs a lower and an upper bound"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=1.5", "--fit.upper.mass.J_m=2"})
                .find("the bounds [1.5, 2] of mass.J_m (fit.lower.mass.J_m, fit.upper.mass.J_m) exclude its start "
                      "1.25, the study's value"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=-1", "--fit.upper.mass.J_m=2"})
                .find("--fit.lower.mass.J_m: fit.lower.mass.J_m = -1 is outside the rule of mass.J_m: mass.J_m must "
                      "be > 0, is -1"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=1", "--fit.upper.mass.J_m=2",
                  "--fit.lower.mass.m=1"})
                .find("fit.lower.mass.m: mass.m is not the first option of a parameter of fit.params"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=1", "--fit.upper.mass.J_m=2", "--fit.sigma.u=1"})
                .find("fit.sigma.u: 'u' is neither a column of the data (fit.data) nor a target"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=1", "--fit.upper.mass.J_m=2",
                  "--fit.enumerate=mass.J_m:1|2"})
                .find("fit.enumerate: mass.J_m is also in fit.params"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=1", "--fit.upper.mass.J_m=2",
                  "--fit.enumerate=mass.friction:coulomb|slippery"})
                .find("fit.enumerate: mass.friction must be one of coulomb|paper, is 'slippery'"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=1", "--fit.upper.mass.J_m=2",
                  "--fit.target.case9.pid.rmse_deg=1"})
                .find("fit.target.case9.pid.rmse_deg: unknown case 'case9' (cases: study"),
            std::string::npos);
  EXPECT_NE(with({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=1", "--fit.upper.mass.J_m=2",
                  "--fit.target.study.pid.rms=1"})
                .find("unknown metric 'rms'"),
            std::string::npos);
}

TEST_F(FitCommand, AStudyFileValueIsNamedByItsLine) {
  const std::string data = WriteData(1.25);
  const std::string study = Write("study.ini", "[mass]\nJ_m = 1.25\n\n[fit]\nparams = mass.friction\ndata = " + data + "\n");
  const testing::CliOutcome o = Tra({"fit", study, "--out", (dir_ / "out").string(), "--no-figures"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find(study + ":5: fit.params: mass.friction is not a number"), std::string::npos) << o.err;
  const std::string bounds = Write("bounds.ini", "[fit]\nparams = mass.J_m\nlower.mass.J_m = x\nupper.mass.J_m = 2\n"
                                                 "data = " + data + "\n");
  const testing::CliOutcome b = Tra({"fit", bounds, "--out", (dir_ / "out").string(), "--no-figures"});
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find(bounds + ":3: fit.lower.mass.J_m must be a number, is 'x'"), std::string::npos) << b.err;
}

TEST_F(FitCommand, NothingToFitAndHelp) {
  EXPECT_NE(UsageMessage({"--fit.params=mass.J_m", "--fit.lower.mass.J_m=1", "--fit.upper.mass.J_m=2"})
                .find("nothing to fit: give a data file (fit.data) or targets"),
            std::string::npos);
  EXPECT_NE(UsageMessage({"--fit.data=x.csv"}).find("fit.params must name at least one option"), std::string::npos);
  EXPECT_NE(UsageMessage({"--fit.algorithm=GN_DIRECT"}).find("fit.algorithm must be one of LN_BOBYQA"),
            std::string::npos);
  const testing::CliOutcome h = Tra({"fit", "--help"});
  EXPECT_EQ(h.code, 0);
  for (const char* s : {"--fit.data", "--fit.params", "--fit.enumerate", "--fit.lower.OPTION", "--fit.sigma.COLUMN",
                        "--fit.target.CASE.CONTROLLER.METRIC", "--coverage", "--mass.J_m", "(default: 1e-05)"})
    EXPECT_NE(h.out.find(s), std::string::npos) << s;
  EXPECT_NE(Tra({"--help"}).out.find("fit  "), std::string::npos) << "listed among the commands";
}

}  // namespace
}  // namespace tra
