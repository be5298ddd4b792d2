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

SensitivityWriter::SensitivityWriter(const std::string& dir, const std::vector<std::string>& options)
    : dir_(dir), n_(options.size()), file_(dir + "/sensitivity.csv") {
  std::string header = "t";
  for (const auto& o : options)
    for (const char* c : kTangentColumnNames) header += std::string(",d") + c + "/d" + o;
  std::fputs(header.c_str(), file_.get());
  std::fputc('\n', file_.get());
}

void SensitivityWriter::Write(double t, const double* d, bool valid) {
  std::fprintf(file_.get(), "%.17g", t);
  for (size_t i = 0; i < n_ * kTangentColumns; ++i) {
    if (valid) {
      std::fprintf(file_.get(), ",%.17g", d[i]);
    } else {
      std::fputc(',', file_.get());
    }
  }
  std::fputc('\n', file_.get());
}

void SensitivityWriter::Commit() { file_.Commit(); }
void SensitivityWriter::CommitPartial() { file_.Commit(dir_ + "/sensitivity.partial.csv"); }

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

void AddSensitivityJson(nlohmann::json& j, const Sensitivity& sens) {
  j["gradient_status"] = sens.Status();
  nlohmann::json gradient = nlohmann::json::object();
  for (const auto& [metric, d] : sens.gradient) {
    nlohmann::json per = nlohmann::json::object();
    for (size_t i = 0; i < sens.options.size() && i < d.size(); ++i) per[sens.options[i]] = Number(d[i]);
    gradient[metric] = per;
  }
  j["gradient"] = gradient;
  j["gradient_metric_status"] = sens.metric_status;
  if (sens.obstruction.found())
    j["gradient_obstruction"] = {{"t", sens.obstruction.t}, {"kind", sens.obstruction.kind},
                                 {"reason", sens.obstruction.reason}};
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : sens.event_time) {
    nlohmann::json dt = nlohmann::json::object();
    for (size_t i = 0; i < sens.options.size() && i < e.dt.size(); ++i) dt[sens.options[i]] = Number(e.dt[i]);
    events.push_back({{"t", e.t}, {"kind", e.kind}, {"dt", dt}});
  }
  j["gradient_events"] = events;
  j["gradient_plain_values"] = sens.plain_values;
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
