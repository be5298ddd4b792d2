#include "optimize/problem.hpp"

#include <cmath>
#include <stdexcept>

#include "model/options.hpp"
#include "model/params_of.hpp"

namespace tra::optimize {

std::uint64_t Problem::SeedOf(long sample) const {
  return scenarios[static_cast<size_t>(ScenarioOf(sample))].params.sensor.seed + seed_offset +
         static_cast<std::uint64_t>(sample % seeds);
}

Params Problem::SampleParams(long sample, const std::vector<double>& x) const {
  Params p = scenarios[static_cast<size_t>(ScenarioOf(sample))].params;
  p.sensor.seed = SeedOf(sample);
  for (size_t i = 0; i < gains.size(); ++i) SetGain(*gains[i], p.controller, x[i]);
  return p;
}

std::vector<std::string> Problem::GainNameList() const {
  std::vector<std::string> names;
  for (const auto* g : gains) names.push_back(g->name);
  return names;
}

std::string BoundSideName(BoundSide side) {
  return side == BoundSide::kLower ? "lower" : side == BoundSide::kUpper ? "upper" : "";
}

BoundSide AtBound(double x, double lower, double upper, double tol) {
  const double reach = tol * (upper - lower);
  if (x - lower <= reach) return BoundSide::kLower;
  if (upper - x <= reach) return BoundSide::kUpper;
  return BoundSide::kNone;
}

std::vector<BoundSide> AtBounds(const std::vector<double>& lower, const std::vector<double>& upper,
                                const std::vector<double>& x, double tol) {
  std::vector<BoundSide> out(x.size(), BoundSide::kNone);
  for (size_t i = 0; i < x.size(); ++i) out[i] = AtBound(x[i], lower[i], upper[i], tol);
  return out;
}

bool IsValidGainValue(const Problem& problem, size_t i, double value) {
  if (!std::isfinite(value) || problem.scenarios.empty()) return false;
  Params probe = problem.scenarios.front().params;
  SetGain(*problem.gains[i], probe.controller, value);
  try {
    probe.Validate();
  } catch (const std::invalid_argument&) {
    return false;
  }
  return true;
}

ControllerType SelectedController(const OptimizeOptions& options, const Params& study) {
  return options.controller.value_or(study.controller.type);
}

Problem BuildProblem(const OptimizeOptions& options, const Params& study, std::vector<Scenario> scenarios) {
  Problem problem;
  problem.controller = SelectedController(options, study);
  ControllerParams controller = study.controller;
  controller.type = problem.controller;

  if (options.params.empty()) {
    problem.gains = ActiveGains(controller);
  } else {
    for (const auto& name : options.params) {
      const GainSpec* g = FindGain(name);
      if (!g)
        throw std::invalid_argument("optimize.params: unknown gain '" + name + "' (gains of " +
                                    ControllerName(problem.controller) + ": " + GainNames(problem.controller) + ")");
      const std::string why = InactiveReason(*g, controller);
      if (!why.empty()) throw std::invalid_argument("optimize.params: " + why);
      problem.gains.push_back(g);
    }
  }
  if (problem.gains.empty()) throw std::invalid_argument("optimize.params: no gain to optimise");

  // Bounds: the given ones, else the defaults; a bound of a gain of the other
  // controller is allowed (a study may hold both) but one of an optimised
  // gain must be usable.
  for (const auto& bounds : {&options.lower, &options.upper})
    for (const auto& [gain, value] : *bounds)
      if (!FindGain(gain))
        throw std::invalid_argument(std::string("optimize.") + (bounds == &options.lower ? "lower." : "upper.") + gain +
                                    ": unknown gain '" + gain + "'");
  // The scenarios first: a rule a scenario breaks (a model option of the
  // command line, say) is named as such, not as a gain bound's.
  if (scenarios.empty()) throw std::invalid_argument("optimize.scenarios: no scenario");
  for (auto& s : scenarios) {
    s.params.controller = controller;
    try {
      s.params.Validate();
      RefuseSensitivity(s.params, "tra optimize and tra pareto");  // a scenario file's own [sim]
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("optimize.scenarios: " + s.file + " (with the command line's model options and the study's [controller]): " + e.what());
    }
  }
  for (const auto* g : problem.gains) {
    auto lo = options.lower.find(g->name);
    auto hi = options.upper.find(g->name);
    const double lower = lo != options.lower.end() ? lo->second : g->lower;
    const double upper = hi != options.upper.end() ? hi->second : g->upper;
    const std::string lname = "optimize.lower." + g->name, uname = "optimize.upper." + g->name;
    if (!std::isfinite(lower)) throw std::invalid_argument(lname + " must be finite");
    if (!std::isfinite(upper)) throw std::invalid_argument(uname + " must be finite");
    if (lower > upper)
      throw std::invalid_argument(lname + " = " + FormatDouble(lower) + " is above " + uname + " = " +
                                  FormatDouble(upper) + (lo == options.lower.end() || hi == options.upper.end()
                                                             ? std::string(" (a default; set both bounds)")
                                                             : std::string()));
    const double start = GetGain(*g, controller);
    if (start < lower || start > upper)
      throw std::invalid_argument("the start controller." + g->name + " = " + FormatDouble(start) +
                                  " lies outside the bounds [" + lname + " = " + FormatDouble(lower) + ", " + uname +
                                  " = " + FormatDouble(upper) + "]: widen the bounds or change the study's gain");
    // The box must lie in the gain's valid domain (each rule is on one gain,
    // so checking both ends is enough).
    for (const auto& [name, value] : {std::pair<std::string, double>{lname, lower}, {uname, upper}}) {
      Params probe = scenarios.empty() ? study : scenarios.front().params;
      probe.controller = controller;
      SetGain(*g, probe.controller, value);
      try {
        probe.Validate();
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(name + " = " + FormatDouble(value) + " is not a valid gain: " + e.what());
      }
    }
    problem.lower.push_back(lower);
    problem.upper.push_back(upper);
    problem.start.push_back(start);
  }

  problem.scenarios = std::move(scenarios);
  problem.seeds = options.seeds;
  return problem;
}

}  // namespace tra::optimize
