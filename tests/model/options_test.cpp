// The one table of simulate options (src/model/options.cpp): names, units,
// help, rules, defaults (docs/model.md section 5, Case 1), strict parsing of
// values, and the exact round trip Params -> INI -> Params.
#include "model/options.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/study.hpp"
#include "model/params.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;

// The option names of the model, written out literally.
const std::vector<std::string> kModelOptionNames = {
    "plant.l", "plant.J_b", "plant.g",
    "mass.m", "mass.J_m", "mass.l_init", "mass.v_init", "mass.mu_k", "mass.mu_s", "mass.l_max", "mass.friction",
    "actuator.u_max", "actuator.effectiveness", "actuator.tau",
    "controller.type", "controller.sample_time", "controller.kP", "controller.kI", "controller.kD",
    "controller.k1", "controller.k2", "controller.C", "controller.Gamma", "controller.gamma",
    "controller.adaptation", "controller.switching", "controller.f_hat_init", "controller.delay_samples",
    "sensor.noise_std_deg", "sensor.rate_noise_std_deg", "sensor.seed", "sensor.noise_file",
    "reference.type", "reference.value_deg", "reference.amplitude_deg", "reference.omega", "reference.offset_deg",
    "sim.t_end", "sim.phi0_deg", "sim.phi_dot0", "sim.output_dt", "sim.rtol", "sim.atol", "sim.method",
};

std::string Get(const Params& p, const std::string& name) {
  const ParamsOption* o = FindOption(name);
  if (!o) {
    ADD_FAILURE() << "no option " << name;
    return "";
  }
  return o->get(p);
}

// The message of the std::invalid_argument thrown by SetOption, or a failure.
std::string SetError(const std::string& name, const std::string& value) {
  Params p;
  try {
    SetOption(p, name, value);
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << name << "=" << value << ": not std::invalid_argument: " << e.what();
    return "";
  }
  ADD_FAILURE() << name << "='" << value << "' was accepted";
  return "";
}

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Every name of the model is an option, spelled exactly so. Options added
// since (e.g. further integrator settings) are allowed, in the same sections.
TEST(Options, EveryModelNameIsAnOption) {
  std::vector<std::string> names;
  for (const auto& o : ModelOptions().options()) names.push_back(o.name);
  const std::set<std::string> unique(names.begin(), names.end());
  EXPECT_EQ(unique.size(), names.size()) << "an option is listed twice";
  for (const auto& name : kModelOptionNames) EXPECT_EQ(unique.count(name), 1u) << name << " is missing";
  EXPECT_GE(names.size(), kModelOptionNames.size());
  const std::set<std::string> sections = {"plant", "mass", "actuator", "controller", "sensor", "reference", "sim"};
  for (const auto& name : names) EXPECT_EQ(sections.count(name.substr(0, name.find('.'))), 1u) << name;
  for (const auto& name : kModelOptionNames) {
    ASSERT_NE(FindOption(name), nullptr) << name;
    EXPECT_EQ(FindOption(name)->name, name);
  }
  EXPECT_EQ(FindOption("plant.nonexistent"), nullptr);
  EXPECT_EQ(FindOption("l"), nullptr);
}

TEST(Options, EveryOptionHasUnitHelpAndAccessors) {
  for (const auto& o : ModelOptions().options()) {
    SCOPED_TRACE(o.name);
    EXPECT_FALSE(o.unit.empty());
    EXPECT_FALSE(o.help.empty());
    EXPECT_TRUE(o.set);
    EXPECT_TRUE(o.get);
    EXPECT_TRUE(o.json);
    const size_t dot = o.name.find('.');
    ASSERT_NE(dot, std::string::npos);
    EXPECT_EQ(o.name.find('.', dot + 1), std::string::npos) << "exactly one dot: section.key";
  }
}

TEST(Options, UnitsOfTheAngleOptions) {
  // docs/model.md: angles in study files are in degrees and such keys end in _deg.
  for (const auto& o : ModelOptions().options()) {
    const bool deg_key = o.name.size() > 4 && o.name.compare(o.name.size() - 4, 4, "_deg") == 0;
    if (deg_key) {
      EXPECT_EQ(o.unit.rfind("deg", 0), 0u) << o.name << " has unit " << o.unit;
    }
  }
  EXPECT_EQ(FindOption("plant.l")->unit, "m");
  EXPECT_EQ(FindOption("controller.sample_time")->unit, "s");
  EXPECT_EQ(FindOption("reference.omega")->unit, "rad/s");
  EXPECT_EQ(FindOption("sim.phi_dot0")->unit, "rad/s");
}

TEST(Options, EnumerationChoices) {
  EXPECT_EQ(FindOption("mass.friction")->choices, "coulomb|paper");
  EXPECT_EQ(FindOption("controller.type")->choices, "pid|aismc");
  EXPECT_EQ(FindOption("controller.adaptation")->choices, "gradient|algebraic|none");
  EXPECT_EQ(FindOption("controller.switching")->choices, "sat|sign");
  EXPECT_EQ(FindOption("reference.type")->choices, "constant|cosine");
  EXPECT_EQ(FindOption("sim.method")->choices, "adams|bdf|dopri5");
  EXPECT_TRUE(FindOption("plant.l")->choices.empty());
}

// docs/model.md section 5, Case 1 and the defaults its sections 1-4 name.
TEST(Options, DefaultsAreModelCase1) {
  const Params p;
  EXPECT_NO_THROW(p.Validate());

  // Common: l = 0.5 m, m = 3 kg, g = 9.81, J_b = 1.25, J_m = 1.25,
  // mu_k = mu_s = 0.08, l_max = 0.5 m, u_max = 30, noise 0.115 deg, seed 1.
  EXPECT_EQ(p.plant.l, 0.5);
  EXPECT_EQ(p.plant.J_b, 1.25);
  EXPECT_EQ(p.plant.g, 9.81);
  EXPECT_EQ(p.mass.m, 3.0);
  EXPECT_EQ(p.mass.J_m, 1.25);
  EXPECT_EQ(p.mass.mu_k, 0.08);
  EXPECT_EQ(p.mass.mu_s, 0.08);
  EXPECT_EQ(p.mass.l_max, 0.5);
  EXPECT_EQ(p.actuator.u_max, 30.0);
  EXPECT_EQ(p.sensor.noise_std_deg, 0.115);
  EXPECT_EQ(p.sensor.seed, 1u);
  // Case 1: constant -5 deg; phi(0) = -10 deg, omega(0) = 0;
  // l_init = -0.1 m, v_init = 0; t_end = 10 s.
  EXPECT_EQ(p.reference.type, ReferenceType::kConstant);
  EXPECT_EQ(p.reference.value_deg, -5.0);
  EXPECT_EQ(p.sim.phi0_deg, -10.0);
  EXPECT_EQ(p.sim.phi_dot0, 0.0);
  EXPECT_EQ(p.mass.l_init, -0.1);
  EXPECT_EQ(p.mass.v_init, 0.0);
  EXPECT_EQ(p.sim.t_end, 10.0);
  // Case 2's cosine, which is the cosine default: amplitude 5 deg, omega 1 rad/s, offset 0.
  EXPECT_EQ(p.reference.amplitude_deg, 5.0);
  EXPECT_EQ(p.reference.omega, 1.0);
  EXPECT_EQ(p.reference.offset_deg, 0.0);
  // Section 1: coulomb is the default friction.
  EXPECT_EQ(p.mass.friction, Friction::kCoulomb);
  // Section 3: sampled at Ts = 0.001 s by default; gyro noise default 0; no noise file.
  EXPECT_EQ(p.controller.sample_time, 0.001);
  EXPECT_EQ(p.sensor.rate_noise_std_deg, 0.0);
  EXPECT_TRUE(p.sensor.noise_file.empty());
  // Section 4: PID kP = 250, kI = 50, kD = 140; SMC k1 = 15, k2 = 40, C = 15,
  // Gamma = 0.5, gamma = 1; gradient adaptation is the default, switching sat.
  EXPECT_EQ(p.controller.kP, 250.0);
  EXPECT_EQ(p.controller.kI, 50.0);
  EXPECT_EQ(p.controller.kD, 140.0);
  EXPECT_EQ(p.controller.k1, 15.0);
  EXPECT_EQ(p.controller.k2, 40.0);
  EXPECT_EQ(p.controller.C, 15.0);
  EXPECT_EQ(p.controller.Gamma, 0.5);
  EXPECT_EQ(p.controller.gamma, 1.0);
  EXPECT_EQ(p.controller.adaptation, Adaptation::kGradient);
  EXPECT_EQ(p.controller.switching, Switching::kSat);
  EXPECT_EQ(p.controller.f_hat_init, 0.0);
  // Not fixed by docs/model.md (integrator settings, the controller in use): only sane.
  EXPECT_EQ(p.controller.type, ControllerType::kAismc);
  EXPECT_GT(p.sim.output_dt, 0.0);
  EXPECT_GT(p.sim.rtol, 0.0);
  EXPECT_LE(p.sim.rtol, 1e-6);
  EXPECT_GT(p.sim.atol, 0.0);
  EXPECT_LE(p.sim.atol, 1e-6);
}

// The same defaults seen through the options: the text docs/model.md writes, set on
// a fresh Params, reads back as the default.
TEST(Options, DefaultsThroughTheOptions) {
  const std::vector<std::pair<std::string, std::string>> model = {
      {"plant.l", "0.5"},           {"plant.J_b", "1.25"},          {"plant.g", "9.81"},
      {"mass.m", "3"},              {"mass.J_m", "1.25"},           {"mass.l_init", "-0.1"},
      {"mass.v_init", "0"},         {"mass.mu_k", "0.08"},          {"mass.mu_s", "0.08"},
      {"mass.l_max", "0.5"},        {"mass.friction", "coulomb"},   {"actuator.u_max", "30"},
      {"controller.sample_time", "0.001"},
      {"controller.kP", "250"},     {"controller.kI", "50"},        {"controller.kD", "140"},
      {"controller.k1", "15"},      {"controller.k2", "40"},        {"controller.C", "15"},
      {"controller.Gamma", "0.5"},  {"controller.gamma", "1"},      {"controller.adaptation", "gradient"},
      {"controller.switching", "sat"},
      {"sensor.noise_std_deg", "0.115"}, {"sensor.rate_noise_std_deg", "0"}, {"sensor.seed", "1"},
      {"sensor.noise_file", ""},
      {"reference.type", "constant"}, {"reference.value_deg", "-5"}, {"reference.amplitude_deg", "5"},
      {"reference.omega", "1"},     {"reference.offset_deg", "0"},
      {"sim.t_end", "10"},          {"sim.phi0_deg", "-10"},        {"sim.phi_dot0", "0"},
  };
  const Params defaults;
  for (const auto& [name, text] : model) {
    SCOPED_TRACE(name);
    Params q;
    SetOption(q, name, text);
    EXPECT_EQ(Get(q, name), Get(defaults, name));
    EXPECT_EQ(Get(defaults, name), text);  // and the default prints as docs/model.md writes it
  }
}

TEST(Options, SetOptionParsesValues) {
  Params p;
  SetOption(p, "plant.l", "0.75");
  EXPECT_EQ(p.plant.l, 0.75);
  SetOption(p, "sim.t_end", "  2.5e1 ");  // surrounding blanks are allowed
  EXPECT_EQ(p.sim.t_end, 25.0);
  SetOption(p, "controller.type", "pid");
  EXPECT_EQ(p.controller.type, ControllerType::kPid);
  SetOption(p, "sim.method", "bdf");
  EXPECT_EQ(p.sim.method, Method::kBdf);
  SetOption(p, "sensor.seed", "18446744073709551615");
  EXPECT_EQ(p.sensor.seed, std::numeric_limits<std::uint64_t>::max());
  SetOption(p, "sensor.noise_file", "some/noise.csv");
  EXPECT_EQ(p.sensor.noise_file, "some/noise.csv");
}

TEST(Options, BadValuesNameTheOptionAndTheRule) {
  auto expect = [](const std::string& name, const std::string& value, const std::vector<std::string>& parts) {
    SCOPED_TRACE(name + "='" + value + "'");
    const std::string message = SetError(name, value);
    EXPECT_EQ(message.rfind(name, 0), 0u) << "the message starts with the option: " << message;
    for (const auto& part : parts) EXPECT_NE(message.find(part), std::string::npos) << message;
  };
  expect("plant.l", "abc", {"must be a number", "'abc'"});
  expect("plant.l", "", {"must be a number"});
  expect("plant.l", "   ", {"must be a number"});
  expect("plant.l", "0.5x", {"must be a number", "'0.5x'"});
  expect("plant.l", "0.5 0.6", {"must be a number"});
  expect("controller.kP", "nan", {"finite", "'nan'"});
  expect("controller.kP", "NaN", {"finite"});
  expect("controller.kP", "inf", {"finite", "'inf'"});
  expect("controller.kP", "-inf", {"finite"});
  expect("controller.kP", "infinity", {"finite"});
  expect("sim.t_end", "1e999", {"finite", "'1e999'"});
  expect("sim.t_end", "-1e999", {"finite"});
  expect("controller.type", "lqr", {"must be one of pid|aismc", "'lqr'"});
  expect("controller.type", "", {"must be one of pid|aismc"});
  expect("controller.type", "PID", {"must be one of pid|aismc"});  // case matters
  expect("mass.friction", "viscous", {"must be one of coulomb|paper"});
  expect("controller.adaptation", "x", {"must be one of gradient|algebraic|none"});
  expect("controller.switching", "tanh", {"must be one of sat|sign"});
  expect("reference.type", "step", {"must be one of constant|cosine"});
  expect("sim.method", "rk4", {"must be one of adams|bdf|dopri5"});
  expect("sensor.seed", "-1", {"non-negative integer", "'-1'"});
  expect("sensor.seed", "1.5", {"non-negative integer"});
  expect("sensor.seed", "abc", {"non-negative integer"});
  expect("sensor.seed", "", {"non-negative integer"});
  expect("sensor.seed", "18446744073709551616", {"2^64"});  // 2^64 does not fit
  expect("no.such", "1", {"unknown option"});
}

TEST(Options, FailedSetLeavesTheValue) {
  Params p;
  EXPECT_THROW(SetOption(p, "plant.l", "abc"), std::invalid_argument);
  EXPECT_EQ(p.plant.l, 0.5);
  EXPECT_THROW(SetOption(p, "controller.type", "lqr"), std::invalid_argument);
  EXPECT_EQ(p.controller.type, ControllerType::kAismc);
}

// A Params whose every field differs from the default, with values that have
// no short decimal form.
Params UnusualParams() {
  Params p;
  p.plant.l = 0.1 + 0.2;  // 0.30000000000000004
  p.plant.J_b = 1.0 / 3.0;
  p.plant.g = 9.80665 * (1.0 + 1e-15);
  p.mass.m = 2.0 / 7.0;
  p.mass.J_m = std::sqrt(2.0);
  p.mass.l_init = -0.1 - 0.2;
  p.mass.v_init = -1e-300 / 3.0;
  p.mass.mu_k = 0.07 + 1e-17 * 3;
  p.mass.mu_s = std::nextafter(0.09, 1.0);
  p.mass.l_max = std::acos(-1.0) / 5.0;
  p.mass.friction = Friction::kPaper;
  p.actuator.u_max = 29.999999999999996;
  p.actuator.effectiveness = 0.9 + 1.0 / 30.0;
  p.actuator.tau = 0.02 / 3.0;
  p.controller.delay_samples = 7;
  p.controller.type = ControllerType::kPid;
  p.controller.sample_time = 0.002 / 3.0;
  p.controller.kP = 250.00000000000003;
  p.controller.kI = std::exp(1.0);
  p.controller.kD = 1e22 / 7.0;
  p.controller.k1 = std::log(10.0);
  p.controller.k2 = 4e-5 / 3.0;
  p.controller.C = std::nextafter(15.0, 0.0);
  p.controller.Gamma = 0.5 + 0.25 / 3.0;
  p.controller.gamma = 1.0 / 9.0;
  p.controller.adaptation = Adaptation::kAlgebraic;
  p.controller.switching = Switching::kSign;
  p.controller.f_hat_init = -2.0 / 3.0;
  p.sensor.noise_std_deg = 0.115 * 1.1;
  p.sensor.rate_noise_std_deg = 0.3 / 7.0;
  p.sensor.seed = 18446744073709551557ULL;
  p.sensor.noise_file = "/some folder/noise file.csv";
  p.reference.type = ReferenceType::kCosine;
  p.reference.value_deg = -5.0 / 3.0;
  p.reference.amplitude_deg = 5.0 / 7.0;
  p.reference.omega = 0.7 + 0.1;
  p.reference.offset_deg = -1.0 / 11.0;
  p.sim.t_end = 10.0 / 3.0;
  p.sim.phi0_deg = -10.0 / 3.0;
  p.sim.phi_dot0 = 0.1 * 3.0;
  // sim.output_dt stays at its default: a sampled run refuses any other (IniRoundTripOfTheOutputGrid).
  p.sim.rtol = 1e-10 / 3.0;
  p.sim.atol = 1e-13 / 7.0;
  p.sim.method = Method::kBdf;
  return p;
}

class TempFolder {
 public:
  TempFolder() {
    std::random_device rd;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    for (int attempt = 0;; ++attempt) {
      path_ = fs::temp_directory_path() /
              ("tra-options-test-" + std::string(info->name()) + "-" + std::to_string(rd()) + std::to_string(rd()));
      if (fs::create_directory(path_)) break;
      if (attempt > 100) throw std::runtime_error("cannot create a temporary folder");
    }
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(Options, IniRoundTripOfTheOutputGrid) {
  // The continuous controller's output grid is echoed and read back exactly; a sampled run echoes none.
  Params p;
  p.controller.sample_time = 0;
  p.sensor.noise_std_deg = 0;
  p.sim.output_dt = 1e-3 / 7.0;
  TempFolder tmp;
  const fs::path file = tmp.path() / "study.ini";
  std::ofstream(file) << ToIni(p);
  EXPECT_EQ(Bits(LoadStudyFile(file.string()).sim.output_dt), Bits(p.sim.output_dt));
  EXPECT_EQ(ToIni(Params{}).find("output_dt"), std::string::npos);
}

TEST(Options, IniRoundTripIsExact) {
  const Params p = UnusualParams();
  const Params defaults;
  for (const auto& name : kModelOptionNames) {
    if (name != "sim.output_dt") {
      EXPECT_NE(Get(p, name), Get(defaults, name)) << name << " is not changed";
    }
  }

  TempFolder tmp;
  const fs::path file = tmp.path() / "study.ini";
  const std::string ini = ToIni(p);
  {
    std::ofstream out(file);
    out << ini;
  }
  const Params q = LoadStudyFile(file.string());
  for (const auto& o : ModelOptions().options()) EXPECT_EQ(o.get(q), o.get(p)) << o.name << "\n" << ini;
  // The text equality above is exact only if get() is; check the doubles too.
  EXPECT_EQ(Bits(q.plant.l), Bits(p.plant.l));
  EXPECT_EQ(Bits(q.mass.v_init), Bits(p.mass.v_init));
  EXPECT_EQ(Bits(q.mass.mu_s), Bits(p.mass.mu_s));
  EXPECT_EQ(Bits(q.controller.C), Bits(p.controller.C));
  EXPECT_EQ(Bits(q.sim.atol), Bits(p.sim.atol));
  EXPECT_EQ(q.sensor.seed, p.sensor.seed);
  EXPECT_EQ(q.sensor.noise_file, p.sensor.noise_file);
  EXPECT_EQ(ResolvedParameters(q), ResolvedParameters(p));

  // The defaults round-trip too (the empty noise file is left out of the INI).
  {
    std::ofstream out(file);
    out << ToIni(defaults);
  }
  EXPECT_EQ(ResolvedParameters(LoadStudyFile(file.string())), ResolvedParameters(defaults));
}

// docs/model.md 7: the realistic actuator's options are left out of the INI echo
// and the resolved parameters at their ideal defaults (so the paper's model
// writes the same outputs as before they existed), and written once set.
TEST(Options, RealisticActuatorOptionsOnlyWhenSet) {
  const Params defaults;
  EXPECT_EQ(defaults.actuator.effectiveness, 1.0);
  EXPECT_EQ(defaults.actuator.tau, 0.0);
  EXPECT_EQ(defaults.controller.delay_samples, 0);
  EXPECT_NO_THROW(defaults.Validate());
  const std::string ini = ToIni(defaults);
  const nlohmann::json j = ResolvedParameters(defaults);
  for (const char* key : {"effectiveness", "tau", "delay_samples"}) {
    EXPECT_EQ(ini.find(std::string("\n") + key + " = "), std::string::npos) << key;
    EXPECT_FALSE(j["actuator"].contains(key) || j["controller"].contains(key)) << key;
  }
  Params p;
  SetOption(p, "actuator.effectiveness", "0.8");
  SetOption(p, "actuator.tau", "0.05");
  SetOption(p, "controller.delay_samples", "2");
  EXPECT_NE(ToIni(p).find("\neffectiveness = 0.8\n"), std::string::npos);
  EXPECT_NE(ToIni(p).find("\ntau = 0.05\n"), std::string::npos);
  EXPECT_NE(ToIni(p).find("\ndelay_samples = 2\n"), std::string::npos);
  EXPECT_EQ(ResolvedParameters(p)["controller"]["delay_samples"], 2);
  EXPECT_EQ(ResolvedParameters(p)["actuator"]["tau"], 0.05);
  EXPECT_NE(SetError("controller.delay_samples", "1.5").find("controller.delay_samples"), std::string::npos);
  SetOption(p, "controller.delay_samples", "-1");
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  SetOption(p, "controller.delay_samples", "0");
  SetOption(p, "actuator.effectiveness", "0");
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  SetOption(p, "actuator.effectiveness", "1");
  SetOption(p, "actuator.tau", "-0.01");
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(Options, IniHasSectionsAndKeys) {
  const std::string ini = ToIni(UnusualParams());
  for (const char* section : {"[plant]", "[mass]", "[actuator]", "[controller]", "[sensor]", "[reference]", "[sim]"})
    EXPECT_NE(ini.find(std::string(section) + "\n"), std::string::npos) << section;
  EXPECT_NE(ini.find("\nl = 0.30000000000000004\n"), std::string::npos) << ini;
  EXPECT_NE(ini.find("\nGamma = "), std::string::npos);
  EXPECT_NE(ini.find("\ngamma = "), std::string::npos);
}

TEST(Options, FormatDoubleRoundTrips) {
  std::vector<double> values = {0.0,
                                -0.0,
                                0.1,
                                0.1 + 0.2,
                                1.0 / 3.0,
                                -2.0 / 3.0,
                                9.81,
                                1e-300,
                                5e-324,  // smallest subnormal
                                std::numeric_limits<double>::min(),
                                std::numeric_limits<double>::max(),
                                -std::numeric_limits<double>::max(),
                                std::nextafter(1.0, 2.0),
                                std::nextafter(1.0, 0.0),
                                123456789012345678.0,
                                0.001 * 1999};
  std::mt19937_64 bits(12345);
  while (values.size() < 10000) {
    const std::uint64_t b = bits();
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  for (double v : values) {
    const std::string text = FormatDouble(v);
    const double back = std::strtod(text.c_str(), nullptr);
    ASSERT_EQ(Bits(back), Bits(v)) << text;
    ASSERT_EQ(Bits(ParseDouble("x", text)), Bits(v)) << text;
  }
  // Shortest form when there is one.
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(0.001), "0.001");
  EXPECT_EQ(FormatDouble(9.81), "9.81");
  EXPECT_EQ(FormatDouble(-5.0), "-5");
  EXPECT_EQ(FormatDouble(0.1 + 0.2), "0.30000000000000004");
}

TEST(Options, ParseLongIsStrict) {
  EXPECT_EQ(ParseLong("n", "42"), 42);
  EXPECT_EQ(ParseLong("n", " -7 "), -7);
  EXPECT_THROW(ParseLong("n", "4.2"), std::invalid_argument);
  EXPECT_THROW(ParseLong("n", ""), std::invalid_argument);
  EXPECT_THROW(ParseLong("n", "99999999999999999999999"), std::invalid_argument);
}

TEST(Options, ResolvedParametersHasEveryOption) {
  const Params p = UnusualParams();
  const nlohmann::json j = ResolvedParameters(p);
  ASSERT_TRUE(j.is_object());
  size_t count = 0;
  for (const auto& [section, keys] : j.items()) {
    ASSERT_TRUE(keys.is_object()) << section;
    count += keys.size();
  }
  // Every option but those echoed only when changed (sim.max_steps at its default).
  size_t echoed = 0;
  for (const auto& o : ModelOptions().options()) echoed += !o.in_json || o.in_json(p);
  EXPECT_EQ(count, echoed);
  for (const auto& o : ModelOptions().options()) {
    SCOPED_TRACE(o.name);
    if (o.in_json && !o.in_json(p)) continue;
    const size_t dot = o.name.find('.');
    const std::string section = o.name.substr(0, dot), key = o.name.substr(dot + 1);
    ASSERT_TRUE(j.contains(section));
    ASSERT_TRUE(j[section].contains(key));
    EXPECT_EQ(j[section][key], o.json(p));
    if (o.choices.empty() && o.name != "sensor.noise_file") {
      EXPECT_TRUE(j[section][key].is_number());
    } else {
      EXPECT_TRUE(j[section][key].is_string());
      EXPECT_EQ(j[section][key].get<std::string>(), o.get(p));
    }
  }
  EXPECT_EQ(j["plant"]["l"].get<double>(), 0.1 + 0.2);
  EXPECT_EQ(j["sensor"]["seed"].get<std::uint64_t>(), p.sensor.seed);
  EXPECT_EQ(j["controller"]["type"], "pid");
  EXPECT_EQ(j["reference"]["type"], "cosine");
}

}  // namespace
}  // namespace tra
