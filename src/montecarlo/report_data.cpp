// The pass over runs.csv behind the report's figures and its authority
// table, and the nominal runs.
#include <algorithm>
#include <cmath>

#include "montecarlo/accumulate.hpp"
#include "montecarlo/report_parts.hpp"
#include "montecarlo/sampler.hpp"

namespace tra::montecarlo {
namespace {

// 60 fixed bins for the paired RMSE difference with summary statistics `d`:
// the 5-95 % range widened by twice its width on each side, within [min, max].
PassData::Histogram DifferenceHistogram(const MetricSummary& d) {
  PassData::Histogram h;
  const double p5 = d.p5, p95 = d.p95;
  const double mn = d.min ? d.min->value : 0, mx = d.max ? d.max->value : 1;
  const double spread = std::isfinite(p95 - p5) && p95 > p5 ? p95 - p5 : std::fmax(1e-9, std::fabs(mx - mn));
  h.lo = std::fmax(mn, p5 - 2 * spread);
  h.hi = std::fmin(mx, p95 + 2 * spread);
  if (!(h.hi > h.lo)) {
    h.lo = mn - 0.5 * std::fmax(1e-9, std::fabs(mn));
    h.hi = mx + 0.5 * std::fmax(1e-9, std::fabs(mx));
  }
  h.counts.assign(60, 0);
  return h;
}

void AddToHistogram(PassData::Histogram& h, double d) {
  const double f = (d - h.lo) / (h.hi - h.lo);
  long bin = static_cast<long>(std::floor(f * static_cast<double>(h.counts.size())));
  if (d < h.lo) ++h.below;
  if (d > h.hi) ++h.above;
  bin = std::max(0L, std::min(bin, static_cast<long>(h.counts.size()) - 1));
  ++h.counts[static_cast<size_t>(bin)];
}

// One run's authority ratio `ratio` and outcomes into the authority bins and
// (every stride-th run) the subsample.
void AddAuthority(const Study& study, const RunRecord& r, double ratio, PassData& data) {
  const size_t nc = study.mc.controllers.size();
  const size_t b = AuthorityBin(ratio);
  bool lost_any = false;
  for (size_t c = 0; c < nc; ++c) {
    const Outcome& o = r.outcomes[c];
    if (!o.ok()) continue;
    ++data.authority[b].completed[c];
    const bool lost = LostControl(study, o);
    data.authority[b].lost[c] += lost;
    lost_any = lost_any || lost;
    data.authority[b].failed[c] += FailureBits(study, o) != 0;
  }
  data.lost_any += lost_any;
  data.lost_any_above += lost_any && ratio > 1;
  if (r.run % data.stride == 0) {
    data.ratio.push_back(ratio);
    for (size_t c = 0; c < nc; ++c)
      data.departure[c].push_back(r.outcomes[c].ok() ? r.outcomes[c].metrics[kDepartureDeg] : kNaN);
  }
}

// One run's RMSE into the sketches, the paired histograms and (every
// stride-th run, if input_index >= 0) the input subsample.
void AddRmse(const Study& study, const RunRecord& r, int input_index, PassData& data) {
  const size_t nc = study.mc.controllers.size();
  for (size_t c = 0; c < nc; ++c) {
    if (!r.outcomes[c].ok()) {
      ++data.faults[c];
      continue;
    }
    for (size_t m = 0; m < kMetricCount; ++m)
      if (std::isfinite(r.outcomes[c].metrics[m])) data.metric[c][m].Add(r.outcomes[c].metrics[m]);
  }
  for (size_t p = 0; p < data.diff.size(); ++p) {
    const Outcome& a = r.outcomes[0];
    const Outcome& b = r.outcomes[p + 1];
    if (!a.ok() || !b.ok()) continue;
    const double d = b.metrics[kRmseDeg] - a.metrics[kRmseDeg];
    if (std::isfinite(d)) AddToHistogram(data.diff[p], d);
  }
  if (input_index >= 0 && r.run % data.stride == 0) {
    const auto i = static_cast<size_t>(input_index);
    data.x.push_back(study.inputs[i].NumericValue(r.inputs[i]));
    for (size_t c = 0; c < nc; ++c)
      data.y[c].push_back(r.outcomes[c].ok() ? r.outcomes[c].metrics[kRmseDeg] : kNaN);
  }
}

}  // namespace

PassData CollectPass(const Study& study, const std::string& runs_csv, const StudySummary& summary, int input_index) {
  PassData data;
  const size_t nc = study.mc.controllers.size();
  data.metric.assign(nc, std::vector<QuantileSketch>(kMetricCount, QuantileSketch(kMetricSketchAlpha)));
  data.faults.assign(nc, 0);
  for (const PairSummary& pair : summary.paired) data.diff.push_back(DifferenceHistogram(pair.metrics[kRmseDeg]));
  data.stride = std::max<std::uint64_t>(1, (study.mc.runs + 2999) / 3000);
  data.y.resize(nc);
  data.departure.resize(nc);
  data.authority.assign(kAuthorityBins, {std::vector<std::uint64_t>(nc), std::vector<std::uint64_t>(nc),
                                         std::vector<std::uint64_t>(nc)});
  data.nominal_ratio = AuthorityRatio(study.base);
  const Sampler sampler = StudySampler(study);
  ReadRunsCsv(runs_csv, study, study.mc.runs, [&](const RunRecord& r) {
    // A sample whose values the model refuses (a fault, status
    // invalid_parameters) has no parameters and so no ratio: it is left out
    // of the authority bins, as it is out of every metric.
    std::vector<std::string> texts;
    double ratio = kNaN;
    try {
      ratio = AuthorityRatio(SampleParams(study, sampler, r.run, texts));
    } catch (const std::invalid_argument&) {
    }
    if (std::isfinite(ratio)) AddAuthority(study, r, ratio, data);
    AddRmse(study, r, input_index, data);
  });
  return data;
}

std::vector<Outcome> NominalOutcomes(const Study& study) {
  Simulator simulator;
  std::vector<Outcome> out;
  for (ControllerType c : study.mc.controllers)
    out.push_back(SimulateParams(WithController(study.base, c), study.mc.loss_window, simulator, {}));
  return out;
}

}  // namespace tra::montecarlo
