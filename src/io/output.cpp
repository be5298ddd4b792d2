#include "io/output.hpp"

#include <cmath>

#include "model/options.hpp"

namespace tra {

TrajectoryWriter::TrajectoryWriter(const std::string& dir) : dir_(dir), file_(dir + "/trajectory.csv") {
  std::fputs(kTrajectoryHeader, file_.get());
  std::fputc('\n', file_.get());
}

void TrajectoryWriter::Write(const TrajectoryRow& r) {
  std::fprintf(file_.get(), "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", r.t,
               r.phi, r.phi_dot, r.l_m, r.l_m_dot, r.phi_ref, r.phi_meas, r.u_cmd, r.u, r.s, r.f_hat, r.f_r,
               r.mass_mode);
}

void TrajectoryWriter::Commit() { file_.Commit(); }
void TrajectoryWriter::CommitPartial() { file_.Commit(dir_ + "/trajectory.partial.csv"); }

namespace {
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json Optional(const std::optional<double>& v) { return v ? Number(*v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json MetricsJson(const Metrics& m) {
  return {{"rmse_rad", Number(m.rmse_rad)},
          {"rmse_deg", Number(m.rmse_deg)},
          {"effort", Number(m.effort)},
          {"tv_u", Number(m.tv_u)},
          {"max_abs_u", Number(m.max_abs_u)},
          {"saturated_fraction", Number(m.saturated_fraction)},
          {"overshoot_pct", Optional(m.overshoot_pct)},
          {"settling_time", Optional(m.settling_time)},
          {"settled", m.settled ? nlohmann::json(*m.settled) : nlohmann::json(nullptr)}};
}

nlohmann::json SummaryJson(const Params& params, const SimResult& result) {
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : result.events) events.push_back({{"t", e.t}, {"kind", EventName(e.kind)}});
  nlohmann::json j;
  j["status"] = StatusName(result.status);
  j["message"] = result.message;
  j["t_fail"] = Number(result.t_fail);
  j["rows"] = result.rows;
  j["metrics"] = MetricsJson(result.metrics);
  j["parameters"] = ResolvedParameters(params);
  j["events"] = events;
  j["solver"] = {{"steps", result.stats.steps},
                 {"rhs_evals", result.stats.rhs_evals},
                 {"root_evals", result.stats.root_evals},
                 {"reinits", result.stats.reinits},
                 {"err_test_fails", result.stats.err_test_fails},
                 {"nonlin_conv_fails", result.stats.nonlin_conv_fails}};
  return j;
}

}  // namespace tra
