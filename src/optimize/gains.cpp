#include "optimize/gains.hpp"

#include <stdexcept>

#include "model/options.hpp"

namespace tra::optimize {

namespace {

// The default bounds of a gain and the reasoning behind them.
struct DefaultBounds {
  const char* name;
  double lower, upper;
  const char* why;
};

}  // namespace

const std::vector<GainSpec>& Gains() {
  // Default bounds: wide enough to hold every reasonable tuning of this plant
  // (u_max = 30 rad/s^2 with l = 0.5 m; 0.115 deg = 2e-3 rad of angle noise at
  // 1 kHz), narrow enough that a global search does not waste its budget on
  // loops that saturate all the time or amplify the noise to the limit.
  static const DefaultBounds bounds[] = {
      {"kP", 0.0, 2000.0, "8x the paper's 250; at 2000 the angle noise alone moves u by 4 rad/s^2 per sample"},
      {"kI", 0.0, 2000.0, "40x the paper's 50; the integral has to cancel a disturbance of up to 12 rad/s^2"},
      {"kD", 0.0, 500.0, "3.6x the paper's 140; the rate comes from a gyro, so kD does not amplify the angle noise"},
      {"k1", 0.1, 100.0, "must be > 0; 100 puts the surface's fast root near 100 rad/s, a tenth of the sample rate"},
      {"k2", 0.1, 1000.0, "must be > 0; the surface polynomial s^2 + k1 s + k2 then has roots up to ~30 rad/s"},
      {"C", 0.0, 100.0, "C/l = 200 rad/s^2 at the top is 6.7x u_max: larger switching gains only saturate"},
      {"Gamma", 0.001, 10.0, "must be > 0; 1e-3 is below the noise level of s (k1 x 2e-3 rad), i.e. sign switching"},
      {"gamma", 0.0, 500.0, "with C/Gamma = 30 the estimator loop s^2 + (C/Gamma) s + gamma is critically damped at 225"},
  };
  // The gains themselves (name, controller, field, unit) are the model's (src/model/options.cpp).
  static const std::vector<GainSpec> gains = [] {
    std::vector<GainSpec> out;
    for (const ControllerGain& g : ControllerGains()) {
      const DefaultBounds* b = nullptr;
      for (const auto& d : bounds)
        if (g.name == d.name) b = &d;
      if (!b) throw std::logic_error("optimize/gains.cpp: no default bounds for the gain controller." + g.name);
      out.push_back({g.name, g.controller, g.field, g.unit, b->lower, b->upper, b->why});
    }
    return out;
  }();
  return gains;
}

const GainSpec* FindGain(const std::string& name) {
  for (const auto& g : Gains())
    if (g.name == name) return &g;
  return nullptr;
}


std::string GainNames(ControllerType type) {
  std::string out;
  for (const auto& g : Gains())
    if (g.controller == type) out += (out.empty() ? "" : ", ") + g.name;
  return out;
}

std::string InactiveReason(const GainSpec& gain, const ControllerParams& c) {
  if (gain.controller != c.type)
    return gain.name + " is a gain of the " + ControllerName(gain.controller) + " controller, the optimised one is " +
           std::string(ControllerName(c.type));
  if (gain.name == "Gamma" && c.switching == Switching::kSign)
    return "Gamma has no effect with controller.switching = sign";
  if (gain.name == "gamma" && c.adaptation != Adaptation::kGradient)
    return "gamma has no effect with controller.adaptation = " +
           std::string(c.adaptation == Adaptation::kNone ? "none" : "algebraic");
  return "";
}

std::vector<const GainSpec*> ActiveGains(const ControllerParams& c) {
  std::vector<const GainSpec*> out;
  for (const auto& g : Gains())
    if (InactiveReason(g, c).empty()) out.push_back(&g);
  return out;
}

}  // namespace tra::optimize
