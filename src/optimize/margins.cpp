#include "optimize/margins.hpp"

#include <cmath>
#include <exception>

#include "base/number.hpp"
#include "base/format.hpp"
#include "linear/analysis.hpp"
#include "linear/output.hpp"

namespace tra::optimize {

DesignMargins MarginsOf(const Problem& problem, long scenario, const std::vector<double>& x) {
  DesignMargins m;
  try {
    const Params p = problem.SampleParams(scenario * problem.PerScenario(), x);
    const linear::OperatingPoint op = linear::FindOperatingPoint(p);
    const linear::LinearResult r = linear::AnalyseAt(p, op);
    m.linearised = true;
    m.t_op = op.t;
    m.phi_op_deg = RadToDeg(op.phi);
    m.stable = r.stable;
    m.gain_margin_db = r.margins.upper_gain_margin_db;
    m.lower_gain_margin_db = r.margins.lower_gain_margin_db;
    if (const auto eta = linear::StableEffectiveness(p, r)) {
      m.effectiveness_lower = eta->lower;
      m.effectiveness_upper = eta->upper;
    }
    m.phase_margin_deg = r.margins.phase_margin_deg;
    m.delay_margin_s = r.margins.delay_margin_s;
    m.peak_sensitivity = r.margins.peak_sensitivity;
  } catch (const std::exception& e) {  // not linearisable there, or the simulation to it failed
    m.linearised = false;
    m.reason = e.what();
  }
  return m;
}

std::string MarginsText(const DesignMargins& m) {
  if (!m.linearised) return std::string("no linearisation (") + m.reason + ")";
  if (!m.stable) return std::string("UNSTABLE");
  auto opt = [](const std::optional<double>& v, const char* unit) {
    return v ? Significant(*v, 3) + unit : std::string("none");
  };
  std::string text = "GM " + opt(m.gain_margin_db, " dB") + ", lower GM " + opt(m.lower_gain_margin_db, " dB") +
                     ", PM " + opt(m.phase_margin_deg, " deg") + ", DM " + opt(m.delay_margin_s, " s") + ", Ms " +
                     Significant(m.peak_sensitivity, 3);
  if (m.effectiveness_lower)
    text += ", stable for effectiveness in " + linear::EffectivenessRangeText({*m.effectiveness_lower, *m.effectiveness_upper}, 3) +
            (m.ConditionallyStable() ? " (CONDITIONALLY STABLE)" : "");
  return text;
}

std::vector<DesignMargins> AllMargins(const Problem& problem, const std::vector<double>& x) {
  std::vector<DesignMargins> out;
  for (long s = 0; s < static_cast<long>(problem.scenarios.size()); ++s) out.push_back(MarginsOf(problem, s, x));
  return out;
}

nlohmann::json MarginsJson(const Problem& problem, const std::vector<DesignMargins>& margins) {
  nlohmann::json out = nlohmann::json::array();
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  for (size_t s = 0; s < margins.size(); ++s) {
    const DesignMargins& m = margins[s];
    nlohmann::json j = {{"scenario", problem.scenarios[s].name}, {"linearised", m.linearised}};
    if (!m.linearised) {
      j["reason"] = m.reason;
    } else {
      j["t_op"] = m.t_op;
      j["phi_op_deg"] = m.phi_op_deg;
      j["stable"] = m.stable;
      j["gain_margin_db"] = opt(m.gain_margin_db);
      j["lower_gain_margin_db"] = opt(m.lower_gain_margin_db);
      j["stable_effectiveness"] =
          m.effectiveness_lower
              ? nlohmann::json{{"lower", *m.effectiveness_lower},
                               {"upper", std::isfinite(*m.effectiveness_upper) ? nlohmann::json(*m.effectiveness_upper)
                                                                                : nlohmann::json(nullptr)}}
              : nlohmann::json(nullptr);
      j["conditionally_stable"] = m.ConditionallyStable();
      j["phase_margin_deg"] = opt(m.phase_margin_deg);
      j["delay_margin_s"] = opt(m.delay_margin_s);
      j["peak_sensitivity"] = m.peak_sensitivity;
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace tra::optimize
