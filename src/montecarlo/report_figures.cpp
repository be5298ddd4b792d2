// The figures of a Monte Carlo report: drawn by gnuplot from the typed
// summary, the pass over runs.csv, envelope.csv and the worst runs
// re-simulated, each with its caption.
#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/number.hpp"
#include "base/format.hpp"
#include "base/input_file.hpp"
#include "io/csv.hpp"
#include "model/options.hpp"
#include "model/plant.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/exceedance.hpp"
#include "montecarlo/report_parts.hpp"
#include "montecarlo/sampler.hpp"
#include "plot/figure.hpp"
#include "plot/gnuplot.hpp"

namespace tra::montecarlo {
namespace {

using plot::DataBlock;
using plot::GnuplotQuote;

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

// The rows of a CSV file the study wrote (envelope.csv), after its header.
// @throws UsageError naming the file and line of a malformed row.
std::vector<std::vector<std::string>> ReadCsvRows(const std::string& path) {
  InputFile in(path, "CSV file of the study");
  std::vector<std::vector<std::string>> rows;
  std::string line;
  in.ReadLine(line);  // header
  while (in.ReadLine(line)) {
    try {
      rows.push_back(SplitCsvLine(line));
    } catch (const std::runtime_error& e) {
      throw UsageError(path + ":" + std::to_string(in.line_number()) + ": " + e.what());
    }
  }
  return rows;
}

// A worst run re-simulated: every controller's trajectory on that sample,
// one row per 10 ms.
struct WorstTrajectory {
  std::uint64_t run = 0;
  std::vector<std::vector<std::string>> rows;  // t, phi_ref_deg, then per controller phi_deg, u, l_m
};

// Run `worst` of controller c re-simulated with every controller. It must
// complete again with the RMSE runs.csv recorded: a worst run that does not
// reproduce is an error, not a figure.
// @throws SimulationFailure naming the run, the controller and what differs.
WorstTrajectory Resimulate(const Study& study, size_t c, const WorstRun& worst) {
  const std::uint64_t run = worst.run;
  const Sampler sampler = StudySampler(study);
  Simulator simulator;
  const size_t nc = study.mc.controllers.size();
  std::vector<std::vector<TrajectoryRow>> kept(nc);
  const double step = study.base.GridStep();
  const long every = std::max(1L, std::lround(0.01 / step));
  std::vector<long> counters(nc, 0);
  const RowTap tap = [&](size_t k, const TrajectoryRow& row) {
    if (counters[k]++ % every == 0) kept[k].push_back(row);
  };
  const RunRecord record = SimulateSample(study, sampler, run, simulator, {}, &tap, nullptr);
  const Outcome& out = record.outcomes[c];
  const std::string what = "the report's re-simulation of run " + std::to_string(run) + " (" +
                           ControllerName(study.mc.controllers[c]) + ", a worst run of runs.csv)";
  if (!out.ok())
    throw SimulationFailure(what + " did not complete: " + StatusName(out.status) + ": " + out.message);
  if (!(out.metrics[kRmseDeg] == worst.rmse_deg))
    throw SimulationFailure(what + " gives rmse_deg " + FormatDouble(out.metrics[kRmseDeg]) + ", runs.csv holds " +
                            FormatDouble(worst.rmse_deg) + ": the study folder does not match its study.ini");
  WorstTrajectory w;
  w.run = run;
  size_t n = 0;
  for (const auto& k : kept) n = std::max(n, k.size());
  for (size_t i = 0; i < n; ++i) {
    std::vector<std::string> row;
    const TrajectoryRow* any = nullptr;
    for (const auto& k : kept)
      if (i < k.size()) any = &k[i];
    row.push_back(General(any->t, 7, ""));
    row.push_back(General(RadToDeg(any->phi_ref), 7, ""));
    for (const auto& k : kept) {
      if (i < k.size()) {
        row.push_back(General(RadToDeg(k[i].phi), 7, ""));
        row.push_back(General(k[i].u, 7, ""));
        row.push_back(General(k[i].l_m, 7, ""));
      } else {
        row.insert(row.end(), {"", "", ""});
      }
    }
    w.rows.push_back(row);
  }
  return w;
}

// The metrics shown as exceedance curves: those of the requirements, then the usual ones.
std::vector<int> CurveMetrics(const Study& study) {
  std::vector<int> metrics;
  auto add = [&](int m) {
    if (std::find(metrics.begin(), metrics.end(), m) == metrics.end()) metrics.push_back(m);
  };
  for (const Requirement& r : study.mc.fail_if) add(r.metric);
  for (int m : {kRmseDeg, kMaxAbsEDeg, kFinalAbsEDeg, kDepartureDeg, kEffort, kTvU}) add(m);
  return metrics;
}

// A figure of the report and its caption.
struct ReportFigure {
  plot::FigureSpec spec;
  std::string caption;
  FigureSection section;
};

// A figure of this report: PNG (report.html embeds it) and SVG, 1000 x 600,
// 11 pt, with a grid and its title.
plot::FigureSpec ReportFigureSpec(const std::string& stem, const std::string& title) {
  plot::FigureSpec f;
  f.stem = stem;
  f.height = 600;
  f.font_size = 11;
  f.formats = plot::Formats::kPngAndSvg;
  f.body = "set grid\nset title " + GnuplotQuote(title) + " noenhanced\n";
  return f;
}

// Appends one curve to a plot command ("plot A" then ", B").
void AddCurve(std::string& plot, const std::string& curve) { plot += (plot.empty() ? "plot " : ", ") + curve; }

// Data block NAME of the points (xs[i], ys[i]) with a finite ys[i]; false
// (and nothing added) if there are none.
bool AddPoints(plot::FigureSpec& f, const std::string& name, const std::vector<double>& xs,
               const std::vector<double>& ys) {
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < xs.size(); ++i)
    if (std::isfinite(ys[i])) rows.push_back({General(xs[i], 7, ""), General(ys[i], 7, "")});
  if (rows.empty()) return false;
  f.data += DataBlock(name, rows);
  return true;
}

// The scatter plots' note on a subsampled run set.
std::string Shown(const PassData& pass) {
  return pass.stride > 1 ? " (one run in " + std::to_string(pass.stride) + " shown)" : "";
}

// The exceedance curve of controller c's metric m as rows x, p, lo, hi
// (probabilities below 1 / (2 n) drawn at 1 / (2 n) for the log scale).
std::vector<std::vector<std::string>> ExceedanceRows(const ReportContext& x, size_t c, int m) {
  const auto curve = ExceedanceCurve(x.pass.metric[c][static_cast<size_t>(m)], x.pass.faults[c]);
  std::vector<std::vector<std::string>> rows;
  if (curve.empty()) return rows;
  const double floor = 0.5 / static_cast<double>(curve.front().above);
  for (const auto& point : curve)
    rows.push_back({General(point.x, 7, ""), General(std::fmax(point.p, floor), 7, ""),
                    General(std::fmax(point.lo, floor), 7, ""), General(std::fmax(point.hi, floor), 7, "")});
  return rows;
}

void ExceedanceFigure(const ReportContext& x, int m, std::vector<ReportFigure>& figures) {
  const std::string metric = MetricName(m);
  plot::FigureSpec f = ReportFigureSpec("exceedance_" + metric, "Exceedance P(" + metric + " > x) per controller");
  std::string plot, marks;
  double lo = INFINITY, hi = -INFINITY;
  for (size_t c = 0; c < x.nc; ++c) {
    const auto rows = ExceedanceRows(x, c, m);
    if (rows.empty()) continue;
    lo = std::fmin(lo, std::stod(rows.front()[0]));
    hi = std::fmax(hi, std::stod(rows.back()[0]));
    const std::string name = "ex" + std::to_string(c), colour = kColours[c % 6];
    f.data += DataBlock(name, rows);
    AddCurve(plot, "$" + name + " using 1:3:4 with filledcurves lc rgb '" + colour +
                       "' fs transparent solid 0.2 noborder title '" + x.label(c) + " 95 % Wilson band', $" + name +
                       " using 1:2 with lines lw 2 lc rgb '" + colour + "' title '" + x.label(c) + "'");
    if (c < x.nominal.size() && x.nominal[c].ok() && std::isfinite(x.nominal[c].metrics[static_cast<size_t>(m)])) {
      marks += "set arrow from " + General(x.nominal[c].metrics[static_cast<size_t>(m)], 7, "") + ", graph 0 to " +
               General(x.nominal[c].metrics[static_cast<size_t>(m)], 7, "") + ", graph 1 nohead dt 3 lw 2 lc rgb '" +
               colour + "'\n";
      AddCurve(plot, "keyentry with lines dt 3 lw 2 lc rgb '" + colour + "' title '" + x.label(c) + " nominal'");
    }
  }
  if (plot.empty()) return;
  bool threshold = false;
  for (const Requirement& r : x.study.mc.fail_if)
    if (r.metric == m) {
      marks += "set arrow from " + General(r.threshold, 7, "") + ", graph 0 to " + General(r.threshold, 7, "") +
               ", graph 1 nohead dt 2 lw 1.5 lc rgb '#000000'\n";
      threshold = true;
    }
  if (threshold) AddCurve(plot, "keyentry with lines dt 2 lw 1.5 lc rgb '#000000' title 'requirement threshold'");
  f.body += "set xlabel " + GnuplotQuote("threshold x of " + metric + " [" + MetricUnit(m) + "]") +
            " noenhanced\nset ylabel 'P(" + metric + " > x)' noenhanced\nset logscale y\nset format y '%g'\n"
            "set key outside right top\nset format x '%g'\n" +
            std::string(lo > 0 && hi / lo > 30 ? "set logscale x\n" : "") + marks + plot + "\n";
  figures.push_back({f, "Exceedance curve P(`" + metric + "` > x) per controller over all " +
                            std::to_string(x.study.mc.runs) + " runs (a run that did not complete counts as "
                            "exceeding), with its pointwise 95 % Wilson band; read at x it is the failure probability "
                            "of the requirement `" + metric + " > x`. Dotted: the nominal plant's value per "
                            "controller; dashed: the study's threshold, if any.",
                    FigureSection::kFailures});
}

// The violation curve P(rho < x) of each requirement per controller, from
// summary.json (probabilities below 1 / (2 n) drawn at 1 / (2 n) for the log scale).
void ViolationFigures(const ReportContext& x, std::vector<ReportFigure>& figures) {
  for (const requirements::StudyRequirement& req : x.study.requirements) {
    const std::string& name = req.name();
    plot::FigureSpec f = ReportFigureSpec("violation_" + name, "Violation P(rho_" + name + " < x) per controller");
    std::string plot;
    for (size_t c = 0; c < x.nc; ++c) {
      const std::vector<RequirementSummary>& all = x.of(c).requirements;
      const auto it = std::find_if(all.begin(), all.end(), [&](const RequirementSummary& s) { return s.name == name; });
      if (it == all.end() || it->curve.empty() || it->runs == 0) continue;
      const double floor = 0.5 / static_cast<double>(it->runs);
      std::vector<std::vector<std::string>> rows;
      for (const RequirementSummary::Point& p : it->curve)
        if (std::isfinite(p.x) && std::isfinite(p.p))
          rows.push_back({General(p.x, 7, ""), General(std::fmax(p.p, floor), 7, ""),
                          General(std::fmax(p.lo, floor), 7, ""), General(std::fmax(p.hi, floor), 7, "")});
      if (rows.empty()) continue;
      const std::string block = "rho" + std::to_string(c), colour = kColours[c % 6];
      f.data += DataBlock(block, rows);
      AddCurve(plot, "$" + block + " using 1:3:4 with filledcurves lc rgb '" + colour +
                         "' fs transparent solid 0.2 noborder title '" + x.label(c) + " 95 % Wilson band', $" + block +
                         " using 1:2 with lines lw 2 lc rgb '" + colour + "' title '" + x.label(c) + "'");
    }
    if (plot.empty()) continue;
    AddCurve(plot, "keyentry with lines dt 2 lw 1.5 lc rgb '#000000' title 'x = 0: the requirement as stated'");
    f.body += "set xlabel " + GnuplotQuote("threshold x of rho_" + name) + " noenhanced\nset ylabel " +
              GnuplotQuote("P(rho_" + name + " < x)") + " noenhanced\nset logscale y\nset format y '%g'\n"
              "set key outside right top\nset format x '%g'\n"
              "set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lw 1.5 lc rgb '#000000'\n" + plot + "\n";
    figures.push_back({f, "Violation curve P(rho < x) of `" + name + " = " + req.text + "` per controller over all " +
                              std::to_string(x.study.mc.runs) + " runs (a run that did not complete counts as a "
                              "violation), with its pointwise 95 % Wilson band: at x = 0 (dashed) the probability of "
                              "violating the requirement as stated, at x > 0 of violating it tightened by x, at x < 0 "
                              "loosened by -x (in the units of the signals it compares). Probabilities below 1 / (2 n) "
                              "are drawn at 1 / (2 n).",
                      FigureSection::kRequirements});
  }
}

void ExceedanceFigures(const ReportContext& x, std::vector<ReportFigure>& figures) {
  for (int m : CurveMetrics(x.study)) ExceedanceFigure(x, m, figures);
}

// Histogram of the paired difference of each pair.
void DifferenceFigures(const ReportContext& x, std::vector<ReportFigure>& figures) {
  for (size_t p = 0; p < x.pass.diff.size(); ++p) {
    const auto& h = x.pass.diff[p];
    const std::string title = "Paired RMSE difference " + x.summary.paired[p].difference +
                              " on the same samples and noise";
    plot::FigureSpec f =
        ReportFigureSpec(p > 0 ? "rmse_difference" + std::to_string(p) : "rmse_difference", title);
    std::vector<std::vector<std::string>> rows;
    const double width = (h.hi - h.lo) / static_cast<double>(h.counts.size());
    for (size_t b = 0; b < h.counts.size(); ++b)
      rows.push_back({General(h.lo + (static_cast<double>(b) + 0.5) * width, 7, ""), std::to_string(h.counts[b])});
    f.data = DataBlock("hist", rows);
    const PairSummary& pair = x.summary.paired[p];
    const std::string& diff = pair.difference;
    f.body += "set xlabel 'paired difference of the RMSE, " + diff + " [deg]'\nset ylabel 'samples'\n"
              "set style fill solid 0.6 border lc rgb '#333333'\nset boxwidth " + General(width * 0.95, 7, "") + "\n"
              "set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lw 1.5 lc rgb '#000000'\n"
              "plot $hist using 1:2 with boxes lc rgb '" + kColours[(p + 1) % 6] + "' notitle\n";
    std::string caption = "Histogram of the paired RMSE difference " + diff +
                          " over the samples where both completed (negative: the " +
                          pair.other + " is better).";
    if (h.below + h.above)
      caption += " " + std::to_string(h.below + h.above) + " samples outside [" + Sig(h.lo, 4, "n/a") + ", " +
                 Sig(h.hi, 4, "n/a") +
                 "] are counted in the edge bins.";
    figures.push_back({f, caption, FigureSection::kPaired});
  }
}

// The rows of envelope.csv for controller NAME: t, reference, p5, p25, p50,
// p75, p95 of phi (or of the error when the reference is uncertain).
std::vector<std::vector<std::string>> EnvelopeRows(const std::vector<std::vector<std::string>>& csv,
                                                   const std::string& name, bool phi) {
  std::vector<std::vector<std::string>> block;
  for (const auto& r : csv) {
    if (r.size() < 14 || r[1] != name) continue;
    if (phi) {
      block.push_back({r[0], r[3], r[9], r[10], r[11], r[12], r[13]});
    } else {
      block.push_back({r[0], "0", r[4], r[5], r[6], r[7], r[8]});
    }
  }
  return block;
}

void EnvelopeFigure(const ReportContext& x, std::vector<ReportFigure>& figures) {
  const auto csv = ReadCsvRows(x.dir + "/" + kEnvelopeCsv);
  const bool phi = !ReferenceIsUncertain(x.study);
  plot::FigureSpec f = ReportFigureSpec("phi_envelope", "");
  f.height = 330 * static_cast<int>(x.nc) + 60;
  f.body = "set grid\nset multiplot layout " + std::to_string(x.nc) + ",1 title " +
           GnuplotQuote(std::string("Percentile envelope of ") + (phi ? "phi(t)" : "phi(t) - phi_d(t)") +
                        " over the completed runs") + " noenhanced\n";
  // One y range for every panel, so that the controllers' bands compare by eye:
  // the extremes of every band and of the reference, padded by 5 %.
  std::vector<std::vector<std::vector<std::string>>> blocks;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t c = 0; c < x.nc; ++c) {
    blocks.push_back(EnvelopeRows(csv, x.name(c), phi));
    for (const auto& row : blocks.back()) {
      for (size_t k = 1; k < row.size(); ++k) {
        const double v = std::strtod(row[k].c_str(), nullptr);
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      }
    }
  }
  std::string yrange;
  if (lo < hi) {
    const double pad = 0.05 * (hi - lo);
    yrange = "set yrange [" + Sig(lo - pad, 4, "n/a") + ":" + Sig(hi + pad, 4, "n/a") + "]\n";
  }
  for (size_t c = 0; c < x.nc; ++c) {
    const std::string colour = kColours[c % 6];
    f.data += DataBlock("env" + std::to_string(c), blocks[c]);
    f.body += yrange + std::string("set title '") + x.label(c) + ": " + (phi ? "phi(t)" : "phi(t) - phi_d(t)") +
              ", median, 25-75 % and 5-95 % bands over " + Count(x.of(c).ok) +
              " runs'\nset xlabel 'time t [s]'\nset ylabel '" + (phi ? "phi [deg]" : "error [deg]") +
              "'\nset key outside right top\n"
              "plot $env" + std::to_string(c) + " using 1:3:7 with filledcurves lc rgb '" + colour +
              "' fs transparent solid 0.22 noborder title 'p5-p95', '' using 1:4:6 with filledcurves lc rgb '" +
              colour + "' fs transparent solid 0.45 noborder title 'p25-p75', '' using 1:5 with lines lw 2 lc rgb '" +
              colour + "' title 'median', '' using 1:2 with lines dt 2 lw 1.5 lc rgb '#000000' title '" +
              (phi ? "phi_d" : "0") + "'\n";
  }
  f.body += "unset multiplot\n";
  figures.push_back({f, std::string("Percentile envelope of ") + (phi ? "phi(t)" : "the tracking error") +
                            " per controller: median, 25-75 % and 5-95 % bands over all completed runs, at " +
                            std::to_string(x.study.mc.envelope_points) +
                            " instants (each run's grid row at or after the instant; percentiles within 0.5 % "
                            "relative error of the error phi - phi_d).",
                    FigureSection::kMetrics});
}

// The RMSE against the most influential input.
void InputFigure(const ReportContext& x, std::vector<ReportFigure>& figures) {
  const UncertainInput& input = x.study.inputs[static_cast<size_t>(x.influential)];
  plot::FigureSpec f = ReportFigureSpec("rmse_vs_input", "RMSE of phi against " + input.option);
  std::string plot;
  for (size_t c = 0; c < x.nc; ++c) {
    const std::string name = "pts" + std::to_string(c);
    if (!AddPoints(f, name, x.pass.x, x.pass.y[c])) continue;
    AddCurve(plot, "$" + name + " using 1:2 with points pt 7 ps 0.45 lc rgb '" + kColours[c % 6] + "' title '" +
                       x.label(c) + "'");
  }
  std::string xtics;
  if (input.distribution.is_choice() && !input.numeric_choice) {
    const auto& choices = input.distribution.choices();
    xtics = "set xtics (";
    for (size_t k = 0; k < choices.size(); ++k)
      xtics += (k ? ", " : "") + GnuplotQuote(choices[k]) + " " + std::to_string(k);
    xtics += ")\nset xrange [-0.5:" + std::to_string(choices.size()) + "-0.5]\n";
  }
  const ParamsOption* spec = FindOption(input.option);
  f.body += "set xlabel " + GnuplotQuote(input.option + " [" + (spec ? spec->unit : std::string("-")) + "]") +
            " noenhanced\nset ylabel 'RMSE of phi [deg]'\nset key outside right top\n" + xtics + plot + "\n";
  figures.push_back({f, "RMSE of phi against `" + input.option + "`, the input with the largest |Spearman rho| "
                        "with the RMSE" + Shown(x.pass) + ".",
                    FigureSection::kSpearman});
}

// The largest |phi| against the authority ratio.
void AuthorityFigure(const ReportContext& x, std::vector<ReportFigure>& figures) {
  plot::FigureSpec f = ReportFigureSpec("authority", "Departure from the reference against the control-authority ratio");
  constexpr double kFloor = 1e-3;  // departures below it (a run that came back onto its reference) drawn at it
  std::string plot;
  for (size_t c = 0; c < x.nc; ++c) {
    const std::string name = "auth" + std::to_string(c);
    std::vector<double> y = x.pass.departure[c];
    for (double& v : y)
      if (std::isfinite(v)) v = std::fmax(v, kFloor);
    if (!AddPoints(f, name, x.pass.ratio, y)) continue;
    AddCurve(plot, "$" + name + " using 1:2 with points pt " + (c ? "6" : "7") + " ps " + (c ? "0.7" : "0.45") +
                       " lc rgb '" + kColours[c % 6] + "' title '" + x.label(c) + "'");
  }
  if (plot.empty()) return;
  const std::string band = General(x.study.mc.loss_band_deg, 7, "");
  plot += ", " + band + " with lines dt 3 lw 1.5 lc rgb '#555555' title 'loss band " + band +
          " deg', NaN with lines dt 2 lw 1.5 lc rgb '#000000' title 'R = 1'";
  f.body += "set xlabel 'control-authority ratio R = l_{max} m g / (J_m l u_{max})'\n"
            "set ylabel 'departure_deg: min |phi - phi_d| over the last " + General(x.study.mc.loss_window, 7, "") +
            " s [deg]' noenhanced\nset logscale y\nset format y '%g'\nset yrange [" + General(kFloor / 2, 7, "") +
            ":*]\nset key outside right top\nset arrow from 1, graph 0 to 1, graph 1 nohead dt 2 lw 1.5 lc rgb '#000000'\n" +
            plot + "\n";
  figures.push_back({f, "`departure_deg` of each run (the smallest |phi - phi_d| over its last " +
                            Sig(x.study.mc.loss_window, 3) + " s) against its control-authority ratio R" + Shown(x.pass) +
                            ", values below " + Sig(kFloor, 1) + " deg drawn at " + Sig(kFloor, 1) +
                            ": above the dotted band of " + Sig(x.study.mc.loss_band_deg, 3) +
                            " deg a run lost control; to the right of R = 1 (dashed) the rotors cannot hold the mass "
                            "at the wing tip.",
                    FigureSection::kAuthority});
}

// The worst runs of controller c, re-simulated: their CSV into DIR/worst and one figure.
void WorstFigure(const ReportContext& x, size_t c, std::vector<ReportFigure>& figures) {
  const std::vector<WorstRun>& worst = x.of(c).worst_rmse_deg;
  if (worst.empty()) return;
  plot::FigureSpec f =
      ReportFigureSpec("worst_" + x.name(c), "The runs with the largest RMSE for the " + x.label(c) + ", re-simulated");
  std::string plot;
  int k = 0;
  for (const auto& w : worst) {
    const std::uint64_t run = w.run;
    const WorstTrajectory sim = Resimulate(x.study, c, w);
    std::vector<std::string> header = {"t", "phi_ref_deg"};
    for (size_t o = 0; o < x.nc; ++o)
      for (const char* q : {"phi_deg", "u", "l_m"}) header.push_back(x.name(o) + "_" + q);
    WriteFileAtomically(x.dir + "/worst/run" + std::to_string(run) + ".csv", CsvText(header, sim.rows));
    const std::string name = "w" + std::to_string(k);
    f.data += DataBlock(name, sim.rows);
    const std::string colour = kColours[(k + 2) % 6];
    AddCurve(plot, "$" + name + " using 1:" + std::to_string(3 + 3 * c) + " with lines lw 2 lc rgb '" + colour +
                       "' title '" + x.label(c) + " run " + std::to_string(run) + " (RMSE " +
                       Sig(w.rmse_deg, 3, "n/a") + " deg)'");
    for (size_t o = 0; o < x.nc; ++o) {
      if (o == c) continue;
      plot += ", $" + name + " using 1:" + std::to_string(3 + 3 * o) + " with lines dt 3 lw 1.5 lc rgb '" + colour +
              "' title '" + x.label(o) + " same sample'";
    }
    if (k == 0) plot += ", $" + name + " using 1:2 with lines dt 2 lw 1.2 lc rgb '#000000' title 'phi_d'";
    ++k;
  }
  f.body += "set xlabel 'time t [s]'\nset ylabel 'phi [deg]'\nset key outside right top\n" + plot + "\n";
  f.width = 1150;
  figures.push_back({f, "The " + std::to_string(worst.size()) + " runs with the largest RMSE for the " + x.label(c) +
                            ", re-simulated from their seeds (solid), with the other controller on the same sample "
                            "and noise (dotted); data in `worst/`.",
                    FigureSection::kWorstRuns});
}

// Bars of S_i and ST_i of the RMSE per input and controller, with their intervals.
void SobolFigure(const ReportContext& x, std::vector<ReportFigure>& figures) {
  if (!x.included.sobol) return;
  const SobolSummary& sobol = *x.included.sobol->sobol;
  plot::FigureSpec f = ReportFigureSpec("sobol_rmse_deg", "Sobol indices of the RMSE of phi per input");
  const size_t k = x.study.inputs.size(), bars = 2 * x.nc;
  const double width = 0.8 / static_cast<double>(bars);
  std::string plot, xtics = "set xtics (";
  double ymin = -0.05, ymax = 1;  // widened to every interval, so that no error bar is cut by the frame
  for (size_t i = 0; i < k; ++i)
    xtics += (i ? ", " : "") + GnuplotQuote(x.study.inputs[i].option) + " " + std::to_string(i);
  for (size_t c = 0; c < x.nc; ++c) {
    const SobolMetricSummary& ix = sobol.of(x.name(c), kRmseDeg);
    for (int total = 0; total < 2; ++total) {
      std::vector<std::vector<std::string>> rows;
      const size_t bar = 2 * c + static_cast<size_t>(total);
      for (size_t i = 0; i < k; ++i) {
        const std::string& name = x.study.inputs[i].option;
        const double v = total ? ix.total.at(name) : ix.first.at(name);
        const Interval ci = total ? ix.total_interval(name) : ix.first_interval(name);
        const double at = static_cast<double>(i) - 0.4 + (static_cast<double>(bar) + 0.5) * width;
        if (std::isfinite(ci.lo)) ymin = std::fmin(ymin, ci.lo - 0.03);
        if (std::isfinite(ci.hi)) ymax = std::fmax(ymax, ci.hi + 0.03);
        rows.push_back({General(at, 7, ""), General(v, 7, ""), General(ci.lo, 7, ""), General(ci.hi, 7, "")});
      }
      const std::string block = "sb" + std::to_string(bar);
      f.data += DataBlock(block, rows);
      AddCurve(plot, "$" + block + " using 1:2 with boxes lc rgb '" + kColours[c % 6] + "' fs " +
                         (total ? "pattern 4" : "solid 0.6") + " title '" + x.label(c) + (total ? " ST" : " S") +
                         "', $" + block + " using 1:2:3:4 with yerrorbars lc rgb '#333333' pt 0 notitle");
    }
  }
  f.width = 1150;
  f.body += "set boxwidth " + General(width * 0.95, 7, "") + "\n" + xtics +
            ") rotate by -25 noenhanced\nset xrange [-0.6:" +
            General(static_cast<double>(k) - 0.4, 7, "") +
            "]\nset yrange [" + General(ymin, 4, "") + ":" + General(ymax, 4, "") +
            "]\nset ylabel 'index'\nset key top right\n" +
            plot + "\n";
  figures.push_back({f, "First-order (S, filled) and total (ST, hatched) Sobol indices of `rmse_deg` per input and "
                        "controller, with their 95 % bootstrap intervals; N = " +
                            std::to_string(sobol.base_samples) + " base samples.",
                    FigureSection::kSobol});
}

}  // namespace

std::vector<DrawnFigure> DrawFigures(const ReportContext& x, const std::string& gnuplot, std::ostream& log) {
  std::vector<ReportFigure> figures;
  ExceedanceFigures(x, figures);
  ViolationFigures(x, figures);
  DifferenceFigures(x, figures);
  EnvelopeFigure(x, figures);
  if (x.influential >= 0) InputFigure(x, figures);
  if (!x.pass.ratio.empty()) AuthorityFigure(x, figures);
  SobolFigure(x, figures);
  EnsureWritableDir(x.dir + "/worst");
  for (size_t c = 0; c < x.nc; ++c) WorstFigure(x, c, figures);
  const std::string figures_dir = x.dir + "/figures";
  std::vector<DrawnFigure> drawn;
  for (const auto& [spec, caption, section] : figures) {
    plot::DrawFigure(spec, figures_dir, gnuplot);
    drawn.push_back({section, "figures/" + spec.stem + ".png", ReadFile(figures_dir + "/" + spec.stem + ".png"), caption});
    log << "wrote " << figures_dir << "/" << spec.stem << ".png\n";
  }
  return drawn;
}

void PlaceFigures(const std::vector<DrawnFigure>& figures, FigureSection section, Doc& doc) {
  for (const DrawnFigure& f : figures)
    if (f.section == section) doc.Figure(f.relative_png, f.png_bytes, f.caption);
}

}  // namespace tra::montecarlo
