// The options of one simulation (every field of Params), declared once:
// `tra simulate`'s command line and study files, --help, summary.json's
// resolved parameters and every INI echo come from this table.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/option.hpp"
#include "model/params.hpp"

namespace tra {

using ParamsOption = config::Option<Params>;

/// The controllers by their option names (controller.type, optimize.controller): pid, aismc.
const std::vector<std::pair<std::string, ControllerType>>& ControllerChoices();

/// A gain of one controller: option controller.<name>, the controller whose
/// law it enters, and the rule it must meet with that controller (with the
/// other it need only be finite and within the sanity bound of 1e9).
struct ControllerGain {
  std::string name;  ///< "k1", as in docs/model.md
  std::string unit;
  std::string help;
  ControllerType controller;
  double ControllerParams::*field;
  config::Bounds rule;  ///< >= 0 or > 0
};

/// Every gain of both controllers, in the order of the table: kP, kI, kD, k1, k2, C, Gamma, gamma.
const std::vector<ControllerGain>& ControllerGains();

/// Every option of docs/model.md, in section order.
const config::OptionTable<Params>& ModelOptions();

/// The option called `name`, or null.
const ParamsOption* FindOption(const std::string& name);

/// Sets option `name` of `params` from text (parsing only; Params::Validate checks the rules).
/// @throws std::invalid_argument "NAME: unknown option" or "NAME must be ..., is 'TEXT'".
void SetOption(Params& params, const std::string& name, const std::string& value);

/// Every option as used, nested by section: {"plant": {"l": 0.5, ...}, ...}.
nlohmann::json ResolvedParameters(const Params& params);

/// Every option as an INI study file that reads back to `params` exactly
/// (sensor.noise_file only when one is given, reference.phase_deg only when not 0).
std::string ToIni(const Params& params);

}  // namespace tra
