// Params::Validate (src/model/params.cpp): every rule of the model's option
// table and the rules between fields, with their exact messages.
#include "model/params.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/options.hpp"

namespace tra {
namespace {

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// ---- Params::Validate: the rules and their exact messages -------------------

// `args` as --key=value model options, set on the defaults.
Params With(const std::vector<std::string>& args) {
  Params p;
  for (const std::string& a : args) {
    const size_t eq = a.find('=');
    SetOption(p, a.substr(2, eq - 2), a.substr(eq + 1));
  }
  return p;
}

// The message Validate() throws for the study given by `args`, or a failure.
std::string ValidateMessage(const std::vector<std::string>& args) {
  const Params p = With(args);
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "validated";
  return "";
}

// The names written into outputs (cross-checks, the benchmark's CSV) are the option's own values.
TEST(MethodName, IsTheValueSimMethodReads) {
  for (Method m : {Method::kAdams, Method::kBdf, Method::kDopri5}) {
    Params p;
    p.sim.method = m == Method::kAdams ? Method::kDopri5 : Method::kAdams;
    SetOption(p, "sim.method", MethodName(m));
    EXPECT_EQ(p.sim.method, m) << MethodName(m);
  }
}

TEST(ParamsValidate, PositiveNeeded) {
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.Gamma=-0.5"}), "controller.Gamma must be > 0, is -0.5"));
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.Gamma=0"}), "controller.Gamma must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--plant.l=0"}), "plant.l must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--plant.g=-9.81"}), "plant.g must be > 0, is -9.81"));
  EXPECT_TRUE(Contains(ValidateMessage({"--mass.J_m=0"}), "mass.J_m must be > 0, is 0"));
  EXPECT_TRUE(Contains(ValidateMessage({"--mass.l_max=-0.5"}), "mass.l_max must be >= 0.0001, is -0.5"));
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
  EXPECT_NO_THROW(
      With({"--controller.sample_time=0", "--sensor.noise_std_deg=0"}).Validate());
}

TEST(ParamsValidate, SignSwitchingWithTheContinuousController) {
  const std::string m =
      ValidateMessage({"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--controller.switching=sign"});
  EXPECT_TRUE(Contains(m, "controller.switching must be sat with the continuous controller")) << m;
  // Sign switching is fine when sampled, and irrelevant for the PID.
  EXPECT_NO_THROW(With({"--controller.switching=sign"}).Validate());
  EXPECT_NO_THROW(With({"--controller.sample_time=0", "--sensor.noise_std_deg=0",
                                  "--controller.switching=sign", "--controller.type=pid"}).Validate());
}

// docs/model.md 7: a delay of whole samples has no meaning without samples.
TEST(ParamsValidate, DelayWithTheContinuousController) {
  const std::string m =
      ValidateMessage({"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--controller.delay_samples=1"});
  EXPECT_TRUE(Contains(m, "controller.delay_samples must be 0 with the continuous controller")) << m;
  EXPECT_TRUE(Contains(m, "is 1")) << m;
  EXPECT_NO_THROW(With({"--controller.delay_samples=3"}).Validate());
  // The lag and the effectiveness are fine in continuous mode.
  EXPECT_NO_THROW(With({"--controller.sample_time=0", "--sensor.noise_std_deg=0", "--actuator.tau=0.02",
                        "--actuator.effectiveness=0.5"})
                      .Validate());
}

TEST(ParamsValidate, StaticFrictionBelowKineticWithCoulomb) {
  const std::string m = ValidateMessage({"--mass.mu_s=0.05", "--mass.mu_k=0.08"});
  EXPECT_TRUE(Contains(m, "mass.mu_s must be >= mass.mu_k = 0.08 with mass.friction=coulomb")) << m;
  EXPECT_TRUE(Contains(m, "is 0.05")) << m;
  // The literal paper law has no static friction: allowed there.
  EXPECT_NO_THROW(
      With({"--mass.mu_s=0.05", "--mass.mu_k=0.08", "--mass.friction=paper"}).Validate());
}

TEST(ParamsValidate, InitialPositionWithinTheStops) {
  std::string m = ValidateMessage({"--mass.l_init=-0.6"});
  EXPECT_TRUE(Contains(m, "mass.l_init must lie within the end stops, |l_init| <= mass.l_max = 0.5, is -0.6")) << m;
  m = ValidateMessage({"--mass.l_init=0.3", "--mass.l_max=0.2"});
  EXPECT_TRUE(Contains(m, "mass.l_init must lie within the end stops, |l_init| <= mass.l_max = 0.2, is 0.3")) << m;
  // At the stop is allowed, moving outward from it is not.
  EXPECT_NO_THROW(With({"--mass.l_init=0.5"}).Validate());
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

TEST(ParamsValidate, EveryNumberHasASanityBound) {
  // Values that ran for ever or gave an "ok" run with meaningless metrics.
  EXPECT_TRUE(Contains(ValidateMessage({"--mass.l_max=1e-290", "--mass.l_init=0"}),
                       "mass.l_max must be >= 0.0001, is 1e-290"));
  EXPECT_TRUE(Contains(ValidateMessage({"--sim.atol=1e300"}), "sim.atol must be < 0.01, is 1e+300"));
  EXPECT_TRUE(Contains(ValidateMessage({"--reference.amplitude_deg=1e300"}),
                       "reference.amplitude_deg must be <= 1000, is 1e+300"));
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.kP=1e300"}), "controller.kP must be <= 1000000000, is 1e+300"));
  EXPECT_TRUE(Contains(ValidateMessage({"--sim.max_steps=10"}), "sim.max_steps must be >= 1000, is 10"));
  // Every real option of the table has an upper and a lower bound.
  for (const auto& o : ModelOptions().options()) {
    if (!o.choices.empty() || o.name == "sensor.seed" || o.name == "sensor.noise_file") continue;
    // mass.l_init's rule is |l_init| <= mass.l_max (Params::Validate).
    EXPECT_TRUE(!o.rule.empty() || o.name == "mass.l_init") << o.name << " has no rule";
    Params p;
    EXPECT_THROW(
        {
          SetOption(p, o.name, "1e300");
          p.Validate();
        },
        std::invalid_argument)
        << o.name << " takes 1e300";
  }
}

TEST(ParamsValidate, TheContinuousModeRefusesABoundaryLayerThinnerThanItsRule) {
  const std::vector<std::string> continuous = {"--controller.sample_time=0", "--sensor.noise_std_deg=0"};
  auto with = [&](const std::string& gamma) {
    std::vector<std::string> args = continuous;
    args.push_back("--controller.Gamma=" + gamma);
    return args;
  };
  // C = 15: Gamma / C >= 1e-4 s needs Gamma >= 0.0015.
  EXPECT_TRUE(Contains(ValidateMessage(with("1e-5")),
                       "controller.Gamma must be >= 0.0001 s x controller.C = 0.0015 with the continuous controller"));
  EXPECT_NO_THROW(With(with("0.0015")).Validate());
  EXPECT_NO_THROW(With({"--controller.Gamma=1e-5"}).Validate());  // sampled: the layer may be as thin as wanted
  std::vector<std::string> no_switching = with("1e-5");
  no_switching.push_back("--controller.C=0");
  EXPECT_NO_THROW(With(no_switching).Validate());  // no switching term, no layer
}

TEST(ParamsValidate, ASampleTimeThatGivesTooManySamplesNamesItself) {
  // 10 s / 1e-20 s = 1e21 samples: beyond a long, where the count itself would overflow.
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.sample_time=1e-20"}),
                       "controller.sample_time must give at most 1e8 grid intervals over sim.t_end = 10 (at least "
                       "1e-07 s), is 1e-20"));
  EXPECT_TRUE(Contains(ValidateMessage({"--controller.sample_time=0", "--sensor.noise_std_deg=0",
                                        "--sim.output_dt=1e-12"}),
                       "sim.output_dt must give at most 1e8 grid intervals"));
  EXPECT_NO_THROW(With({"--controller.sample_time=1e-7"}).Validate());
}

TEST(ParamsValidate, AnOutputGridIsRefusedWithTheSampledController) {
  EXPECT_TRUE(Contains(ValidateMessage({"--sim.output_dt=0.01"}),
                       "sim.output_dt must be left at its default with the sampled controller"));
  EXPECT_NO_THROW(With({"--sim.output_dt=0.01", "--controller.sample_time=0", "--sensor.noise_std_deg=0"}).Validate());
}

}  // namespace
}  // namespace tra
