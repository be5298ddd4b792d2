#include "optimize/setup.hpp"

#include <filesystem>
#include <map>

#include "io/noise_file.hpp"
#include "io/options.hpp"

namespace fs = std::filesystem;

namespace tra::optimize {

std::vector<std::pair<std::string, std::string>> ModelOverrides(const std::vector<std::string>& args) {
  std::vector<std::pair<std::string, std::string>> out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() < 3 || a.compare(0, 2, "--") != 0) continue;
    const size_t eq = a.find('=');
    const std::string name = a.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    if (!FindOption(name)) continue;
    if (eq != std::string::npos)
      out.emplace_back(name, a.substr(eq + 1));
    else if (i + 1 < args.size())
      out.emplace_back(name, args[++i]);
  }
  return out;
}

Setup MakeSetup(const StudyArgs& study, const std::vector<std::string>& args,
                const std::vector<std::string>& default_scenarios) {
  Setup s;
  try {
    s.options = ReadOptimizeOptions(study.command);
  } catch (const UsageError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  s.study = study.params;
  s.study_file = study.study_file;
  s.model_overrides = ModelOverrides(args);
  bool on_command_line = false;
  for (const auto& a : args) on_command_line = on_command_line || a.rfind("--optimize.scenarios", 0) == 0;
  const std::vector<std::string>& files = s.options.scenarios.empty() ? default_scenarios : s.options.scenarios;
  for (const auto& f : files) {
    fs::path p(f);
    if (p.is_relative() && !s.options.scenarios.empty() && !on_command_line && !s.study_file.empty())
      p = fs::path(s.study_file).parent_path() / p;
    s.scenario_files.push_back(p.lexically_normal().string());
  }
  return s;
}

Problem LoadProblem(const Setup& setup, std::optional<ControllerType> controller,
                    std::optional<std::vector<std::string>> params, std::vector<std::string>* notes) {
  OptimizeOptions options = setup.options;
  if (controller) options.controller = *controller == ControllerType::kPid ? "pid" : "aismc";
  if (params) options.params = *params;
  std::vector<Scenario> scenarios;
  std::map<std::string, int> names;
  for (const auto& file : setup.scenario_files) {
    Scenario sc;
    sc.file = file;
    try {
      sc.params = LoadStudyFile(file);
      for (const auto& [key, value] : setup.model_overrides) SetOption(sc.params, key, value);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("optimize.scenarios: ") + e.what());
    }
    if (notes) {
      const Params defaults;
      Params tuned = setup.study;
      for (const auto& o : SimulateOptions()) {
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

}  // namespace tra::optimize
