#include "report/markdown.hpp"

#include "report/analysis.hpp"
#include "report/format.hpp"
#include "report/reproduce.hpp"

namespace tra::report {

std::string ReportMarkdown(const ReportData& data) {
  std::string md = "# draft\n\n";
  for (int c = 0; c < kCaseCount; ++c) {
    for (int k = 0; k < kControllerCount; ++k) {
      const Run& r = data.Paper(c, k);
      md += CaseName(c) + " " + ControllerName(k) + " rmse " + Sig(r.result.metrics.rmse_deg, 4) + " window " +
            Sig(r.window.rmse_deg, 4) + " maxe " + Sig(r.window.max_abs_e_deg, 4) + " at " +
            Sig(r.window.t_max_abs_e, 4) + " LB " + Sig(RadToDeg(RmseLowerBound(r.params)), 4) + " TVpred " +
            Sig(NoiseTotalVariation(r.params), 4) + " tv " + Sig(r.result.metrics.tv_u, 4) + " fhat_end " +
            Sig(r.rows.back().f_hat, 4) + " fr_end " + Sig(r.rows.back().f_r, 4) + "\n";
    }
  }
  for (size_t i = 0; i < data.readings.size(); ++i) {
    md += data.readings[i].id;
    for (int c = 0; c < kCaseCount; ++c)
      for (int k = 0; k < kControllerCount; ++k) {
        const Run* r = data.reading_runs[i][c][k];
        md += " " + (r ? Sig(r->result.metrics.rmse_deg, 4) + "/" + Sig(r->window.rmse_deg, 4) +
                             (r->result.metrics.overshoot_pct ? " os " + Sig(*r->result.metrics.overshoot_pct, 3) : "")
                       : std::string("-"));
      }
    md += "\n";
  }
  auto poles = PidPoles(data.Paper(0, 0).params);
  for (auto p : poles) md += "pid pole " + Sig(p.real(), 4) + " " + Sig(p.imag(), 4) + "\n";
  for (auto p : SurfacePoles(data.Paper(0, 1).params)) md += "surf pole " + Sig(p.real(), 4) + "\n";
  return md;
}

}  // namespace tra::report
