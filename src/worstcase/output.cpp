#include "worstcase/output.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/folder_lock.hpp"
#include "base/format.hpp"
#include "base/input_file.hpp"
#include "base/number.hpp"
#include "base/parallel.hpp"
#include "base/text.hpp"
#include "model/options.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/json_number.hpp"

namespace tra::worstcase {
namespace {

using ojson = nlohmann::ordered_json;

// The largest runs.csv --compare takes: about ten million runs of two
// controllers. The file is read a row at a time; the bound refuses a runaway file.
constexpr std::size_t kMaxRunsCsvBytes = std::size_t{4} << 30;

void Consider(SampleWorst& w, const montecarlo::Outcome& out, int metric, std::uint64_t run) {
  if (!out.ok()) return;
  const double v = out.metrics[static_cast<size_t>(metric)];
  if (!std::isfinite(v)) return;
  ++w.samples;
  if (!w.present || v > w.value) {
    w.present = true;
    w.value = v;
    w.run = run;
  }
}

// " deg" for a metric with a unit, "" for one without.
std::string UnitOf(const std::string& metric) {
  const std::string unit = montecarlo::MetricUnit(montecarlo::FindMetric(metric));
  return unit == "-" ? "" : " " + unit;
}

// A value of the metric in prose and tables: four significant digits.
std::string Value(double v) { return Sig(v, 4, "n/a"); }

// The two bounds of a range with as many significant digits (at least 4) as tell them apart.
std::pair<std::string, std::string> Range(double lo, double hi) {
  for (int digits = 4; digits < 17; ++digits)
    if (lo == hi || General(lo, digits) != General(hi, digits)) return {General(lo, digits), General(hi, digits)};
  return {FormatDouble(lo), FormatDouble(hi)};
}

std::string StudyFileOf(const montecarlo::Study& study, const Search& search, const std::string& metric) {
  const Maximum& m = search.found;
  const Params p = ParamsAt(study, m.inputs, search.controller);
  std::string s = "# The largest " + metric + " found for controller " + ControllerName(search.controller) +
                  " by tra worstcase (" + metric + " = " + FormatDouble(m.value) + ").\n" +
                  "# tra simulate THIS_FILE --out DIR replays it.\n";
  for (size_t j = 0; j < study.inputs.size(); ++j)
    s += "#   " + study.inputs[j].option + " = " + FormatDouble(m.inputs[j]) + "\n";
  return s + "\n" + ToIni(p);
}

// Inputs on a bound of the box: "mass.m (upper bound)".
std::vector<std::string> OnBounds(const montecarlo::Study& study, const Box& box, const Search& search) {
  std::vector<std::string> on;
  const std::vector<double>& x = search.found.inputs;
  for (size_t j = 0; j < study.inputs.size() && j < x.size(); ++j) {
    const double span = box.hi[j] - box.lo[j];
    if (x[j] <= box.lo[j] + 1e-4 * span) on.push_back("`" + study.inputs[j].option + "` (lower bound)");
    if (x[j] >= box.hi[j] - 1e-4 * span) on.push_back("`" + study.inputs[j].option + "` (upper bound)");
  }
  return on;
}

ojson EvidenceJson(const Evidence& e) {
  ojson j;
  j["evaluations"] = e.evaluations;
  j["usable"] = e.usable;
  j["design_points"] = e.design_points;
  j["vertices"] = e.vertices;
  j["global_evals"] = e.global_evals;
  j["polishes"] = e.polishes;
  j["distinct_maxima"] = e.distinct_maxima;
  j["polishes_within_1pct"] = e.polishes_within_1pct;
  j["check"] = {{"points", e.check.points},
                {"largest", montecarlo::JsonNumber(e.check.largest)},
                {"worse_than_found", e.check.worse_than_found},
                {"found_before", montecarlo::JsonNumber(e.check.found_before)},
                {"improved", e.check.improved}};
  return j;
}

std::string Report(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                   const std::vector<Search>& searches, const std::vector<SampleWorst>& samples,
                   const std::string& source, double wall_s, int threads) {
  const SearchOptions& o = options.search;
  const std::string metric = "`" + options.metric + "`";
  std::string s = "# Largest " + metric + " found: " + study.mc.title + "\n\n";
  s += "The largest " + metric + " found over the box of the uncertain inputs (uniform and truncnormal inputs over "
       "their support, normal and lognormal ones within " + FormatDouble(options.sigma_bound) +
       " sigma), every run on the study's sensor noise (sensor.seed = " + std::to_string(study.base.sensor.seed) +
       "). A search can show that a value is reached, not that none is larger: what it found is stated with its "
       "evidence. The search, per controller: a design over the box (its centre, every vertex when there are at "
       "most " + std::to_string(o.max_vertices) + ", and " + std::to_string(o.design_points) +
       " digitally shifted Sobol points), NLopt's GN_DIRECT_L (" + std::to_string(o.global_evals) +
       " evaluations), " + std::to_string(o.polishes) + " LN_BOBYQA polishes (" + std::to_string(o.local_evals) +
       " evaluations each) from the best points found that lie at least " + FormatDouble(o.distinct_distance) +
       " apart (normalised distance: on the box scaled to the unit cube, divided by sqrt(d)), then a check: " +
       std::to_string(o.check_points) + " Latin hypercube points drawn independently of the design (worstcase.seed = " +
       std::to_string(o.seed) + "), and a polish from the worst of them if it beats the case found. Searched in " +
       Sig(wall_s, 3) + " s on " + std::to_string(threads) + " thread" + (threads == 1 ? "" : "s") + ".\n\n";
  std::vector<std::vector<std::string>> rows;
  for (size_t j = 0; j < study.inputs.size(); ++j) {
    const auto [lo, hi] = Range(box.lo[j], box.hi[j]);
    rows.push_back({"`" + study.inputs[j].option + "`", "[" + lo + ", " + hi + "]", box.why[j]});
  }
  s += MarkdownTable({"input", "box", "why"}, "lll", rows) + "\n";
  for (const Search& r : searches)
    s += "- " + std::string(ControllerLabel(r.controller)) + ": " + Headline(options, r) + ".\n";
  rows.clear();
  for (size_t c = 0; c < searches.size(); ++c) {
    const Search& r = searches[c];
    const SampleWorst& w = samples.size() > c ? samples[c] : SampleWorst();
    rows.push_back({ControllerLabel(r.controller), Value(r.nominal_value), Value(r.found.value),
                    w.present ? Value(w.value) + " (run " + std::to_string(w.run) + " of " + std::to_string(w.samples) + ")"
                              : std::string("-"),
                    Join(OnBounds(study, box, r))});
  }
  s += "\n" + MarkdownTable({"controller", "nominal", "largest found", "worst Monte Carlo sample", "inputs on a bound"},
                            "lrrrl", rows);
  s += "\n" + (source.empty() ? std::string("No Monte Carlo samples were compared.")
                              : "Monte Carlo samples from " + source + ".") +
       " The inputs of each controller's largest case are in `worst_<controller>.ini` (`tra simulate` replays "
       "them), every evaluation in `history.csv`.\n\n## Evidence\n\n";
  rows.clear();
  for (const Search& r : searches) {
    const Evidence& e = r.found.evidence;
    rows.push_back({ControllerLabel(r.controller), std::to_string(e.evaluations), std::to_string(e.vertices),
                    std::to_string(e.design_points), std::to_string(e.global_evals), std::to_string(e.polishes),
                    std::to_string(e.distinct_maxima), std::to_string(e.polishes_within_1pct),
                    std::to_string(e.check.points), Value(e.check.largest), std::to_string(e.check.worse_than_found)});
  }
  s += MarkdownTable({"controller", "evaluations", "vertices", "design points", "global", "polishes",
                      "distinct maxima", "polishes within 1 %", "check points", "check largest", "check points worse"},
                     "lrrrrrrrrrr", rows);
  s += "\nThe polishes (distinct maxima: their end points clustered at distance " + FormatDouble(o.distinct_distance) +
       ", numbered by value from 1):\n\n";
  rows.clear();
  for (const Search& r : searches)
    for (size_t i = 0; i < r.found.polishes.size(); ++i) {
      const Polish& p = r.found.polishes[i];
      rows.push_back({ControllerLabel(r.controller), std::to_string(i + 1), Value(p.start_value), Value(p.end_value),
                      std::to_string(p.evaluations), std::to_string(p.cluster + 1), p.stop});
    }
  s += MarkdownTable({"controller", "polish", "from", "to", "evaluations", "maximum", "stop"}, "lrrrrrl", rows);
  s += "\n## Inputs of the largest case found\n\n";
  std::vector<std::string> header = {"input"};
  for (const Search& r : searches) header.push_back(std::string(ControllerLabel(r.controller)) + " largest found");
  rows.clear();
  for (size_t j = 0; j < study.inputs.size(); ++j) {
    std::vector<std::string> row = {"`" + study.inputs[j].option + "`"};
    for (const Search& r : searches) row.push_back(General(r.found.inputs[j], 5));
    rows.push_back(row);
  }
  s += MarkdownTable(header, "l" + std::string(searches.size(), 'r'), rows);
  return s;
}

}  // namespace

std::string Headline(const WorstcaseOptions& options, const Search& search) {
  const Maximum& m = search.found;
  const Evidence& e = m.evidence;
  const std::string unit = UnitOf(options.metric);
  std::string s = "largest found " + Value(m.value) + unit + " in " + std::to_string(e.evaluations) + " evaluations";
  if (e.polishes > 0)
    s += "; " + std::to_string(e.polishes_within_1pct) + " of " + std::to_string(e.polishes) +
         " polishes agree within 1 % (ending at " + std::to_string(e.distinct_maxima) + " distinct local maxim" +
         (e.distinct_maxima == 1 ? "um)" : "a)");
  else
    s += "; no polish";
  if (e.usable < e.evaluations)
    s += "; " + std::to_string(e.evaluations - e.usable) + " of the " + std::to_string(e.evaluations) +
         " evaluations did not complete";
  const Check& c = e.check;
  if (c.points == 0)
    s += "; no space-filling check";
  else if (c.worse_than_found == 0)
    s += "; none of " + std::to_string(c.points) + " space-filling check points is worse";
  else
    s += "; " + std::to_string(c.worse_than_found) + " of " + std::to_string(c.points) +
         " space-filling check points were worse than the search's " + Value(c.found_before) + unit +
         (c.improved ? ", and the check improved the result by a polish from the worst of them" : "");
  return s;
}

std::vector<SampleWorst> WorstOfRunsCsv(const montecarlo::Study& study, const WorstcaseOptions& options,
                                        const std::string& path) {
  const bool folder = std::filesystem::is_directory(path);
  const std::string file = folder ? path + "/runs.csv" : path;
  std::vector<SampleWorst> worst(study.mc.controllers.size());
  const int metric = montecarlo::FindMetric(options.metric);
  try {
    const std::string parent = std::filesystem::path(path).parent_path().string();
    LockFolderForReading(folder ? path : parent.empty() ? "." : parent);
    // Refuses a FIFO, a device or a file past the bound at once, before the rows are read.
    InputFile(file, "runs.csv", kMaxRunsCsvBytes);
    montecarlo::ReadRunsCsv(file, study, std::numeric_limits<std::uint64_t>::max(), [&](const montecarlo::RunRecord& r) {
      for (size_t c = 0; c < worst.size(); ++c) Consider(worst[c], r.outcomes[c], metric, r.run);
    });
  } catch (const std::runtime_error& e) {
    throw UsageError(std::string("--compare: ") + e.what());
  }
  return worst;
}

std::vector<SampleWorst> WorstOfSamples(const montecarlo::Study& study, const WorstcaseOptions& options,
                                        std::uint64_t samples, int threads) {
  montecarlo::Study mc = study;
  mc.mc.runs = samples;
  mc.mc.sensitivity = montecarlo::Sensitivity::kSpearman;
  const montecarlo::Sampler sampler = montecarlo::StudySampler(mc);
  std::vector<montecarlo::RunRecord> records(samples);
  std::vector<Simulator> simulators(static_cast<size_t>(threads));
  ParallelFor(static_cast<long>(samples), threads, [&](long i, int worker) {
    records[static_cast<size_t>(i)] = montecarlo::SimulateSample(mc, sampler, static_cast<std::uint64_t>(i),
                                                                 simulators[static_cast<size_t>(worker)], {});
  });
  std::vector<SampleWorst> worst(study.mc.controllers.size());
  const int metric = montecarlo::FindMetric(options.metric);
  for (const auto& r : records)
    for (size_t c = 0; c < worst.size(); ++c) Consider(worst[c], r.outcomes[c], metric, r.run);
  return worst;
}

void WriteWorstcase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                    const std::vector<Search>& searches, const std::vector<SampleWorst>& samples,
                    const std::string& source, double wall_s, int threads, const std::string& dir) {
  EnsureWritableDir(dir);
  FileSet files;
  files.Add(dir + "/history.csv", HistoryCsv(study, options, searches));
  ojson j;
  j["metric"] = options.metric;
  j["study_hash"] = montecarlo::StudyHash(study);  // the Monte Carlo report includes the folder only with its study's hash
  j["options"] = ojson::parse(WorstcaseTable().Json(options).dump());
  j["noise_seed"] = study.base.sensor.seed;
  j["budget"] = EvaluationBudget(options.search, box.dimensions());  // the most evaluations per controller
  ojson per;
  for (size_t c = 0; c < searches.size(); ++c) {
    const Search& r = searches[c];
    const Maximum& m = r.found;
    files.Add(dir + "/worst_" + ControllerName(r.controller) + ".ini", StudyFileOf(study, r, options.metric));
    ojson o;
    o["headline"] = Headline(options, r);
    o["nominal"] = montecarlo::JsonNumber(r.nominal_value);
    o["worst"] = montecarlo::JsonNumber(m.value);
    ojson inputs;
    for (size_t i = 0; i < study.inputs.size() && i < m.inputs.size(); ++i) inputs[study.inputs[i].option] = m.inputs[i];
    o["inputs"] = inputs;
    o["evaluations"] = m.history.size();
    o["evidence"] = EvidenceJson(m.evidence);
    o["first_refusal"] = m.first_refusal.empty() ? ojson(nullptr) : ojson(m.first_refusal);
    ojson polishes = ojson::array();
    for (const Polish& p : m.polishes)
      polishes.push_back({{"from_eval", p.start_index},
                          {"from", montecarlo::JsonNumber(p.start_value)},
                          {"to", montecarlo::JsonNumber(p.end_value)},
                          {"evaluations", p.evaluations},
                          {"maximum", p.cluster + 1},
                          {"stop", p.stop}});
    o["polishes"] = polishes;
    o["stop"] = m.stop;
    const SampleWorst& w = samples.size() > c ? samples[c] : SampleWorst();
    o["worst_sample"] = w.present ? ojson{{"value", w.value}, {"run", w.run}, {"samples", w.samples}} : ojson(nullptr);
    per[ControllerName(r.controller)] = o;
  }
  j["controllers"] = per;
  j["samples_from"] = source;
  j["wall_s"] = wall_s;
  j["threads"] = threads;
  files.Add(dir + "/report.md", Report(study, options, box, searches, samples, source, wall_s, threads));
  files.Add(dir + "/summary.json", j.dump(2) + "\n");
  files.Commit();
}

}  // namespace tra::worstcase
