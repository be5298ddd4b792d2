// The [optimize] and [pareto] options: defaults validate, every rule names
// its option, and the resolved section written into optimize.ini reads back
// to the same options through the same Program_options parsing.
#include "optimize/options.hpp"

#include "model/options.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli/command_line.hpp"
#include "optimize/gains.hpp"

namespace tra::optimize {
namespace {

std::string MessageOf(const OptimizeOptions& o) {
  try {
    o.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(OptimizeOptions, DefaultsValidate) {
  EXPECT_NO_THROW(OptimizeOptions{}.Validate());
  EXPECT_NO_THROW(ParetoOptions{}.Validate());
  const OptimizeOptions o;
  EXPECT_EQ(o.algorithm, "LN_BOBYQA");
  EXPECT_EQ(o.seeds, 4);
  EXPECT_EQ(o.xtol_rel, 1e-4);
  EXPECT_EQ(ParetoOptions{}.points, 15);
  EXPECT_EQ(o.w_tv, 0.1) << "the measured default (docs/commands.md: Choosing w_tv): the default optimum must not chatter";
  EXPECT_FALSE(o.max_tv_u.has_value());
  EXPECT_EQ(o.widen_bounds, 1.0) << "widening is asked for, not done by default";
}

TEST(OptimizeOptions, EachRuleNamesItsOption) {
  OptimizeOptions o;
  o.seeds = 0;
  EXPECT_EQ(MessageOf(o), "optimize.seeds must be >= 1, is 0");
  o = {};
  o.w_rmse = 0;
  o.w_tv = 0;
  EXPECT_NE(MessageOf(o).find("are all 0"), std::string::npos);
  o = {};
  o.lower["k1"] = 5;
  o.upper["k1"] = 4;
  EXPECT_EQ(MessageOf(o), "optimize.lower.k1 = 5 is above optimize.upper.k1 = 4");
  o = {};
  o.params = {"k1", "k1"};
  EXPECT_EQ(MessageOf(o), "optimize.params: 'k1' is listed twice");
  o = {};
  o.max_saturated_fraction = 1.5;
  EXPECT_EQ(MessageOf(o), "optimize.max_saturated_fraction must be < 1 (or none), is 1.5");
  o.max_saturated_fraction = -0.5;
  EXPECT_EQ(MessageOf(o), "optimize.max_saturated_fraction must be >= 0 (or none), is -0.5");
  o = {};
  o.penalty = 0;
  EXPECT_NE(MessageOf(o).find("optimize.penalty"), std::string::npos);
  o = {};
  o.max_evals = 0;
  o.xtol_rel = 0;
  EXPECT_NE(MessageOf(o).find("would never stop"), std::string::npos);
  ParetoOptions p;
  p.controllers = {"pid", "lqr"};
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(OptimizeOptions, TheResolvedSectionReadsBackToTheSameOptions) {
  // Every option away from its default (but max_overshoot_pct, left unset),
  // so that one the section leaves out reads back as its default and differs.
  OptimizeOptions o;
  o.controller = ControllerType::kPid;
  o.uncertain_sampling = montecarlo::Sampling::kLhs;
  o.params = {"kP", "kD"};
  o.scenarios = {"/studies/a.ini", "/studies/b.ini"};  // absolute: a file's relative ones are taken beside it
  o.seeds = 3;
  o.w_rmse = 0.75;
  o.w_effort = 0.125;
  o.w_tv = 0.5;
  o.statistic = Statistic::kMeanStd;
  o.std_k = 1.5;
  o.normalize = Normalization::kSet;
  o.max_saturated_fraction = 0.25;
  o.max_abs_u = 25;
  o.max_mean_effort = 4000.5;
  o.constraint_tol = 1e-7;
  o.algorithm = "LN_COBYLA";
  o.local_algorithm = "LN_SBPLX";
  o.polish = false;
  o.max_evals = 321;
  o.max_time = 12.5;
  o.xtol_rel = 1e-5;
  o.xtol_abs = 1e-9;
  o.ftol_rel = 1e-8;
  o.ftol_abs = 1e-10;
  o.polish_max_evals = 77;
  o.polish_step = 0.1;
  o.population = 40;
  o.nlopt_seed = 7;
  o.threads = 2;
  o.penalty = 500;
  o.max_tv_u = 9000.5;
  o.chatter_ratio = 3.5;
  o.bound_tol = 0.02;
  o.widen_bounds = 1.5;
  o.widen_rounds = 4;
  o.lower["kP"] = 10;
  o.upper["kD"] = 300.5;
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("tra_options_test_" + std::to_string(::getpid()) + ".ini");
  {
    std::ofstream out(file);
    out << OptimizeTable().Ini(o);
  }
  OptimizeOptions back;
  config::TableGroup<OptimizeOptions> group(OptimizeTable(), back);
  cli::Invocation inv = cli::ParseArgs({file.string()}, {}, {&group});
  inv.Load({&group});
  std::filesystem::remove(file);
  EXPECT_EQ(back.params, (std::vector<std::string>{"kP", "kD"}));
  EXPECT_EQ(back.scenarios, (std::vector<std::string>{"/studies/a.ini", "/studies/b.ini"}));
  EXPECT_EQ(back.seeds, 3);
  EXPECT_EQ(back.w_rmse, 0.75);
  EXPECT_EQ(back.w_effort, 0.125);
  EXPECT_EQ(back.w_tv, 0.5);
  EXPECT_EQ(back.statistic, Statistic::kMeanStd);
  EXPECT_EQ(back.std_k, 1.5);
  EXPECT_EQ(back.normalize, Normalization::kSet);
  EXPECT_EQ(back.controller, ControllerType::kPid);
  EXPECT_EQ(back.uncertain_sampling, montecarlo::Sampling::kLhs);
  EXPECT_FALSE(back.max_overshoot_pct.has_value());
  EXPECT_EQ(back.max_saturated_fraction, std::optional<double>(0.25));
  EXPECT_EQ(back.max_abs_u, std::optional<double>(25));
  EXPECT_EQ(back.max_mean_effort, std::optional<double>(4000.5));
  EXPECT_EQ(back.constraint_tol, 1e-7);
  EXPECT_EQ(back.algorithm, "LN_COBYLA");
  EXPECT_EQ(back.local_algorithm, "LN_SBPLX");
  EXPECT_FALSE(back.polish);
  EXPECT_EQ(back.max_evals, 321);
  EXPECT_EQ(back.max_time, 12.5);
  EXPECT_EQ(back.xtol_rel, 1e-5);
  EXPECT_EQ(back.xtol_abs, 1e-9);
  EXPECT_EQ(back.ftol_rel, 1e-8);
  EXPECT_EQ(back.ftol_abs, 1e-10);
  EXPECT_EQ(back.polish_max_evals, 77);
  EXPECT_EQ(back.polish_step, 0.1);
  EXPECT_EQ(back.population, 40);
  EXPECT_EQ(back.nlopt_seed, 7);
  EXPECT_EQ(back.threads, 2);
  EXPECT_EQ(back.penalty, 500.0);
  EXPECT_EQ(back.max_tv_u, std::optional<double>(9000.5));
  EXPECT_EQ(back.chatter_ratio, 3.5);
  EXPECT_EQ(back.bound_tol, 0.02);
  EXPECT_EQ(back.widen_bounds, 1.5);
  EXPECT_EQ(back.widen_rounds, 4);
  EXPECT_EQ(back.lower, (std::map<std::string, double>{{"kP", 10.0}}));
  EXPECT_EQ(back.upper, (std::map<std::string, double>{{"kD", 300.5}}));
  // The section of what was read is the section written.
  EXPECT_EQ(OptimizeTable().Ini(back), OptimizeTable().Ini(o));
}

// optimize.controller, optimize.uncertain_sampling and pareto.trade are
// choices of the one list each (the model's controllers, the Monte Carlo's
// samplings): --help shows it, a word outside it is refused naming it.
TEST(OptimizeOptions, ChoicesComeFromTheOneListOfEach) {
  const auto* controller = OptimizeTable().Find("optimize.controller");
  const auto* sampling = OptimizeTable().Find("optimize.uncertain_sampling");
  const auto* trade = ParetoTable().Find("pareto.trade");
  ASSERT_TRUE(controller && sampling && trade);
  EXPECT_EQ(controller->choices, ModelOptions().Find("controller.type")->choices);
  EXPECT_EQ(controller->choices, "pid|aismc");
  EXPECT_EQ(sampling->choices, "random|lhs|sobol");
  EXPECT_EQ(trade->choices, "effort|tv_u");
  OptimizeOptions o;
  controller->set(o, "aismc");
  EXPECT_EQ(o.controller, ControllerType::kAismc);
  EXPECT_EQ(controller->get(o), "aismc");
  controller->set(o, " ");
  EXPECT_FALSE(o.controller.has_value()) << "empty: the study's controller.type";
  EXPECT_EQ(controller->get(o), "");
  try {
    controller->set(o, "lqr");
    FAIL() << "took lqr";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("optimize.controller must be one of pid|aismc"), std::string::npos) << e.what();
  }
  for (const auto& [name, value] : montecarlo::SamplingChoices()) {
    sampling->set(o, name);
    EXPECT_EQ(o.uncertain_sampling, value);
  }
  EXPECT_THROW(sampling->set(o, "halton"), std::invalid_argument);
  ParetoOptions p;
  trade->set(p, "tv_u");
  EXPECT_EQ(p.trade, Trade::kTvU);
  EXPECT_EQ(TradeName(p.trade), "tv_u");
  EXPECT_THROW(trade->set(p, "overshoot"), std::invalid_argument);
}

// A gain's rule with its own controller is stated once, in the model's table
// (its --help rule), and enforced from there: Gamma > 0 with the AISMC only.
TEST(Gains, TheRuleOfAGainIsTheTablesAndHoldsWithItsControllerOnly) {
  EXPECT_EQ(ModelOptions().Find("controller.Gamma")->rule, "> 0 with controller.type=aismc, <= 1e9");
  EXPECT_EQ(ModelOptions().Find("controller.kD")->rule, ">= 0 with controller.type=pid, <= 1e9");
  Params p;
  p.controller.type = ControllerType::kAismc;
  p.controller.Gamma = 0;
  try {
    ModelOptions().Check(p);
    FAIL() << "Gamma = 0 with the AISMC";
  } catch (const config::InvalidOption& e) {
    EXPECT_EQ(std::string(e.what()), "controller.Gamma must be > 0, is 0");
    EXPECT_EQ(e.option(), "controller.Gamma");
  }
  p.controller.type = ControllerType::kPid;
  EXPECT_NO_THROW(p.Validate()) << "a gain of the other controller need only be finite";
  p.controller.kI = -1;
  EXPECT_THROW(p.Validate(), config::InvalidOption);
}

// The gains an optimisation varies are the model's: the same names, units
// and controllers, in the table's order.
TEST(Gains, NamesUnitsAndControllersAreTheModelsOwn) {
  ASSERT_EQ(Gains().size(), ControllerGains().size());
  for (size_t i = 0; i < Gains().size(); ++i) {
    const auto* o = ModelOptions().Find("controller." + Gains()[i].name);
    ASSERT_NE(o, nullptr) << Gains()[i].name;
    EXPECT_EQ(Gains()[i].unit, o->unit);
    EXPECT_EQ(Gains()[i].controller, ControllerGains()[i].controller);
  }
}

TEST(Gains, DefaultBoundsHoldThePaperGainsAndLieInTheValidDomain) {
  const Params paper;
  for (const auto& g : Gains()) {
    EXPECT_LT(g.lower, g.upper) << g.name;
    Params p = paper;
    p.controller.type = g.controller;
    const double start = GetGain(g, p.controller);
    EXPECT_LE(g.lower, start) << g.name;
    EXPECT_GE(g.upper, start) << g.name;
    for (double v : {g.lower, g.upper}) {
      SetGain(g, p.controller, v);
      EXPECT_NO_THROW(p.Validate()) << g.name << " = " << v;
    }
  }
}

TEST(Gains, ActiveGainsFollowTheControllerSettings) {
  ControllerParams c;
  c.type = ControllerType::kAismc;
  auto names = [](const std::vector<const GainSpec*>& gains) {
    std::string out;
    for (const auto* g : gains) out += g->name + " ";
    return out;
  };
  EXPECT_EQ(names(ActiveGains(c)), "k1 k2 C Gamma gamma ");
  c.switching = Switching::kSign;
  c.adaptation = Adaptation::kNone;
  EXPECT_EQ(names(ActiveGains(c)), "k1 k2 C ");
  c.type = ControllerType::kPid;
  EXPECT_EQ(names(ActiveGains(c)), "kP kI kD ");
  EXPECT_EQ(GainNames(ControllerType::kAismc), "k1, k2, C, Gamma, gamma");
}

}  // namespace
}  // namespace tra::optimize
