#include "montecarlo/report.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/format.hpp"
#include "model/options.hpp"
#include "base/files.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "io/output.hpp"
#include "model/plant.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/exceedance.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/sampler.hpp"
#include "montecarlo/stats.hpp"
#include "montecarlo/study.hpp"
#include "plot/figure.hpp"
#include "plot/gnuplot.hpp"

namespace tra::montecarlo {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
using plot::DataBlock;
using plot::GnuplotQuote;

double G(const json& v) { return v.is_number() ? v.get<double>() : kNaN; }

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// The inline Markdown the report uses (`code`, **bold**, *italic*) as HTML.
std::string InlineHtml(const std::string& md) {
  const std::string s = HtmlEscape(md);
  std::string out;
  bool code = false, bold = false, italic = false;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && s.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else if (!code && s[i] == '*' && i + 1 < s.size() && (italic || s[i + 1] != ' ')) {
      out += italic ? "</em>" : "<em>";
      italic = !italic;
    } else {
      out += s[i];
    }
  }
  return out;
}

// The report as Markdown and HTML at once.
class Doc {
 public:
  void Heading(int level, const std::string& text) {
    md_ += std::string(static_cast<size_t>(level), '#') + " " + text + "\n\n";
    html_ += "<h" + std::to_string(level) + ">" + InlineHtml(text) + "</h" + std::to_string(level) + ">\n";
  }
  void Paragraph(const std::string& text) {
    md_ += text + "\n\n";
    html_ += "<p>" + InlineHtml(text) + "</p>\n";
  }
  void List(const std::vector<std::string>& items) {
    html_ += "<ul>\n";
    for (const auto& item : items) {
      md_ += "- " + item + "\n";
      html_ += "<li>" + InlineHtml(item) + "</li>\n";
    }
    md_ += "\n";
    html_ += "</ul>\n";
  }
  void Code(const std::string& text) {
    md_ += "```sh\n" + text + "\n```\n\n";
    html_ += "<pre><code>" + HtmlEscape(text) + "</code></pre>\n";
  }
  void Table(const std::vector<std::string>& header, const std::string& align,
             const std::vector<std::vector<std::string>>& rows) {
    md_ += MarkdownTable(header, align, rows) + "\n";
    html_ += "<table>\n<tr>";
    for (size_t i = 0; i < header.size(); ++i) html_ += "<th>" + InlineHtml(header[i]) + "</th>";
    html_ += "</tr>\n";
    for (const auto& row : rows) {
      html_ += "<tr>";
      for (size_t i = 0; i < row.size(); ++i) {
        const char a = i < align.size() ? align[i] : 'l';
        html_ += std::string("<td class=\"") + (a == 'r' ? "r" : (a == 'c' ? "c" : "l")) + "\">" + InlineHtml(row[i]) +
                 "</td>";
      }
      html_ += "</tr>\n";
    }
    html_ += "</table>\n";
  }
  void Figure(const std::string& relative_png, const std::string& png_bytes, const std::string& caption) {
    // Alt text: the caption's first sentence, without Markdown.
    std::string alt = caption.substr(0, caption.find(". "));
    alt.erase(std::remove(alt.begin(), alt.end(), '`'), alt.end());
    if (!alt.empty() && alt.back() == '.') alt.pop_back();
    md_ += "![" + alt + "](" + relative_png + ")\n\n*" + caption + "*\n\n";
    html_ += "<figure><img alt=\"" + HtmlEscape(alt) + "\" src=\"data:image/png;base64," + Base64(png_bytes) +
             "\"><figcaption>" + InlineHtml(caption) + "</figcaption></figure>\n";
  }
  const std::string& markdown() const { return md_; }
  std::string Html(const std::string& title) const {
    return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + HtmlEscape(title) +
           "</title>\n<style>\n"
           "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;"
           "line-height:1.45;color:#222}\n"
           "table{border-collapse:collapse;margin:0.6em 0 1.2em 0;font-size:0.92em}\n"
           "th,td{border:1px solid #bbb;padding:0.2em 0.55em}th{background:#eee}\n"
           "td.r{text-align:right;font-variant-numeric:tabular-nums}td.c{text-align:center}\n"
           "code{background:#f3f3f3;padding:0 0.2em}pre{background:#f3f3f3;padding:0.6em;overflow-x:auto}\n"
           "figure{margin:1.2em 0}img{max-width:100%}figcaption{font-style:italic;font-size:0.92em}\n"
           "</style>\n</head>\n<body>\n" + html_ + "</body>\n</html>\n";
  }

 private:
  std::string md_, html_;
};

// A count in summary.json, as text.
std::string Count(const json& v) { return std::to_string(v.get<std::uint64_t>()); }
// A probability in percent with its unit; "n/a" (without the unit) when it is not finite.
std::string Pct(double p, int digits = 3) { return std::isfinite(p) ? Sig(100 * p, digits) + " %" : "n/a"; }
std::string Interval(const json& pair, int digits = 4) {
  return "[" + Sig(G(pair[0]), digits, "n/a") + ", " + Sig(G(pair[1]), digits, "n/a") + "]";
}
std::string PctInterval(const json& pair) { return "[" + Pct(G(pair[0])) + ", " + Pct(G(pair[1])) + "]"; }

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

// What the report needs from runs.csv, in one pass of bounded memory.
struct PassData {
  std::vector<std::vector<QuantileSketch>> metric;  // [controller][metric], over the completed runs
  std::vector<std::uint64_t> faults;                // per controller: runs that did not complete
  // Paired rmse difference of each pair: fixed bins over [lo, hi], values
  // outside are counted in the edge bins and reported.
  struct Histogram {
    double lo = 0, hi = 1;
    std::vector<std::uint64_t> counts;
    std::uint64_t below = 0, above = 0;
  };
  std::vector<Histogram> diff;
  // A subsample (every `stride`-th run) of (input value, rmse per controller).
  std::uint64_t stride = 1;
  std::vector<double> x;
  std::vector<std::vector<double>> y;  // [controller][point]
  // Control authority: R = l_max m g / (J_m l u_max) of each sample, binned
  // at kAuthorityEdges; per bin and controller the completed runs, those that
  // lost control (LostControl) and those that failed.
  struct AuthorityBin {
    std::vector<std::uint64_t> completed, lost, failed;
  };
  std::vector<AuthorityBin> authority;
  double nominal_ratio = kNaN;
  std::vector<double> ratio;                   // the subsample's R
  std::vector<std::vector<double>> max_phi;    // [controller][point]: the largest |phi - phi_d|
  std::uint64_t lost_any = 0, lost_any_above = 0;  // samples that lost control (any controller), and with R > 1
};

constexpr double kAuthorityEdges[] = {0.8, 1.0, 1.2};
constexpr size_t kAuthorityBins = 4;

// The ratio of the largest disturbance (mass at a stop, phi = 0) to the
// largest control acceleration: above 1 no controller can hold phi near 0
// with the mass at the wing tip.
double AuthorityRatio(const Params& p) {
  return p.mass.l_max * p.mass.m * p.plant.g / (p.mass.J_m * p.plant.l * p.actuator.u_max);
}

std::string AuthorityBinLabel(size_t b) {
  if (b == 0) return "R < " + Sig(kAuthorityEdges[0], 2);
  if (b == kAuthorityBins - 1) return "R >= " + Sig(kAuthorityEdges[kAuthorityBins - 2], 2);
  return Sig(kAuthorityEdges[b - 1], 2) + " <= R < " + Sig(kAuthorityEdges[b], 2);
}

// 60 fixed bins for the paired RMSE difference with summary statistics `d`:
// the 5-95 % range widened by twice its width on each side, within [min, max].
PassData::Histogram DifferenceHistogram(const json& d) {
  PassData::Histogram h;
  const double p5 = G(d["p5"]), p95 = G(d["p95"]);
  const double mn = d["min"].is_null() ? 0 : G(d["min"]["value"]), mx = d["max"].is_null() ? 1 : G(d["max"]["value"]);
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
  size_t b = 0;
  while (b + 1 < kAuthorityBins && ratio >= kAuthorityEdges[b]) ++b;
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
      data.max_phi[c].push_back(r.outcomes[c].ok() ? r.outcomes[c].metrics[kMaxAbsEDeg] : kNaN);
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

PassData CollectPass(const Study& study, const std::string& runs_csv, const json& summary, int input_index) {
  PassData data;
  const size_t nc = study.mc.controllers.size();
  data.metric.assign(nc, std::vector<QuantileSketch>(kMetricCount, QuantileSketch(kMetricSketchAlpha)));
  data.faults.assign(nc, 0);
  for (const auto& pair : summary["paired"]) data.diff.push_back(DifferenceHistogram(pair["metrics"]["rmse_deg"]));
  data.stride = std::max<std::uint64_t>(1, (study.mc.runs + 2999) / 3000);
  data.y.resize(nc);
  data.max_phi.resize(nc);
  data.authority.assign(kAuthorityBins, {std::vector<std::uint64_t>(nc), std::vector<std::uint64_t>(nc),
                                         std::vector<std::uint64_t>(nc)});
  data.nominal_ratio = AuthorityRatio(study.base);
  const Sampler sampler = StudySampler(study);
  ReadRunsCsv(runs_csv, study, study.mc.runs, [&](const RunRecord& r) {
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

std::vector<std::vector<std::string>> ReadCsvRows(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be opened for reading");
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

// A worst run re-simulated: every controller's trajectory on that sample,
// one row per 10 ms.
struct WorstRun {
  std::uint64_t run = 0;
  std::vector<std::vector<std::string>> rows;  // t, phi_ref_deg, then per controller phi_deg, u, l_m
};

WorstRun Resimulate(const Study& study, std::uint64_t run) {
  const Sampler sampler = StudySampler(study);
  Simulator simulator;
  const size_t nc = study.mc.controllers.size();
  std::vector<std::vector<TrajectoryRow>> kept(nc);
  const double step = study.base.GridStep();
  const long every = std::max(1L, std::lround(0.01 / step));
  std::vector<long> counters(nc, 0);
  const RowTap tap = [&](size_t c, const TrajectoryRow& row) {
    if (counters[c]++ % every == 0) kept[c].push_back(row);
  };
  SimulateSample(study, sampler, run, simulator, {}, &tap, nullptr);
  WorstRun w;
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

std::string InputLabel(const UncertainInput& input) { return "`" + input.option + "`"; }

// Whether the study file `origin` alone gives `study` (no command-line option
// changed it): then the report names that file, else the folder's resolved
// study.ini, which holds the changes.
bool OriginGivesTheStudy(const std::string& origin, const Study& study) {
  if (origin.empty() || !fs::exists(origin)) return false;
  try {
    Study from_file = ReadStudy(origin);
    from_file.mc.origin = study.mc.origin;
    return StudyIni(from_file) == StudyIni(study);
  } catch (const std::exception&) {
    return false;
  }
}

// The index of the input summary.json names the most influential, or -1.
int MostInfluentialInput(const Study& study, const json& summary) {
  int influential = -1;
  if (!summary["most_influential"].is_null()) {
    const std::string name = summary["most_influential"]["input"];
    for (size_t i = 0; i < study.inputs.size(); ++i)
      if (study.inputs[i].option == name) influential = static_cast<int>(i);
  }
  return influential;
}

// What every section of the report reads: the study, its folder, its
// summary.json and the pass over its runs.csv.
struct ReportContext {
  const Study& study;
  const std::string& dir;
  const json& summary;
  const json& per;   // summary["controllers"]
  const json& perf;  // summary["performance"]
  size_t nc;         // controllers
  int influential;   // index of the most influential input, -1 if none
  const PassData& pass;
  std::string origin;  // the study file named in the text
  std::vector<Outcome> nominal;  // per controller: the nominal plant (study.base, its sensor.seed)
  json sobol_study;  // the summary.json holding "sobol": this study's, or DIR/sobol's, or null
  json worstcase;    // DIR/worstcase/summary.json (tra worstcase), or null

  std::string label(size_t c) const { return ControllerLabel(study.mc.controllers[c]); }
  std::string name(size_t c) const { return ControllerName(study.mc.controllers[c]); }
  const json& of(size_t c) const { return per[name(c)]; }  // summary.json of controller c
};

void Introduction(const ReportContext& x, Doc& doc) {
  const Study& study = x.study;
  doc.Heading(1, study.mc.title);
  const std::string rerun = OriginGivesTheStudy(x.origin, study) ? x.origin : x.dir + "/study.ini";
  const std::string command = "build/src/tra montecarlo " + rerun + " --out " + x.dir;
  doc.Paragraph("Generated by `tra montecarlo` from `" + x.origin + "`: " + std::to_string(study.mc.runs) +
                " samples of the uncertain inputs below, each simulated with " +
                (x.nc == 1 ? "the " + x.label(0) : "the " + x.label(0) + " and the " + x.label(1)) +
                " on the same parameters and the same sensor noise. Regenerate it (from the repository root) with:");
  doc.Code(command);
  if (fs::exists(x.dir + "/regenerate.sh")) {
    doc.Paragraph("This report also reads the Sobol study in `sobol/` and the worst case in `worstcase/`; all three "
                  "and the report are regenerated (from the repository root) by:");
    doc.Code("sh " + x.dir + "/regenerate.sh");
  }
  doc.Paragraph("The study folder holds `runs.csv` (one row per run and controller), `summary.json` (all the "
                "statistics below, with more digits), `envelope.csv`, `study.ini` (the study as resolved) and "
                "`worst/` (the worst runs, re-simulated). `tra montecarlo --replay " + x.dir +
                " --run I --out DIR` re-simulates run I with its full trajectory.");
}

std::string FailureFinding(const ReportContext& x) {
  const std::vector<Requirement>& fail_if = x.study.mc.fail_if;
  std::string s = "Failure probability";
  if (!fail_if.empty()) {
    s += " (a run fails if it does not complete or ";
    for (size_t r = 0; r < fail_if.size(); ++r)
      s += (r ? (r + 1 == fail_if.size() ? " or " : ", ") : "") + std::string("`") + fail_if[r].text + "`";
    s += ")";
  } else {
    s += " (no requirement set: a run fails only if it does not complete)";
  }
  s += ": ";
  for (size_t c = 0; c < x.nc; ++c) {
    const json& f = x.of(c)["failure"];
    s += (c ? "; " : "") + std::string("**") + x.label(c) + " " + Pct(G(f["probability"])) + "** (" +
         Count(f["failed"]) + " of " + Count(x.of(c)["runs"]) + ", 95 % Wilson interval " +
         PctInterval(f["wilson95"]) + ")";
  }
  return s + ".";
}

void RmseFindings(const ReportContext& x, std::vector<std::string>& findings) {
  for (size_t c = 0; c < x.nc; ++c) {
    const json& m = x.of(c)["metrics_kept_control"]["rmse_deg"];
    if (m["n"].get<std::uint64_t>() == 0) continue;
    findings.push_back(x.label(c) + ", over the " + Count(m["n"]) + " runs that kept control: RMSE of phi " +
                       Sig(G(m["mean"]), 4, "n/a") + " deg on average (95 % bootstrap interval of the mean " +
                       Interval(m["ci95_mean"]) + "), median " + Sig(G(m["p50"]), 4, "n/a") + ", 95th percentile " +
                       Sig(G(m["p95"]), 4, "n/a") + ", worst " + Sig(G(m["max"]["value"]), 4, "n/a") + " deg (run " +
                       Count(m["max"]["run"]) + "); over every completed run the mean is " +
                       Sig(G(x.of(c)["metrics"]["rmse_deg"]["mean"]), 4, "n/a") + " deg.");
  }
}

ControllerType TypeNamed(const std::string& name) { return name == "pid" ? ControllerType::kPid : ControllerType::kAismc; }

void PairedFindings(const ReportContext& x, std::vector<std::string>& findings) {
  for (const json& pair : x.summary["paired"]) {
    const json& d = pair["metrics"]["rmse_deg"];
    const std::string other = pair["other"];
    if (d["n"].get<std::uint64_t>() == 0) continue;
    findings.push_back("Paired on the same samples and noise, `" + pair["difference"].get<std::string>() +
                       "` of the RMSE is " + Sig(G(d["mean"]), 4, "n/a") + " deg on average (95 % CI " +
                       Interval(d["ci95_mean"]) +
                       "); the " + ControllerLabel(TypeNamed(other)) + " has the lower RMSE in **" +
                       Pct(G(d["fraction_" + other + "_better"]), 4) + "** of the " +
                       Count(d["n"]) + " samples (95 % Wilson " +
                       PctInterval(d["wilson95_" + other + "_better"]) + "). Effort: mean difference " +
                       Sig(G(pair["metrics"]["effort"]["mean"]), 4, "n/a") +
                       " rad^2/s^3; total variation of u (chattering): " +
                       Sig(G(pair["metrics"]["tv_u"]["mean"]), 4, "n/a") + " rad/s^2.");
    const double less_effort = G(pair["metrics"]["effort"]["fraction_" + other + "_better"]);
    const std::string label = ControllerLabel(TypeNamed(other));
    findings.push_back("The " + label + " uses less effort than the baseline in only " + Pct(less_effort, 3) +
                       " of the samples (95 % Wilson " +
                       PctInterval(pair["metrics"]["effort"]["wilson95_" + other + "_better"]) + ") and chatters "
                       "less in " + Pct(G(pair["metrics"]["tv_u"]["fraction_" + other + "_better"]), 3) +
                       (less_effort < 0.5 ? std::string(": **contrary to the paper's claim, the ") + label +
                                                " does not track better with less control effort** here; it buys "
                                                "its lower RMSE with more effort and much more chattering."
                                          : std::string(".")));
  }
}

// The input with the largest |Spearman rho| with controller c's RMSE, or -1.
int StrongestInput(const ReportContext& x, size_t c) {
  double best = -1;
  int best_i = -1;
  for (size_t i = 0; i < x.study.inputs.size(); ++i) {
    const double rho = G(x.of(c)["spearman"]["rmse_deg"][x.study.inputs[i].option]);
    if (std::isfinite(rho) && std::fabs(rho) > best) {
      best = std::fabs(rho);
      best_i = static_cast<int>(i);
    }
  }
  return best_i;
}

std::string InfluenceFinding(const ReportContext& x) {
  const json& mi = x.summary["most_influential"];
  const auto& inputs = x.study.inputs;
  std::string s = "The input that matters most for the RMSE is " +
                  InputLabel(inputs[static_cast<size_t>(x.influential)]) + " (Spearman rho " +
                  Sig(G(mi["rho"]), 3, "n/a") +
                  " for the " + ControllerLabel(TypeNamed(mi["controller"].get<std::string>())) + ")";
  for (size_t c = 0; c < x.nc; ++c) {
    const int best_i = StrongestInput(x, c);
    if (best_i >= 0)
      s += std::string(c ? "; " : ": ") + "for the " + x.label(c) + " it is " +
           InputLabel(inputs[static_cast<size_t>(best_i)]) + " (rho " +
           Sig(G(x.of(c)["spearman"]["rmse_deg"][inputs[static_cast<size_t>(best_i)].option]), 3, "n/a") + ")";
  }
  return s + ".";
}

std::string FaultsFinding(const ReportContext& x) {
  std::uint64_t faults = 0;
  for (size_t c = 0; c < x.nc; ++c) faults += x.of(c)["faults"]["count"].get<std::uint64_t>();
  if (faults == 0) return "Every run completed (no integrator failure, no non-finite state, no refused parameters).";
  std::string s = std::to_string(faults) + " runs did not complete; they count as failed and are listed below (";
  bool first = true;
  for (size_t c = 0; c < x.nc; ++c)
    for (const auto& [status, count] : x.of(c)["faults"]["by_status"].items()) {
      s += (first ? "" : ", ") + x.label(c) + " " + status + ": " + Count(count);
      first = false;
    }
  return s + ").";
}

std::string LossOfControlFinding(const ReportContext& x) {
  const PassData& pass = x.pass;
  std::string s = "**Loss of control** (a completed run whose largest tracking error |phi - phi_d| exceeds `mc.lost_control_deg` = " +
                  Sig(x.study.mc.lost_control_deg, 3) + " deg; classified before any requirement): ";
  for (size_t c = 0; c < x.nc; ++c) {
    const json& l = x.of(c)["lost_control"];
    s += std::string(c ? "; " : "") + x.label(c) + " " + Pct(G(l["probability"])) + " (" + Count(l["count"]) + " of " +
         Count(l["of_completed"]) + ", 95 % Wilson " + PctInterval(l["wilson95"]) + ")";
  }
  for (const json& pair : x.summary["paired"]) {
    const json& l = pair["lost_control"];
    const std::string b = pair["baseline"], o = pair["other"];
    s += "; on the same samples both lose control in " + Count(l["both"]) + ", only the " +
         ControllerLabel(TypeNamed(b)) + " in " + Count(l["only_" + b]) + ", only the " + ControllerLabel(TypeNamed(o)) +
         " in " + Count(l["only_" + o]);
    if (l["only_" + o].get<std::uint64_t>() > l["only_" + b].get<std::uint64_t>())
      s += std::string(" (the ") + ControllerLabel(TypeNamed(o)) + " loses control more often than the " +
           ControllerLabel(TypeNamed(b)) + ")";
  }
  s += ". ";
  if (pass.lost_any == 0) return s + "No sample lost control.";
  return s + std::to_string(pass.lost_any_above) + " of the " + std::to_string(pass.lost_any) +
         " samples that lost control have a control-authority ratio R = l_max m g / (J_m l u_max) above 1, "
         "where no controller can hold the roll near level with the mass at the wing tip (nominal R = " +
         Sig(pass.nominal_ratio, 3) + "); see *Control authority*.";
}

void Findings(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Findings");
  std::vector<std::string> findings = {LossOfControlFinding(x), FailureFinding(x)};
  RmseFindings(x, findings);
  PairedFindings(x, findings);
  if (x.influential >= 0) findings.push_back(InfluenceFinding(x));
  findings.push_back(FaultsFinding(x));
  doc.List(findings);
}

void UncertaintySet(const ReportContext& x, Doc& doc) {
  const Study& study = x.study;
  doc.Heading(2, "The uncertainty set");
  if (!study.uncertain_note.empty()) {
    std::stringstream ss(study.uncertain_note);
    std::string line, paragraph;
    while (std::getline(ss, line)) paragraph += (paragraph.empty() ? "" : " ") + line;
    doc.Paragraph(paragraph);
  }
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> outside;  // inputs whose nominal value no sample can take
  for (const auto& input : study.inputs) {
    const Distribution& d = input.distribution;
    const ParamsOption* spec = FindOption(input.option);
    std::string moments = d.is_choice() ? "-" : Sig(d.Mean(), 4, "n/a") + " / " +
                          Sig(std::sqrt(d.Variance()), 4, "n/a");
    std::string note = input.note;
    std::replace(note.begin(), note.end(), '\n', ' ');
    std::replace(note.begin(), note.end(), '|', '/');
    std::string nominal = spec ? spec->get(study.base) : "";
    if (!nominal.empty() && !d.is_choice()) {
      const auto [lo, hi] = d.Support();
      const double v = ParseDouble(input.option, nominal);
      if (v < lo || v > hi) {
        outside.push_back("`" + input.option + "` = " + nominal);
        nominal += " (outside)";
      }
    }
    rows.push_back({"`" + input.option + "`", spec ? spec->unit : "", "`" + d.ToString() + "`", nominal, moments,
                    note});
  }
  if (rows.empty()) {
    doc.Paragraph("No input is uncertain: the runs differ only by their sensor noise.");
  } else {
    doc.Table({"input", "unit", "distribution", "nominal", "mean / std", "why"}, "lllrrl", rows);
  }
  if (!outside.empty())
    doc.Paragraph("The nominal plant (the study's own values, simulated for the *nominal* columns below) is not a "
                  "sample of this set: " + Join(outside, ", ") +
                  (outside.size() == 1 ? " lies outside its distribution's range, so no run has that value. "
                                           : " lie outside their distributions' ranges, so no run has those values. ") +
                  "Read the nominal values "
                  "as those of the plant the study file describes, not of a typical sample.");
  doc.Paragraph("Every other option keeps its value in `" + x.origin +
                "`; the sensor noise seed of run i is derived from (`mc.seed` = " + std::to_string(study.mc.seed) +
                ", i), so every run has its own noise, shared by the controllers. "
                "Sampling: `" + SamplingName(study.mc.sampling) + "`.");
}

// Right-aligned columns after a left-aligned first one.
std::string LeftThenRight(size_t columns) { return std::string("l") + std::string(columns - 1, 'r'); }

void FailureTable(const ReportContext& x, Doc& doc) {
  std::vector<std::string> header = {"controller", "runs", "completed", "faults", "failed", "P(fail)", "95 % Wilson"};
  for (const auto& r : x.study.mc.fail_if) header.push_back("`" + r.text + "`");
  std::vector<std::vector<std::string>> rows;
  for (size_t c = 0; c < x.nc; ++c) {
    const json& s = x.of(c);
    const json& f = s["failure"];
    std::vector<std::string> row = {x.label(c), Count(s["runs"]), Count(s["ok"]), Count(s["faults"]["count"]),
                                    Count(f["failed"]), Pct(G(f["probability"])), PctInterval(f["wilson95"])};
    for (const auto& clause : f["clauses"])
      row.push_back(Pct(G(clause["probability"])) + " " + PctInterval(clause["wilson95"]));
    rows.push_back(row);
  }
  doc.Table(header, LeftThenRight(header.size()), rows);
  doc.Paragraph("A clause's column is the fraction of all runs that completed and violate it (a run can violate "
                "several); `failed` counts runs that violate any clause or did not complete.");
}

void PairedFailureTables(const ReportContext& x, Doc& doc) {
  for (const json& pair : x.summary["paired"]) {
    const json& f = pair["failures"];
    const std::string b = pair["baseline"], o = pair["other"];
    doc.Table({"paired failures", "count"}, "lr",
              {{"both fail", Count(f["both"])},
               {"only " + b + " fails", Count(f["only_" + b])},
               {"only " + o + " fails", Count(f["only_" + o])},
               {"neither fails", Count(f["neither"])}});
  }
}

void FaultTable(const ReportContext& x, Doc& doc) {
  std::vector<std::vector<std::string>> faults;
  for (size_t c = 0; c < x.nc; ++c)
    for (const auto& f : x.of(c)["faults"]["first"])
      faults.push_back({Count(f["run"]), x.label(c),
                        "`" + f["status"].get<std::string>() + "`", f["message"].get<std::string>()});
  if (faults.empty()) return;
  for (auto& row : faults) std::replace(row[3].begin(), row[3].end(), '|', '/');
  doc.Paragraph("Runs that did not complete (the first " + std::to_string(kFaultsListed) +
                " per controller; all are in `runs.csv` with their message):");
  doc.Table({"run", "controller", "status", "message"}, "rlll", faults);
}

// The metrics shown as exceedance curves: those of the requirements, then the usual ones.
std::vector<int> CurveMetrics(const Study& study) {
  std::vector<int> metrics;
  auto add = [&](int m) {
    if (std::find(metrics.begin(), metrics.end(), m) == metrics.end()) metrics.push_back(m);
  };
  for (const Requirement& r : study.mc.fail_if) add(r.metric);
  for (int m : {kRmseDeg, kMaxAbsEDeg, kFinalAbsEDeg, kEffort, kTvU}) add(m);
  return metrics;
}

// "2.59 (fails)" for the nominal value of a clause's metric.
std::string NominalVerdict(const Outcome& nominal, const Requirement& r) {
  if (!nominal.ok()) return std::string("did not complete (") + StatusName(nominal.status) + ")";
  const double v = nominal.metrics[static_cast<size_t>(r.metric)];
  return Sig(v, 4, "n/a") + (r.Violated(v) ? " **(fails)**" : " (meets)");
}

void NominalTable(const ReportContext& x, Doc& doc) {
  const auto& fail_if = x.study.mc.fail_if;
  std::vector<std::string> header = {"requirement"};
  for (size_t c = 0; c < x.nc; ++c) {
    header.push_back(x.label(c) + " nominal");
    header.push_back(x.label(c) + " P(fail) [95 % Wilson]");
  }
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> failing;
  for (size_t r = 0; r < fail_if.size(); ++r) {
    std::vector<std::string> row = {"`" + fail_if[r].text + "`"};
    for (size_t c = 0; c < x.nc; ++c) {
      row.push_back(NominalVerdict(x.nominal[c], fail_if[r]));
      const json& clause = x.of(c)["failure"]["clauses"][r];
      row.push_back(Pct(G(clause["probability"])) + " " + PctInterval(clause["wilson95"]));
      if (!x.nominal[c].ok() || fail_if[r].Violated(x.nominal[c].metrics[static_cast<size_t>(fail_if[r].metric)]))
        failing.push_back("the nominal " + x.label(c) + " already fails `" + fail_if[r].text + "`");
    }
    rows.push_back(row);
  }
  if (rows.empty()) return;
  doc.Paragraph("Each requirement at the nominal plant (every input at its nominal value, the study's own sensor "
                "seed) and over the uncertainty set (a clause's probability is over all runs; faults are counted "
                "in `failed` below):");
  doc.Table(header, LeftThenRight(header.size()), rows);
  doc.Paragraph(failing.empty() ? "The nominal plant meets every requirement with every controller."
                                : "Note: " + Join(failing, "; ") +
                                      ", so that requirement's failure probability measures the threshold, not the "
                                      "robustness; the exceedance curves below show every threshold.");
}

void Failures(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Requirements and failures");
  NominalTable(x, doc);
  FailureTable(x, doc);
  PairedFailureTables(x, doc);
  FaultTable(x, doc);
}

// "VALUE (RUN)" of a min or max entry of summary.json.
std::string ValueAndRun(const json& extreme) {
  return Sig(G(extreme["value"]), 4, "n/a") + " (" + Count(extreme["run"]) + ")";
}

// One controller's metric table from its summary.json part `metrics`.
void MetricTable(const json& metrics, Doc& doc) {
  std::vector<std::vector<std::string>> rows;
  for (int m = 0; m < kMetricCount; ++m) {
    const json& s = metrics[MetricName(m)];
    if (s["n"].get<std::uint64_t>() == 0) continue;
    rows.push_back({"`" + std::string(MetricName(m)) + "`", MetricUnit(m), Count(s["n"]), Sig(G(s["mean"]), 4, "n/a"),
                    Interval(s["ci95_mean"]), Sig(G(s["std"]), 3, "n/a"), Sig(G(s["p5"]), 4, "n/a"),
                    Sig(G(s["p50"]), 4, "n/a"),
                    Sig(G(s["p95"]), 4, "n/a"), Sig(G(s["p99"]), 4, "n/a"), ValueAndRun(s["min"]),
                    ValueAndRun(s["max"])});
  }
  doc.Table({"metric", "unit", "n", "mean", "95 % CI", "std", "p5", "p50", "p95", "p99", "min (run)", "max (run)"},
            "llrrrrrrrrrr", rows);
}

void MetricsSection(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Metrics");
  doc.Paragraph("First over the completed runs that kept control, then over every completed run (a run that lost "
                "control has a meaningless overshoot or settling time: it describes the fall, not the controller). "
                "CI: 95 % percentile interval of the mean from " + std::to_string(x.study.mc.bootstrap) +
                " Poisson-bootstrap replicates (fixed seed), which stays within the support of these non-negative "
                "metrics; p5 ... p99: quantiles within 0.1 % relative error (DDSketch); min and max with the run "
                "that gave them.");
  for (size_t c = 0; c < x.nc; ++c) {
    doc.Heading(3, x.label(c) + ", runs that kept control");
    MetricTable(x.of(c)["metrics_kept_control"], doc);
    doc.Heading(3, x.label(c) + ", every completed run");
    MetricTable(x.of(c)["metrics"], doc);
  }
}

void PairedDifferences(const ReportContext& x, Doc& doc) {
  for (const json& pair : x.summary["paired"]) {
    const std::string other = pair["other"];
    doc.Heading(2, "Paired differences `" + pair["difference"].get<std::string>() + "`");
    doc.Paragraph("On the samples where both completed, with the same parameters and the same noise (common random "
                  "numbers): the difference d per sample, its mean with a 95 % CI, quantiles, and the fraction of "
                  "samples where the " + other + " is better (d < 0; lower is better for every metric) with its Wilson interval.");
    std::vector<std::vector<std::string>> rows;
    for (int m = 0; m < kMetricCount; ++m) {
      const json& d = pair["metrics"][MetricName(m)];
      if (d["n"].get<std::uint64_t>() == 0) continue;
      rows.push_back({"`" + std::string(MetricName(m)) + "`", Count(d["n"]), Sig(G(d["mean"]), 4, "n/a"),
                      Interval(d["ci95_mean"]), Sig(G(d["p5"]), 4, "n/a"), Sig(G(d["p50"]), 4, "n/a"),
                      Sig(G(d["p95"]), 4, "n/a"),
                      Pct(G(d["fraction_" + other + "_better"]), 4), PctInterval(d["wilson95_" + other + "_better"]),
                      Pct(G(d["fraction_tied"]), 3)});
    }
    doc.Table({"metric", "n", "mean d", "95 % CI", "p5", "p50", "p95", other + " better", "95 % Wilson", "tied"},
              "lrrrrrrrrr", rows);
  }
}

void Spearman(const ReportContext& x, Doc& doc) {
  const Study& study = x.study;
  if (study.inputs.empty()) return;
  doc.Heading(2, "Which input matters: Spearman rank correlation");
  doc.Paragraph("Spearman's rho of each uncertain input with the metrics, over the completed runs of each "
                "controller (every metric is in `summary.json`). |rho| above about " +
                Sig(2.0 / std::sqrt(static_cast<double>(std::max<std::uint64_t>(2, study.mc.runs))), 2, "n/a") +
                " (2 / sqrt(n)) is unlikely to be chance.");
  const int shown[] = {kRmseDeg, kMaxAbsEDeg, kEffort, kTvU, kSaturatedFraction};
  std::vector<std::string> header = {"input"};
  for (size_t c = 0; c < x.nc; ++c)
    for (int m : shown) header.push_back(x.label(c) + " `" + MetricName(m) + "`");
  std::vector<std::vector<std::string>> rows;
  for (const auto& input : study.inputs) {
    std::vector<std::string> row = {"`" + input.option + "`"};
    for (size_t c = 0; c < x.nc; ++c)
      for (int m : shown) row.push_back(Sig(G(x.of(c)["spearman"][MetricName(m)][input.option]), 2, "n/a"));
    rows.push_back(row);
  }
  doc.Table(header, LeftThenRight(header.size()), rows);
}

// The metrics whose Sobol indices the report shows.
constexpr int kSobolShown[] = {kRmseDeg, kMaxAbsEDeg, kEffort};

std::string IndexWithInterval(const json& value, const json& interval) {
  return Sig(G(value), 3, "n/a") + " " + Interval(interval, 3);
}

void SobolSection(const ReportContext& x, Doc& doc) {
  if (x.sobol_study.is_null()) return;
  const json& sobol = x.sobol_study["sobol"];
  const std::uint64_t n = sobol["base_samples"].get<std::uint64_t>(), k = x.study.inputs.size();
  const std::uint64_t runs = sobol["runs_per_controller"].get<std::uint64_t>();
  doc.Heading(2, "Which input matters: Sobol indices");
  const json& perf = x.sobol_study["performance"];
  const bool own = !x.summary["sobol"].is_null();
  doc.Paragraph(std::string(own ? "This study's runs follow" : "From the study in `sobol/` (the same study with "
                                                               "`mc.sensitivity=sobol`), whose runs follow") +
                " the Saltelli design: N = " + std::to_string(n) + " base samples, k = " + std::to_string(k) +
                " inputs, N (k + 2) = " + std::to_string(runs) + " runs per controller (" + std::to_string(runs * x.nc) +
                " simulations, " +
                Sig(G(perf["wall_s"]), 3, "n/a") + " s wall on " + std::to_string(perf["threads_per_rank"].get<int>()) +
                " thread(s) x " + std::to_string(perf["ranks"].get<int>()) + " rank(s)). First-order index S_i: "
                "the share of the metric's variance explained by input i alone (Saltelli 2010 estimator); total "
                "index ST_i: the share that involves input i, interactions included (Jansen). An ST_i near 0 means "
                "the input could be fixed at any value of its range without changing the metric's spread; ST_i - S_i "
                "is the part from interactions. Brackets: 95 % bootstrap intervals over the base rows (" +
                std::to_string(x.study.mc.bootstrap) + " resamples); estimates a little below 0 are sampling noise "
                "around 0.");
  std::vector<std::string> header = {"input"};
  for (size_t c = 0; c < x.nc; ++c)
    for (int m : kSobolShown) {
      header.push_back(x.label(c) + " S `" + MetricName(m) + "`");
      header.push_back(x.label(c) + " ST `" + MetricName(m) + "`");
    }
  std::vector<std::vector<std::string>> rows;
  for (const auto& input : x.study.inputs) {
    std::vector<std::string> row = {"`" + input.option + "`"};
    for (size_t c = 0; c < x.nc; ++c)
      for (int m : kSobolShown) {
        const json& ix = sobol["controllers"][x.name(c)][MetricName(m)];
        row.push_back(IndexWithInterval(ix["first"][input.option], ix["first_ci95"][input.option]));
        row.push_back(IndexWithInterval(ix["total"][input.option], ix["total_ci95"][input.option]));
      }
    rows.push_back(row);
  }
  doc.Table(header, LeftThenRight(header.size()), rows);
}

// The worst case of `tra worstcase` (DIR/worstcase) beside the worst sample.
void WorstCaseSection(const ReportContext& x, Doc& doc) {
  const json& w = x.worstcase;
  if (w.is_null()) return;
  const std::string metric = w["metric"];
  doc.Heading(2, "Worst case");
  doc.Paragraph("From `worstcase/` (`tra worstcase` on the same study): the largest `" + metric +
                "` over the box of the uncertain inputs (uniform inputs over their range, normal and lognormal ones "
                "within " + FormatDouble(G(w["options"]["worstcase"]["sigma_bound"])) + " sigma), by NLopt's GN_DIRECT_L "
                "then LN_BOBYQA, on the study's sensor noise; its report lists the inputs, `worst_<controller>.ini` "
                "replays them with `tra simulate`. Searched in " + Sig(G(w["wall_s"]), 3, "n/a") + " s.");
  std::vector<std::vector<std::string>> rows;
  for (size_t c = 0; c < x.nc; ++c) {
    if (!w["controllers"].contains(x.name(c))) continue;
    const json& r = w["controllers"][x.name(c)];
    const json& sample = r["worst_sample"];
    std::string inputs;
    for (const auto& [name, value] : r["inputs"].items())
      inputs += (inputs.empty() ? "" : ", ") + name + " = " + Sig(value.get<double>(), 4, "n/a");
    rows.push_back({x.label(c), Sig(G(r["nominal"]), 4, "n/a"), Sig(G(r["worst"]), 4, "n/a"),
                    sample.is_null() ? "-" : Sig(G(sample["value"]), 4, "n/a") + " (run " + Count(sample["run"]) + ")",
                    std::to_string(r["evaluations"].get<long>()), inputs});
  }
  doc.Table({"controller", "nominal", "worst case", "worst Monte Carlo sample", "evaluations", "worst inputs"},
            "lrrrrl", rows);
}

void ControlAuthority(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Control authority");
  doc.Paragraph("With the mass resting at an end stop and phi = 0 the disturbance is f_r = l_max m g / J_m, while the "
                "actuator can oppose at most l u_max: their ratio R = l_max m g / (J_m l u_max) above 1 means that no "
                "controller can hold the roll near level once the mass has slid to the wing tip (the roll then falls "
                "until cos(phi) is small enough, or the mass leaves the stop). Nominal R = " +
                Sig(x.pass.nominal_ratio, 3) + ". Completed runs by R, with the fraction that lost control "
                "(|phi - phi_d| > " + Sig(x.study.mc.lost_control_deg, 3) + " deg) and that failed the requirements:");
  std::vector<std::string> header = {"R"};
  for (size_t c = 0; c < x.nc; ++c) {
    header.push_back(x.label(c) + " runs");
    header.push_back(x.label(c) + " lost control");
    header.push_back(x.label(c) + " failed");
  }
  std::vector<std::vector<std::string>> rows;
  for (size_t b = 0; b < kAuthorityBins; ++b) {
    const auto& bin = x.pass.authority[b];
    std::vector<std::string> row = {AuthorityBinLabel(b)};
    for (size_t c = 0; c < x.nc; ++c) {
      const double n = static_cast<double>(bin.completed[c]);
      row.push_back(std::to_string(bin.completed[c]));
      row.push_back(bin.completed[c] ? Pct(bin.lost[c] / n) : "-");
      row.push_back(bin.completed[c] ? Pct(bin.failed[c] / n) : "-");
    }
    rows.push_back(row);
  }
  doc.Table(header, LeftThenRight(header.size()), rows);
}

// A figure of the report and its caption.
struct ReportFigure {
  plot::FigureSpec spec;
  std::string caption;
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
  return pass.stride > 1 ? " (every " + std::to_string(pass.stride) + "th run shown)" : "";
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
    if (c < x.nominal.size() && x.nominal[c].ok() && std::isfinite(x.nominal[c].metrics[static_cast<size_t>(m)]))
      marks += "set arrow from " + General(x.nominal[c].metrics[static_cast<size_t>(m)], 7, "") + ", graph 0 to " +
               General(x.nominal[c].metrics[static_cast<size_t>(m)], 7, "") + ", graph 1 nohead dt 3 lw 2 lc rgb '" +
               colour + "'\n";
  }
  if (plot.empty()) return;
  for (const Requirement& r : x.study.mc.fail_if)
    if (r.metric == m)
      marks += "set arrow from " + General(r.threshold, 7, "") + ", graph 0 to " + General(r.threshold, 7, "") +
               ", graph 1 nohead dt 2 lw 1.5 lc rgb '#000000'\n";
  f.body += "set xlabel " + GnuplotQuote("threshold x of " + metric + " [" + MetricUnit(m) + "]") +
            " noenhanced\nset ylabel 'P(" + metric + " > x)' noenhanced\nset logscale y\nset key top right\n" +
            std::string(lo > 0 && hi / lo > 30 ? "set logscale x\n" : "") + marks + plot + "\n";
  figures.push_back({f, "Exceedance curve P(`" + metric + "` > x) per controller over all " +
                            std::to_string(x.study.mc.runs) + " runs (a run that did not complete counts as "
                            "exceeding), with its pointwise 95 % Wilson band; read at x it is the failure probability "
                            "of the requirement `" + metric + " > x`. Dotted: the nominal plant's value per "
                            "controller; dashed: the study's threshold, if any."});
}

void ExceedanceFigures(const ReportContext& x, std::vector<ReportFigure>& figures) {
  for (int m : CurveMetrics(x.study)) ExceedanceFigure(x, m, figures);
}

// Histogram of the paired difference of each pair.
void DifferenceFigures(const ReportContext& x, std::vector<ReportFigure>& figures) {
  for (size_t p = 0; p < x.pass.diff.size(); ++p) {
    const auto& h = x.pass.diff[p];
    const std::string title = "Paired RMSE difference " + x.summary["paired"][p]["difference"].get<std::string>() +
                              " on the same samples and noise";
    plot::FigureSpec f =
        ReportFigureSpec(p > 0 ? "rmse_difference" + std::to_string(p) : "rmse_difference", title);
    std::vector<std::vector<std::string>> rows;
    const double width = (h.hi - h.lo) / static_cast<double>(h.counts.size());
    for (size_t b = 0; b < h.counts.size(); ++b)
      rows.push_back({General(h.lo + (static_cast<double>(b) + 0.5) * width, 7, ""), std::to_string(h.counts[b])});
    f.data = DataBlock("hist", rows);
    const json& pair = x.summary["paired"][p];
    const std::string diff = pair["difference"];
    f.body += "set xlabel 'paired difference of the RMSE, " + diff + " [deg]'\nset ylabel 'samples'\n"
              "set style fill solid 0.6 border lc rgb '#333333'\nset boxwidth " + General(width * 0.95, 7, "") + "\n"
              "set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lw 1.5 lc rgb '#000000'\n"
              "plot $hist using 1:2 with boxes lc rgb '" + kColours[(p + 1) % 6] + "' notitle\n";
    std::string caption = "Histogram of the paired RMSE difference " + diff +
                          " over the samples where both completed (negative: the " +
                          pair["other"].get<std::string>() + " is better).";
    if (h.below + h.above)
      caption += " " + std::to_string(h.below + h.above) + " samples outside [" + Sig(h.lo, 4, "n/a") + ", " +
                 Sig(h.hi, 4, "n/a") +
                 "] are counted in the edge bins.";
    figures.push_back({f, caption});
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
              ", median, 25-75 % and 5-95 % bands over " + Count(x.of(c)["ok"]) +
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
                            "relative error of the error phi - phi_d)."});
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
                        "with the RMSE" + Shown(x.pass) + "."});
}

// The largest |phi| against the authority ratio.
void AuthorityFigure(const ReportContext& x, std::vector<ReportFigure>& figures) {
  plot::FigureSpec f = ReportFigureSpec("authority", "Largest tracking error against the control-authority ratio");
  std::string plot;
  for (size_t c = 0; c < x.nc; ++c) {
    const std::string name = "auth" + std::to_string(c);
    if (!AddPoints(f, name, x.pass.ratio, x.pass.max_phi[c])) continue;
    AddCurve(plot, "$" + name + " using 1:2 with points pt " + (c ? "6" : "7") + " ps " + (c ? "0.7" : "0.45") +
                       " lc rgb '" + kColours[c % 6] + "' title '" + x.label(c) + "'");
  }
  f.body += "set xlabel 'control-authority ratio R = l_{max} m g / (J_m l u_{max})'\nset ylabel 'max |phi - phi_d| [deg]'\n"
            "set key outside right top\nset arrow from 1, graph 0 to 1, graph 1 nohead dt 2 lw 1.5 lc rgb '#000000'\n"
            "set arrow from graph 0, first " + General(x.study.mc.lost_control_deg, 7, "") + " to graph 1, first " +
            General(x.study.mc.lost_control_deg, 7, "") +
            " nohead dt 3 lw 1 lc rgb '#555555'\n" + plot + "\n";
  figures.push_back({f, "Largest |phi - phi_d| of each run against its control-authority ratio R" + Shown(x.pass) +
                            ": to the right of R = 1 (dashed) the rotors cannot hold the mass at the wing tip; the "
                            "dotted line is the loss-of-control bound `mc.lost_control_deg` = " +
                            Sig(x.study.mc.lost_control_deg, 3) + " deg."});
}

// The worst runs of controller c, re-simulated: their CSV into DIR/worst and one figure.
void WorstFigure(const ReportContext& x, size_t c, std::vector<ReportFigure>& figures) {
  const json& worst = x.of(c)["worst_rmse_deg"];
  if (worst.empty()) return;
  plot::FigureSpec f =
      ReportFigureSpec("worst_" + x.name(c), "The runs with the largest RMSE for the " + x.label(c) + ", re-simulated");
  std::string plot;
  int k = 0;
  for (const auto& w : worst) {
    const std::uint64_t run = w["run"].get<std::uint64_t>();
    const WorstRun sim = Resimulate(x.study, run);
    std::vector<std::string> header = {"t", "phi_ref_deg"};
    for (size_t o = 0; o < x.nc; ++o)
      for (const char* q : {"phi_deg", "u", "l_m"}) header.push_back(x.name(o) + "_" + q);
    WriteFileAtomically(x.dir + "/worst/run" + std::to_string(run) + ".csv", CsvText(header, sim.rows));
    const std::string name = "w" + std::to_string(k);
    f.data += DataBlock(name, sim.rows);
    const std::string colour = kColours[(k + 2) % 6];
    AddCurve(plot, "$" + name + " using 1:" + std::to_string(3 + 3 * c) + " with lines lw 2 lc rgb '" + colour +
                       "' title '" + x.label(c) + " run " + std::to_string(run) + " (RMSE " +
                       Sig(G(w["rmse_deg"]), 3, "n/a") + " deg)'");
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
                            "and noise (dotted); data in `worst/`."});
}

// Bars of S_i and ST_i of the RMSE per input and controller, with their intervals.
void SobolFigure(const ReportContext& x, std::vector<ReportFigure>& figures) {
  if (x.sobol_study.is_null()) return;
  const json& sobol = x.sobol_study["sobol"];
  plot::FigureSpec f = ReportFigureSpec("sobol_rmse_deg", "Sobol indices of the RMSE of phi per input");
  const size_t k = x.study.inputs.size(), bars = 2 * x.nc;
  const double width = 0.8 / static_cast<double>(bars);
  std::string plot, xtics = "set xtics (";
  for (size_t i = 0; i < k; ++i)
    xtics += (i ? ", " : "") + GnuplotQuote(x.study.inputs[i].option) + " " + std::to_string(i);
  for (size_t c = 0; c < x.nc; ++c) {
    const json& ix = sobol["controllers"][x.name(c)]["rmse_deg"];
    for (int total = 0; total < 2; ++total) {
      std::vector<std::vector<std::string>> rows;
      const size_t bar = 2 * c + static_cast<size_t>(total);
      for (size_t i = 0; i < k; ++i) {
        const std::string& name = x.study.inputs[i].option;
        const json& v = ix[total ? "total" : "first"][name];
        const json& ci = ix[total ? "total_ci95" : "first_ci95"][name];
        const double at = static_cast<double>(i) - 0.4 + (static_cast<double>(bar) + 0.5) * width;
        rows.push_back({General(at, 7, ""), General(G(v), 7, ""), General(G(ci[0]), 7, ""), General(G(ci[1]), 7, "")});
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
            "]\nset yrange [-0.05:1]\nset ylabel 'index'\nset key top right\n" +
            plot + "\n";
  figures.push_back({f, "First-order (S, filled) and total (ST, hatched) Sobol indices of `rmse_deg` per input and "
                        "controller, with their 95 % bootstrap intervals; N = " +
                            std::to_string(sobol["base_samples"].get<std::uint64_t>()) + " base samples."});
}

// Every figure, drawn into DIR/figures and shown with its caption.
void Figures(const ReportContext& x, const std::string& gnuplot, Doc& doc, std::ostream& log) {
  doc.Heading(2, "Figures");
  std::vector<ReportFigure> figures;
  ExceedanceFigures(x, figures);
  DifferenceFigures(x, figures);
  EnvelopeFigure(x, figures);
  if (x.influential >= 0) InputFigure(x, figures);
  if (!x.pass.ratio.empty()) AuthorityFigure(x, figures);
  SobolFigure(x, figures);
  EnsureWritableDir(x.dir + "/worst");
  for (size_t c = 0; c < x.nc; ++c) WorstFigure(x, c, figures);
  const std::string figures_dir = x.dir + "/figures";
  for (const auto& [spec, caption] : figures) {
    plot::DrawFigure(spec, figures_dir, gnuplot);
    doc.Figure("figures/" + spec.stem + ".png", ReadFile(figures_dir + "/" + spec.stem + ".png"), caption);
    log << "wrote " << figures_dir << "/" << spec.stem << ".png\n";
  }
}

std::string IntegratorText(const SimParams& sim) {
  if (sim.method == Method::kDopri5)
    return "the explicit Dormand-Prince 5(4) of `src/sim/dopri5` (`sim.method=dopri5`; it agrees with CVODE on every "
           "row of a study within 1e-6 max(1, |value|), `tests/montecarlo/engine_test.cpp`)";
  return std::string("SUNDIALS CVODE ") + (sim.method == Method::kBdf ? "BDF" : "Adams") + " (`sim.method=" +
         (sim.method == Method::kBdf ? "bdf" : "adams") + "`)";
}

void MethodSection(const ReportContext& x, Doc& doc) {
  doc.Heading(2, "Method");
  const SimParams& sim = x.study.base.sim;
  doc.List({
      "Every simulation is integrated by " + IntegratorText(sim) + " at rtol " + FormatDouble(sim.rtol) + ", atol " +
          FormatDouble(sim.atol) + ", with every discontinuity of the plant (the mass's stick, break-away, reversal and "
          "end stops) located by root finding.",
      "Run i's inputs and sensor-noise seed are functions of (`mc.seed`, i) alone (splitmix64 counters; "
      "`src/montecarlo/random.hpp`), so the results do not depend on the number of threads or MPI ranks, on the "
      "scheduling or on interruptions; `runs.csv` records each run's seed and sampled values.",
      std::string("Sampling `") + SamplingName(x.study.mc.sampling) +
          "`: `random` draws independent uniforms; `lhs` places the runs one per stratum of width 1/n in every input "
          "(a Feistel permutation per input, keyed by the seed); `sobol` uses Boost.Random's Sobol points with a random "
          "digital shift per input, which keeps their stratification and makes every point uniform, so means are "
          "unbiased. The uniforms go through each distribution's inverse CDF. The confidence intervals use the "
          "independent-sampling formula, which is exact for `random` and conservative for `lhs` and `sobol` (their "
          "estimates vary less).",
      "Paired comparison: every controller runs on the same parameters and the same noise sequence of each sample "
      "(common random numbers), so the differences are much more precise than a comparison of two separate studies.",
      "Loss of control is classified first: a completed run whose largest |phi(t_k) - phi_d(t_k)| exceeds "
      "`mc.lost_control_deg` has lost control (column `lost_control` of `runs.csv`); its probability is over the "
      "completed runs, with a Wilson interval, and the metrics are summarised over the runs that kept control and, "
      "separately, over every completed run.",
      "Mean, standard deviation, min and max: Welford's one-pass update in run order. 95 % interval of a metric's "
      "mean: the 2.5 and 97.5 % percentiles of " + std::to_string(x.study.mc.bootstrap) +
          " Poisson-bootstrap replicate means (each run weighted by a Poisson(1) count drawn from (`mc.seed`, run, "
          "replicate), in the second pass over `runs.csv`), which cannot leave the support of a non-negative metric; "
          "paired differences: mean -+ t(0.975, n-1) s/sqrt(n). Probabilities: Wilson score intervals.",
      "Quantiles (p5, p50, p95, p99, the ECDF, the phi(t) band): DDSketch, a streaming quantile sketch with a "
      "relative-accuracy guarantee (0.1 % for the metrics, 0.5 % for the envelope), whose memory depends on the range "
      "of the values and not on the number of runs. The exact per-run values are in `runs.csv`.",
      "Spearman's rho needs ranks: after the runs, a second pass over `runs.csv` ranks each value by its mid-rank in "
      "the sketch of the first pass (values in one 0.1 % bin count as tied) and accumulates the Pearson correlation of "
      "the ranks; memory stays bounded.",
      "A run that does not complete (integrator failure, non-finite state, sampled parameters refused by the model) "
      "is kept in `runs.csv` with its status and message, counted in the failure probability and left out of the "
      "metric statistics, which are over completed runs.",
  });
  if (x.summary.contains("crosscheck")) {
    const json& c = x.summary["crosscheck"];
    std::string text = "Cross-check (`mc.crosscheck`): " + std::to_string(c["runs"].size()) +
                       " samples spread over the runs simulated again with SUNDIALS CVODE Adams at the same "
                       "tolerances: phi within " + Scientific(G(c["max_phi_difference_rad"]), 2) +
                       " rad and l_m within " +
                       Scientific(G(c["max_l_m_difference_m"]), 2) + " m of this study's on every grid row";
    if (c.contains("largest_relative_metric_difference"))
      text += "; the largest relative difference of a metric: " +
              c["largest_relative_metric_difference"]["metric"].get<std::string>() + " " +
              Scientific(G(c["largest_relative_metric_difference"]["relative"]), 2);
    text += c["passed"].get<bool>() ? " (within the contract of 1e-6 rad and 1e-6 m)."
                                    : " (**beyond the contract of 1e-6 rad and 1e-6 m**).";
    doc.Paragraph(text);
  }
}

void Performance(const ReportContext& x, Doc& doc) {
  const json& perf = x.perf;
  doc.Heading(2, "Performance");
  doc.Paragraph(std::to_string(x.study.mc.runs) + " samples x " + std::to_string(x.nc) + " controllers: wall time " +
                Sig(G(perf["wall_s"]), 4, "n/a") + " s over " + std::to_string(perf["sessions"].get<int>()) +
                " session(s); last session " + Sig(G(perf["runs_per_s"]), 4, "n/a") + " samples/s (" +
                Sig(G(perf["simulations_per_s"]), 4, "n/a") + " simulations/s) on " +
                std::to_string(perf["threads_per_rank"].get<int>()) + " thread(s) x " +
                std::to_string(perf["ranks"].get<int>()) + " rank(s).");
}

// `own` if it holds `key`, else the JSON file at `path` if it exists and holds it, else null.
json SubStudy(const std::string& path, const json& own, const char* key) {
  if (own.is_object() && own.contains(key)) return own;
  if (!fs::exists(path)) return json();
  json j = json::parse(ReadFile(path));
  return j.is_object() && j.contains(key) ? j : json();
}

// The nominal plant with every controller: study.base as it is (its own sensor.seed).
std::vector<Outcome> NominalOutcomes(const Study& study) {
  Simulator simulator;
  std::vector<Outcome> out;
  for (ControllerType c : study.mc.controllers) out.push_back(SimulateParams(WithController(study.base, c), simulator, {}));
  return out;
}

}  // namespace

void WriteReport(const Study& study, const std::string& dir, const ReportOptions& options, std::ostream& log) {
  const json summary = json::parse(ReadFile(dir + "/" + kSummaryJson));
  const std::string runs_csv = dir + "/" + kRunsCsv;
  if (!fs::exists(runs_csv)) throw std::runtime_error(runs_csv + ": missing (is the study finished?)");
  if (options.figures) {
    plot::CheckGnuplot(options.gnuplot);
    EnsureWritableDir(dir + "/figures");
  }
  const int influential = MostInfluentialInput(study, summary);
  const PassData pass = CollectPass(study, runs_csv, summary, influential);
  const ReportContext x{study,
                        dir,
                        summary,
                        summary["controllers"],
                        summary["performance"],
                        study.mc.controllers.size(),
                        influential,
                        pass,
                        study.mc.origin.empty() ? dir + "/study.ini" : study.mc.origin,
                        NominalOutcomes(study),
                        SubStudy(dir + "/sobol/" + kSummaryJson, summary, "sobol"),
                        SubStudy(dir + "/worstcase/summary.json", json(), "controllers")};
  Doc doc;
  Introduction(x, doc);
  Findings(x, doc);
  UncertaintySet(x, doc);
  Failures(x, doc);
  MetricsSection(x, doc);
  PairedDifferences(x, doc);
  Spearman(x, doc);
  SobolSection(x, doc);
  WorstCaseSection(x, doc);
  ControlAuthority(x, doc);
  if (options.figures) Figures(x, options.gnuplot, doc, log);
  MethodSection(x, doc);
  Performance(x, doc);
  WriteFileAtomically(dir + "/report.md", doc.markdown());
  WriteFileAtomically(dir + "/report.html", doc.Html(study.mc.title));
  log << "wrote " << dir << "/report.md and " << dir << "/report.html\n";
}

}  // namespace tra::montecarlo
