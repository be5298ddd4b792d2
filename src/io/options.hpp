// The single list of simulate options: name, unit, default, help, and how
// each reads and writes its field of Params. The command line, the INI study
// files, --help and summary.json's resolved parameters all come from here.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/params.hpp"

namespace tra {

struct OptionSpec {
  std::string name;     ///< dotted name, e.g. "controller.Gamma" (INI: [controller] Gamma = ...)
  std::string unit;     ///< e.g. "rad/s", "-" for none
  std::string help;
  std::string choices;  ///< for enumerations: "pid|aismc"; empty otherwise
  std::function<void(Params&, const std::string&)> set;  ///< throws std::invalid_argument
  std::function<std::string(const Params&)> get;         ///< the value as text, round-trips exactly
  std::function<nlohmann::json(const Params&)> json;     ///< the value as JSON (number or string)
};

/// Every option of MODEL.md, in section order.
const std::vector<OptionSpec>& SimulateOptions();

/// The spec of `name`, or null.
const OptionSpec* FindOption(const std::string& name);

/// Sets option `name` of `params` from text.
/// @throws std::invalid_argument "NAME: RULE" for an unknown name or a bad value.
void SetOption(Params& params, const std::string& name, const std::string& value);

/// Every option as used, nested by section: {"plant": {"l": 0.5, ...}, ...}.
nlohmann::json ResolvedParameters(const Params& params);

/// Every option as an INI study file that reads back to `params` exactly.
std::string ToIni(const Params& params);

/// Strict text-to-number conversions used by the options; `what` names the
/// option in the message.
double ParseDouble(const std::string& what, const std::string& text);
long ParseLong(const std::string& what, const std::string& text);

/// Shortest text that reads back to the same double ("%.17g" if need be).
std::string FormatDouble(double v);

}  // namespace tra
