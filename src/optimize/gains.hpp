// The controller gains an optimisation can vary: their option names, the
// controller each belongs to, units and default bounds, and whether a gain
// acts on the control law under the study's other controller settings.
#pragma once

#include <string>
#include <vector>

#include "model/params.hpp"

namespace tra::optimize {

/// One gain: option `controller.<name>`, bounds `optimize.lower.<name>` and
/// `optimize.upper.<name>`.
struct GainSpec {
  std::string name;                  ///< "k1", as in docs/model.md and the options
  ControllerType controller;         ///< the controller whose law it enters
  double ControllerParams::*field;   ///< where it lives in Params::controller
  std::string unit;
  double lower;                      ///< default lower bound
  double upper;                      ///< default upper bound
  std::string why;                   ///< the reasoning behind the default bounds (documentation in the gain table)
};

/// Every gain of both controllers: kP, kI, kD, k1, k2, C, Gamma, gamma.
const std::vector<GainSpec>& Gains();

/// The gain called `name`, or null.
const GainSpec* FindGain(const std::string& name);

/// The gains of `type`, comma-separated: "kP, kI, kD" or "k1, k2, C, Gamma, gamma".
std::string GainNames(ControllerType type);

/// Empty when `gain` enters the law of `c.type` with c's other settings;
/// otherwise why it does not (e.g. Gamma with switching = sign).
std::string InactiveReason(const GainSpec& gain, const ControllerParams& c);

/// The gains that act on the law of `c.type` with c's settings, in the order of Gains().
std::vector<const GainSpec*> ActiveGains(const ControllerParams& c);

inline double GetGain(const GainSpec& gain, const ControllerParams& c) { return c.*(gain.field); }
inline void SetGain(const GainSpec& gain, ControllerParams& c, double value) { c.*(gain.field) = value; }

}  // namespace tra::optimize
