#include "optimize/setup.hpp"

#include <filesystem>
#include <map>

#include "base/errors.hpp"
#include "base/number.hpp"
#include "io/noise_file.hpp"
#include "io/study.hpp"
#include "io/study_requirements.hpp"
#include "model/options.hpp"
#include "model/params_of.hpp"

namespace fs = std::filesystem;

namespace tra::optimize {

void CheckRanks(const OptimizeOptions& options, int ranks) {
  if (ranks > 1 && options.max_time > 0)
    throw UsageError("optimize.max_time = " + FormatDouble(options.max_time) +
                     " cannot be used under mpirun (the ranks would stop at different evaluations): "
                     "set optimize.max_evals instead");
}

Setup MakeSetup(const config::Settings& invocation, const OptimizeOptions& options, const Params& study,
                const std::vector<std::string>& default_scenarios) {
  Setup s;
  s.options = options;
  invocation.Check([&] {
    s.options.Validate();
    RefuseSensitivity(study, "tra optimize and tra pareto");
  });
  s.study = study;
  s.study_file = invocation.study_file;
  for (const config::Setting& setting : invocation.command_line)
    if (FindOption(setting.key)) s.model_overrides.emplace_back(setting.key, setting.value);
  const std::vector<std::string>& files = s.options.scenarios.empty() ? default_scenarios : s.options.scenarios;
  for (const auto& f : files) s.scenario_files.push_back(fs::path(f).lexically_normal().string());
  return s;
}

std::shared_ptr<const RobustSet> LoadRobustSet(const OptimizeOptions& options) {
  auto set = std::make_shared<RobustSet>();
  set->file = options.uncertain;
  montecarlo::Study study;
  try {
    study = montecarlo::ReadStudy(options.uncertain);
  } catch (const UsageError& e) {
    throw UsageError(std::string("optimize.uncertain: ") + e.what());
  }
  if (study.inputs.empty())
    throw UsageError("optimize.uncertain: " + options.uncertain + " has no [uncertain] section (nothing to sample)");
  set->inputs = study.inputs;
  set->sampling = options.uncertain_sampling;
  set->seed = static_cast<std::uint64_t>(options.uncertain_seed);
  set->fail_if = AsUsage("optimize.fail_if", [&] { return montecarlo::ParseRequirements(options.fail_if); });
  return set;
}

Problem LoadProblem(const Setup& setup, std::optional<ControllerType> controller,
                    std::optional<std::vector<std::string>> params, std::vector<std::string>* notes) {
  OptimizeOptions options = setup.options;
  if (controller) options.controller = *controller;
  if (params) options.params = *params;
  std::vector<Scenario> scenarios;
  std::map<std::string, int> names;
  for (const auto& file : setup.scenario_files) {
    Scenario sc;
    sc.file = file;
    try {
      // The ensemble method by default (dopri5, as tra montecarlo; cross-checked
      // against CVODE by optimize.crosscheck); a scenario file's or the command
      // line's sim.method wins.
      Params ensemble;
      ensemble.sim.method = montecarlo::kEnsembleMethod;
      sc.params = LoadStudyFile(file, ensemble);
      for (const auto& [key, value] : setup.model_overrides) SetOption(sc.params, key, value);
    } catch (const UsageError& e) {
      throw UsageError(std::string("optimize.scenarios: ") + e.what());
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("optimize.scenarios: ") + e.what());
    }
    if (notes) {
      const Params defaults;
      Params tuned = setup.study;
      for (const auto& o : ModelOptions().options()) {
        if (o.name.rfind("controller.", 0) != 0 || o.name == "controller.type") continue;
        const std::string here = o.get(sc.params), def = o.get(defaults), used = o.get(tuned);
        if (here != def && here != used)
          notes->push_back(file + " sets " + o.name + " = " + here + ", but the tuned controller's is " + used +
                           " (the study's [controller] replaces the scenario's)");
      }
    }
    std::string stem = fs::path(file).stem().string();
    if (stem.empty()) stem = "scenario";
    const int count = ++names[stem];
    sc.name = count == 1 ? stem : stem + "_" + std::to_string(count);
    scenarios.push_back(std::move(sc));
  }
  try {
    Problem problem = BuildProblem(options, setup.study, std::move(scenarios));
    if (!options.uncertain.empty()) {
      problem.robust = LoadRobustSet(options);
      problem.draws = options.uncertain_samples;
    }
    for (auto& sc : problem.scenarios) {
      if (!sc.params.continuous() && !sc.params.sensor.noise_file.empty())
        sc.noise = std::make_shared<const std::vector<NoiseSample>>(
            ReadNoiseFile(sc.params.sensor.noise_file, sc.params.GridIntervals() + 1));
    }
    return problem;
  } catch (const UsageError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

namespace {

// The requirements the options' max_violation / min_robustness name, in the study's order.
// @throws UsageError naming the key when NAME is not one of the study's requirements.
requirements::StudyRequirements ConstrainedRequirements(const OptimizeOptions& o,
                                                        const requirements::StudyRequirements& study) {
  for (const auto* limits : {&o.max_violation, &o.min_robustness})
    for (const auto& [name, value] : *limits)
      requirements::Find(study,
                         std::string(limits == &o.max_violation ? "optimize.max_violation." : "optimize.min_robustness.") +
                             name,
                         name);
  requirements::StudyRequirements out;
  for (const auto& r : study)
    if (o.max_violation.count(r.name()) || o.min_robustness.count(r.name())) out.push_back(r);
  return out;
}

}  // namespace

Study PrepareStudy(const config::Settings& invocation, const OptimizeOptions& options, const Params& study,
                   const std::vector<std::string>& default_scenarios,
                   const requirements::StudyRequirements& requirements) {
  Study c;
  c.setup = MakeSetup(invocation, options, study, default_scenarios);
  c.setup.requirements = requirements;
  const requirements::StudyRequirements constrained = ConstrainedRequirements(c.setup.options, requirements);
  c.problem = LoadProblem(c.setup, std::nullopt, std::nullopt, &c.notes);
  c.problem.requirements = constrained;
  if (c.setup.options.max_abs_u) {
    bool binds = false;
    for (const auto& sc : c.problem.scenarios) binds = binds || *c.setup.options.max_abs_u < sc.params.actuator.u_max;
    if (!binds)
      c.notes.push_back("optimize.max_abs_u = " + FormatDouble(*c.setup.options.max_abs_u) +
                        " is not below actuator.u_max in any scenario: the applied u never exceeds u_max, so this "
                        "constraint cannot bind (optimize.max_saturated_fraction limits saturation)");
  }
  c.spec = AsUsage("", [&] { return MakeObjectiveSpec(c.setup.options, c.problem); });
  c.plan = AsUsage("", [&] { return PlanStages(c.setup.options, !c.spec.constraints.empty()); });
  const std::string gradient = GradientAlgorithmOf(c.plan);
  if (!gradient.empty() && !constrained.empty())
    throw UsageError(
        std::string(c.setup.options.max_violation.empty() ? "optimize.min_robustness" : "optimize.max_violation") +
        ": the gradient algorithm " + gradient + " cannot take a requirement constraint (the fraction of samples "
        "violating a requirement is a step function of the gains, and the robustness rho is not differentiated); "
        "use a derivative-free algorithm that takes constraints, e.g. --optimize.algorithm=LN_COBYLA");
  return c;
}

}  // namespace tra::optimize
