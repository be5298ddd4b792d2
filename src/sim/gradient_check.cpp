#include "sim/gradient_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "base/format.hpp"
#include "model/params_of.hpp"

namespace tra {

const std::vector<std::string>& DifferentiableMetrics() {
  static const std::vector<std::string> names = {"rmse_rad", "rmse_deg", "effort", "tv_u", "max_abs_u",
                                                 "overshoot_pct"};
  return names;
}

double MetricByName(const Metrics& m, const std::string& name) {
  if (name == "rmse_rad") return m.rmse_rad;
  if (name == "rmse_deg") return m.rmse_deg;
  if (name == "effort") return m.effort;
  if (name == "tv_u") return m.tv_u;
  if (name == "max_abs_u") return m.max_abs_u;
  if (name == "overshoot_pct") return m.overshoot_pct ? *m.overshoot_pct : std::numeric_limits<double>::quiet_NaN();
  return std::numeric_limits<double>::quiet_NaN();
}

namespace {

struct Side {
  SimResult result;
  std::vector<TrajectoryRow> rows;
  std::vector<MassEvent> kinks;  // continuous mode: the clamp's and the sat's transitions (kind kStick unused)
  std::vector<std::string> kink_kinds;
};

// A run at option id = value. In continuous mode the run with
// derivatives (its rows the plain run's where Sensitivity::plain_values) also gives the kinks of the
// law, so that a change of their sequence is seen too.
Side RunAt(Simulator& sim, Params p, int id, double value, bool with_rows, const std::vector<NoiseSample>* noise) {
  *NumericField(p, id) = value;
  p.sim.sensitivity.clear();
  Side side;
  RowObserver keep;
  if (with_rows) keep = [&side](const TrajectoryRow& r) { side.rows.push_back(r); };
  if (p.continuous()) {
    Sensitivity sens;
    side.result = sim.Differentiate(p, {DifferentiableOptions()[static_cast<size_t>(id)]}, sens, keep, {}, noise);
    for (const auto& e : sens.event_time) {
      if (e.kind != "clamp" && e.kind != "sat") continue;
      side.kinks.push_back({e.t, EventKind::kStick});
      side.kink_kinds.push_back(e.kind);
    }
  } else {
    side.result = sim.Run(p, keep, noise);
  }
  return side;
}

// "ok", or the first difference of the two event sequences.
std::string CompareEvents(const std::vector<MassEvent>& minus, const std::vector<MassEvent>& plus) {
  const size_t n = std::min(minus.size(), plus.size());
  for (size_t i = 0; i < n; ++i) {
    if (minus[i].kind == plus[i].kind) continue;
    return std::string("the event sequence changes within the step: event ") + std::to_string(i) + " is " +
           EventName(minus[i].kind) + " at t = " + General(minus[i].t, 17) + " at p - h and " + EventName(plus[i].kind) +
           " at t = " + General(plus[i].t, 17) + " at p + h";
  }
  if (minus.size() == plus.size()) return "ok";
  const bool more_minus = minus.size() > plus.size();
  const MassEvent& extra = more_minus ? minus[n] : plus[n];
  return std::string("the event sequence changes within the step: ") + EventName(extra.kind) + " at t = " +
         General(extra.t, 17) + " happens at p " + (more_minus ? "- h" : "+ h") + " only";
}

}  // namespace

CentralDifferenceResult CentralDifference(Simulator& sim, const Params& p, const std::string& option, double h,
                                          bool with_rows, const std::vector<NoiseSample>* noise) {
  const auto& names = DifferentiableOptions();
  const auto it = std::find(names.begin(), names.end(), option);
  if (it == names.end()) throw std::invalid_argument("CentralDifference: " + option + " is not differentiable");
  const int id = static_cast<int>(it - names.begin());
  Params base = p;
  const double x = *NumericField(base, id);
  const Side minus = RunAt(sim, p, id, x - h, with_rows, noise);
  const Side plus = RunAt(sim, p, id, x + h, with_rows, noise);
  CentralDifferenceResult out;
  if (!minus.result.ok() || !plus.result.ok()) {
    out.status = "a run of the difference failed: " + (minus.result.ok() ? plus.result.message : minus.result.message);
    return out;
  }
  out.status = CompareEvents(minus.result.events, plus.result.events);
  if (out.ok() && minus.kink_kinds != plus.kink_kinds) {
    const size_t n = std::min(minus.kinks.size(), plus.kinks.size());
    size_t i = 0;
    while (i < n && minus.kink_kinds[i] == plus.kink_kinds[i]) ++i;
    const bool at_minus = i < minus.kinks.size();
    out.status = "the kinks of the law change within the step: kink " + std::to_string(i + 1) + " at t = " +
                 General(at_minus ? minus.kinks[i].t : plus.kinks[i].t, 17) + " (" +
                 (at_minus ? minus.kink_kinds[i] : plus.kink_kinds[i]) + ") differs between p - h and p + h";
  }
  for (const std::string& m : DifferentiableMetrics())
    out.metrics[m] = (MetricByName(plus.result.metrics, m) - MetricByName(minus.result.metrics, m)) / (2 * h);
  if (with_rows) {
    const size_t n = std::min(minus.rows.size(), plus.rows.size());
    out.rows.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const TrajectoryRow& a = minus.rows[k];
      const TrajectoryRow& b = plus.rows[k];
      const double va[kTangentColumns] = {a.phi, a.phi_dot, a.l_m, a.l_m_dot, a.u_cmd, a.u, a.s, a.f_hat};
      const double vb[kTangentColumns] = {b.phi, b.phi_dot, b.l_m, b.l_m_dot, b.u_cmd, b.u, b.s, b.f_hat};
      for (int c = 0; c < kTangentColumns; ++c) out.rows[k][static_cast<size_t>(c)] = (vb[c] - va[c]) / (2 * h);
    }
  }
  return out;
}

}  // namespace tra
