#include "fit/diagnostics.hpp"

#include <cmath>

namespace tra::fit {

double Lag1Autocorrelation(const std::vector<double>& z) {
  const size_t n = z.size();
  if (n < 3) return kUnset;
  double mean = 0;
  for (double v : z) mean += v / static_cast<double>(n);
  double num = 0, den = 0;
  for (size_t i = 0; i < n; ++i) {
    den += (z[i] - mean) * (z[i] - mean);
    if (i + 1 < n) num += (z[i] - mean) * (z[i + 1] - mean);
  }
  return den > 0 ? num / den : kUnset;
}

RunsTest WaldWolfowitz(const std::vector<double>& z) {
  RunsTest t;
  int last = 0;
  for (double v : z) {
    if (v == 0 || std::isnan(v)) continue;
    const int sign = v > 0 ? 1 : -1;
    (sign > 0 ? t.positive : t.negative) += 1;
    if (sign != last) ++t.runs;
    last = sign;
  }
  const double np = static_cast<double>(t.positive), nm = static_cast<double>(t.negative), n = np + nm;
  if (t.positive < 2 || t.negative < 2) return t;
  t.expected = 2 * np * nm / n + 1;
  const double variance = (t.expected - 1) * (t.expected - 2) / (n - 1);
  t.z = (static_cast<double>(t.runs) - t.expected) / std::sqrt(variance);
  t.p_value = std::erfc(std::fabs(t.z) / std::sqrt(2.0));
  return t;
}

std::vector<ColumnDiagnostics> ResidualDiagnostics(const Problem& problem, const std::vector<double>& residuals) {
  std::vector<ColumnDiagnostics> out;
  if (!problem.data) return out;
  const DataSet& d = *problem.data;
  std::vector<std::vector<double>> columns(d.columns.size());
  size_t next = 0;
  for (size_t i = 0; i < d.t.size(); ++i)
    for (size_t c = 0; c < d.columns.size(); ++c)
      if (!std::isnan(d.columns[c].values[i]) && next < residuals.size()) columns[c].push_back(residuals[next++]);
  for (size_t c = 0; c < d.columns.size(); ++c) {
    ColumnDiagnostics diag;
    diag.column = d.columns[c].column->name;
    diag.values = static_cast<long>(columns[c].size());
    diag.lag1_autocorrelation = Lag1Autocorrelation(columns[c]);
    diag.runs = WaldWolfowitz(columns[c]);
    out.push_back(diag);
  }
  return out;
}

}  // namespace tra::fit
