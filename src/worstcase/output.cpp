#include "worstcase/output.hpp"

#include <algorithm>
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
#include "io/study_requirements.hpp"
#include "model/options.hpp"
#include "montecarlo/run.hpp"
#include "montecarlo/json_number.hpp"

namespace tra::worstcase {
namespace {

using ojson = nlohmann::ordered_json;

// The largest runs.csv --compare takes: about ten million runs of two
// controllers. The file is read a row at a time; the bound refuses a runaway file.
constexpr std::size_t kMaxRunsCsvBytes = std::size_t{4} << 30;

// What a sample is compared by: metric `metric`, the larger the worse, or
// (requirement >= 0) the rho of study requirement `requirement`, the lower
// the worse, -inf for a run that did not complete.
struct Compared {
  int metric = 0;
  int requirement = -1;
};

Compared ComparedOf(const montecarlo::Study& study, const WorstcaseOptions& options) {
  return {montecarlo::FindMetric(options.metric), FindRequirement(study, options)};
}

void Consider(SampleWorst& w, const montecarlo::Outcome& out, const Compared& by, std::uint64_t run) {
  if (by.requirement >= 0) {
    const double rho = out.ok() && static_cast<size_t>(by.requirement) < out.robustness.size()
                           ? out.robustness[static_cast<size_t>(by.requirement)]
                           : -std::numeric_limits<double>::infinity();
    if (std::isnan(rho)) return;
    ++w.samples;
    if (!w.present || rho < w.value) {
      w.present = true;
      w.value = rho;
      w.run = run;
    }
    return;
  }
  if (!out.ok()) return;
  const double v = out.metrics[static_cast<size_t>(by.metric)];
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

// A value of the search's objective as reported: the metric, or for a
// requirement search rho (the objective maximised is -rho).
std::string Shown(const Search& search, double objective) {
  return search.falsification ? requirements::RobustnessText(-objective) : Value(objective);
}

// A worst value (Search::value, a sample's) as text: the metric's four digits, or rho's six, "inf", "-inf".
std::string WorstText(bool falsification, double v) {
  return falsification ? requirements::RobustnessText(v) : Value(v);
}

// A worst value in JSON: a number or null, for a rho also "inf" and "-inf".
ojson WorstJson(bool falsification, double v) {
  return falsification ? ojson::parse(requirements::RobustnessJson(v).dump()) : montecarlo::JsonNumber(v);
}

// The two bounds of a range with as many significant digits (at least 4) as tell them apart.
std::pair<std::string, std::string> Range(double lo, double hi) {
  for (int digits = 4; digits < 17; ++digits)
    if (lo == hi || General(lo, digits) != General(hi, digits)) return {General(lo, digits), General(hi, digits)};
  return {FormatDouble(lo), FormatDouble(hi)};
}

std::string StudyFileOf(const montecarlo::Study& study, const Search& search, const WorstcaseOptions& options) {
  const Params p = ParamsAt(study, search.inputs, search.controller);
  const std::string& metric = options.metric;
  std::string s = search.falsification
                      ? "# The least rho of requirement " + options.requirement + " found for controller " +
                            ControllerName(search.controller) + " by tra worstcase (rho = " +
                            requirements::RobustnessText(search.value) + ", " + requirements::Verdict(search.value) +
                            (std::isinf(search.value) && search.value < 0 ? ": the run did not complete" : "") +
                            ").\n# tra simulate THIS_FILE --out DIR replays it and prints the same rho.\n"
                      : "# The largest " + metric + " found for controller " + ControllerName(search.controller) +
                            " by tra worstcase (" + metric + " = " + FormatDouble(search.value) + ").\n" +
                            "# tra simulate THIS_FILE --out DIR replays it.\n";
  for (size_t j = 0; j < study.inputs.size(); ++j)
    s += "#   " + study.inputs[j].option + " = " + FormatDouble(search.inputs[j]) + "\n";
  // The study's requirements, so that the replay prints each one's rho; kept_control too, as its formula,
  // with a line that says why it is written here although the study's own comment says tra adds it.
  requirements::StudyRequirements listed = study.requirements;
  for (auto& r : listed)
    if (r.name() == montecarlo::kKeptControl)
      r.note = {"Written out here: tra simulate has no mc.loss_window or mc.loss_band_deg to add kept_control from."};
  const std::string reqs = requirements::RequirementsIni(listed);
  return s + "\n" + ToIni(p) + (reqs.empty() ? "" : "\n" + reqs);
}

// Inputs on a bound of the box: "mass.m (upper bound)".
std::vector<std::string> OnBounds(const montecarlo::Study& study, const Box& box, const Search& search) {
  std::vector<std::string> on;
  const std::vector<double>& x = search.inputs;
  for (size_t j = 0; j < study.inputs.size() && j < x.size(); ++j) {
    const double span = box.hi[j] - box.lo[j];
    if (x[j] <= box.lo[j] + 1e-4 * span) on.push_back("`" + study.inputs[j].option + "` (lower bound)");
    if (x[j] >= box.hi[j] - 1e-4 * span) on.push_back("`" + study.inputs[j].option + "` (upper bound)");
  }
  return on;
}

// The evidence; for a requirement search (`rho`) in terms of rho (the search maximised -rho).
ojson EvidenceJson(const Evidence& e, bool rho) {
  ojson j;
  j["evaluations"] = e.evaluations;
  j["usable"] = e.usable;
  j["design_points"] = e.design_points;
  j["vertices"] = e.vertices;
  j["global_evals"] = e.global_evals;
  j["polishes"] = e.polishes;
  j[rho ? "distinct_minima" : "distinct_maxima"] = e.distinct_maxima;
  j["polishes_within_1pct"] = e.polishes_within_1pct;
  if (rho) {
    j["check"] = {{"points", e.check.points},
                  {"least_rho", montecarlo::JsonNumber(-e.check.largest)},
                  {"lower_than_found", e.check.worse_than_found},
                  {"found_before", montecarlo::JsonNumber(-e.check.found_before)},
                  {"improved", e.check.improved}};
    return j;
  }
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
  const int r = FindRequirement(study, options);
  const bool rho = r >= 0;
  const std::string metric = "`" + options.metric + "`";
  const std::string largest = rho ? "least rho" : "largest";
  std::string s;
  if (rho) {
    const std::string name = "`" + options.requirement + "`";
    s = "# Least rho of requirement " + name + " found: " + study.mc.title + "\n\n";
    s += "The least robustness rho of requirement " + name + " (`" + study.requirements[static_cast<size_t>(r)].text +
         "`) found over the box of the uncertain inputs (uniform and truncnormal inputs over their support, normal "
         "and lognormal ones within " + FormatDouble(options.sigma_bound) + " sigma), every run on the study's sensor "
         "noise (sensor.seed = " + std::to_string(study.base.sensor.seed) +
         "); a run that does not complete counts as rho = -inf. rho < 0 is a violation. A search can show that a "
         "violation exists, not that none does: when it found none, that is what it says, with its evidence.";
    if (options.stop_at_violation) s += " The search stops at the first violation (worstcase.stop_at_violation).";
    s += " The search, per controller: a design over the box (its centre, every vertex when there are at ";
  } else {
    s = "# Largest " + metric + " found: " + study.mc.title + "\n\n";
    s += "The largest " + metric + " found over the box of the uncertain inputs (uniform and truncnormal inputs over "
         "their support, normal and lognormal ones within " + FormatDouble(options.sigma_bound) +
         " sigma), every run on the study's sensor noise (sensor.seed = " + std::to_string(study.base.sensor.seed) +
         "). A search can show that a value is reached, not that none is larger: what it found is stated with its "
         "evidence. The search, per controller: a design over the box (its centre, every vertex when there are at ";
  }
  s += "most " + std::to_string(o.max_vertices) + ", and " + std::to_string(o.design_points) +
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
    rows.push_back({ControllerLabel(r.controller), WorstText(rho, r.nominal_value), WorstText(rho, r.value),
                    w.present ? WorstText(rho, w.value) + " (run " + std::to_string(w.run) + " of " +
                                    std::to_string(w.samples) + ")"
                              : std::string("-"),
                    Join(OnBounds(study, box, r))});
  }
  s += "\n" + MarkdownTable({"controller", "nominal", largest + " found", "worst Monte Carlo sample", "inputs on a bound"},
                            "lrrrl", rows);
  s += "\n" + (source.empty() ? std::string("No Monte Carlo samples were compared.")
                              : "Monte Carlo samples from " + source + ".") +
       " The inputs of each controller's " + largest + " case are in `worst_<controller>.ini` (`tra simulate` "
       "replays them), every evaluation in `history.csv`.\n\n## Evidence\n\n";
  rows.clear();
  for (const Search& r : searches) {
    const Evidence& e = r.found.evidence;
    rows.push_back({ControllerLabel(r.controller), std::to_string(e.evaluations), std::to_string(e.vertices),
                    std::to_string(e.design_points), std::to_string(e.global_evals), std::to_string(e.polishes),
                    std::to_string(e.distinct_maxima), std::to_string(e.polishes_within_1pct),
                    std::to_string(e.check.points), Shown(r, e.check.largest), std::to_string(e.check.worse_than_found)});
  }
  const std::string extrema = rho ? "distinct minima" : "distinct maxima";
  s += MarkdownTable({"controller", "evaluations", "vertices", "design points", "global", "polishes", extrema,
                      "polishes within 1 %", "check points", rho ? "check least rho" : "check largest",
                      "check points worse"},
                     "lrrrrrrrrrr", rows);
  s += "\nThe polishes (" + extrema + ": their end points clustered at distance " + FormatDouble(o.distinct_distance) +
       ", numbered by value from 1):\n\n";
  rows.clear();
  for (const Search& r : searches)
    for (size_t i = 0; i < r.found.polishes.size(); ++i) {
      const Polish& p = r.found.polishes[i];
      rows.push_back({ControllerLabel(r.controller), std::to_string(i + 1), Shown(r, p.start_value),
                      Shown(r, p.end_value), std::to_string(p.evaluations), std::to_string(p.cluster + 1), p.stop});
    }
  s += MarkdownTable({"controller", "polish", "from", "to", "evaluations", rho ? "minimum" : "maximum", "stop"},
                     "lrrrrrl", rows);
  s += "\n## Inputs of the " + largest + " case found\n\n";
  std::vector<std::string> header = {"input"};
  for (const Search& r : searches) header.push_back(std::string(ControllerLabel(r.controller)) + " " + largest + " found");
  rows.clear();
  for (size_t j = 0; j < study.inputs.size(); ++j) {
    std::vector<std::string> row = {"`" + study.inputs[j].option + "`"};
    for (const Search& r : searches) row.push_back(General(r.inputs[j], 5));
    rows.push_back(row);
  }
  s += MarkdownTable(header, "l" + std::string(searches.size(), 'r'), rows);
  return s;
}

}  // namespace

namespace {

// "; 5 of 8 polishes agree within 1 % (ending at 2 distinct local maxima)" ("minim": minima), or "; no polish".
std::string PolishesText(const Evidence& e, const std::string& extremum) {
  if (e.polishes == 0) return "; no polish";
  return "; " + std::to_string(e.polishes_within_1pct) + " of " + std::to_string(e.polishes) +
         " polishes agree within 1 % (ending at " + std::to_string(e.distinct_maxima) + " distinct local " + extremum +
         (e.distinct_maxima == 1 ? "um)" : "a)");
}

// Headline for a requirement search: what it showed about the requirement.
std::string RhoHeadline(const Search& search) {
  const Evidence& e = search.found.evidence;
  const std::string n = std::to_string(e.evaluations);
  const std::string rho = requirements::RobustnessText(search.value);
  std::string s = search.violated()
                      ? "least rho found in " + n + " evaluations: " + rho + " (violated" +
                            (std::isinf(search.value) ? ": a run that did not complete" : "") + ")"
                      : "no violation found in " + n + " evaluations: least rho found " + rho + " (" +
                            requirements::Verdict(search.value) + ")";
  s += PolishesText(e, "minim");
  if (e.usable < e.evaluations)
    s += "; " + std::to_string(e.evaluations - e.usable) + " of the " + n +
         " evaluations gave no finite rho (a run that did not complete counts as rho = -inf)";
  const Check& c = e.check;
  if (c.points == 0)
    s += search.found.stopped() ? "; no space-filling check (stopped before it)" : "; no space-filling check";
  else
    s += "; the space-filling check covered the box with " + std::to_string(c.points) +
         " Latin hypercube points (least rho among them " + Shown(search, c.largest) + "), " +
         (c.worse_than_found == 0 ? std::string("none lower than the search's")
                                  : std::to_string(c.worse_than_found) + " lower than the search's " +
                                        Shown(search, c.found_before) +
                                        (c.improved ? ", and the check improved the result by a polish from the "
                                                      "lowest of them"
                                                    : ""));
  if (search.found.stopped())
    s += "; stopped at the first violation (evaluation " + std::to_string(search.found.stopped_at) +
         ", worstcase.stop_at_violation)";
  return s;
}

}  // namespace

std::string Headline(const WorstcaseOptions& options, const Search& search) {
  if (search.falsification) return RhoHeadline(search);
  const Maximum& m = search.found;
  const Evidence& e = m.evidence;
  const std::string unit = UnitOf(options.metric);
  std::string s = "largest found " + Value(m.value) + unit + " in " + std::to_string(e.evaluations) + " evaluations";
  s += PolishesText(e, "maxim");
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
  const Compared by = ComparedOf(study, options);
  try {
    const std::string parent = std::filesystem::path(path).parent_path().string();
    LockFolderForReading(folder ? path : parent.empty() ? "." : parent);
    // Refuses a FIFO, a device or a file past the bound at once, before the rows are read.
    InputFile(file, "runs.csv", kMaxRunsCsvBytes);
    montecarlo::ReadRunsCsv(file, study, std::numeric_limits<std::uint64_t>::max(), [&](const montecarlo::RunRecord& r) {
      for (size_t c = 0; c < worst.size(); ++c) Consider(worst[c], r.outcomes[c], by, r.run);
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
  // Groups of samples whose runs share one thread's lanes (sim.lanes).
  const int lanes = ResolveLanes(study.base.sim.lanes);
  const size_t group = montecarlo::SamplesPerItem(lanes, samples, static_cast<size_t>(threads));
  ParallelFor(static_cast<long>((samples + group - 1) / group), threads, [&](long g, int worker) {
    const size_t from = static_cast<size_t>(g) * group, to = std::min<size_t>(from + group, samples);
    std::vector<montecarlo::StudySample> batch;
    for (size_t i = from; i < to; ++i) batch.push_back({&mc, &sampler, static_cast<std::uint64_t>(i)});
    std::vector<montecarlo::RunRecord> done =
        montecarlo::SimulateSamples(batch, simulators[static_cast<size_t>(worker)], {}, lanes);
    std::move(done.begin(), done.end(), records.begin() + static_cast<long>(from));
  });
  std::vector<SampleWorst> worst(study.mc.controllers.size());
  const Compared by = ComparedOf(study, options);
  for (const auto& r : records)
    for (size_t c = 0; c < worst.size(); ++c) Consider(worst[c], r.outcomes[c], by, r.run);
  return worst;
}

void WriteWorstcase(const montecarlo::Study& study, const WorstcaseOptions& options, const Box& box,
                    const std::vector<Search>& searches, const std::vector<SampleWorst>& samples,
                    const std::string& source, double wall_s, int threads, const std::string& dir) {
  EnsureWritableDir(dir);
  FileSet files;
  files.Add(dir + "/history.csv", HistoryCsv(study, options, searches));
  const int req = FindRequirement(study, options);
  const bool rho = req >= 0;
  ojson j;
  j["metric"] = rho ? ojson(nullptr) : ojson(options.metric);  // a requirement search maximises no metric
  if (rho)
    j["requirement"] = {{"name", options.requirement},
                        {"formula", study.requirements[static_cast<size_t>(req)].text},
                        {"stop_at_violation", options.stop_at_violation}};
  j["study_hash"] = montecarlo::StudyHash(study);  // the Monte Carlo report includes the folder only with its study's hash
  j["options"] = ojson::parse(WorstcaseTable().Json(options).dump());
  j["noise_seed"] = study.base.sensor.seed;
  j["budget"] = EvaluationBudget(options.search, box.dimensions());  // the most evaluations per controller
  ojson per;
  for (size_t c = 0; c < searches.size(); ++c) {
    const Search& r = searches[c];
    const Maximum& m = r.found;
    files.Add(dir + "/worst_" + ControllerName(r.controller) + ".ini", StudyFileOf(study, r, options));
    ojson o;
    o["headline"] = Headline(options, r);
    o["nominal"] = WorstJson(rho, r.nominal_value);
    o["worst"] = WorstJson(rho, r.value);
    ojson inputs;
    for (size_t i = 0; i < study.inputs.size() && i < r.inputs.size(); ++i) inputs[study.inputs[i].option] = r.inputs[i];
    o["inputs"] = inputs;
    o["evaluations"] = m.history.size();
    if (rho) {
      o["requirement"] = options.requirement;
      o["formula"] = study.requirements[static_cast<size_t>(req)].text;
      o["least_rho"] = WorstJson(true, r.value);
      o["violated"] = r.violated();
      o["least_rho_eval"] = r.index;
      o["stop_reason"] = m.stopped() ? "first_violation" : "budget";
    }
    o["evidence"] = EvidenceJson(m.evidence, rho);
    o["first_refusal"] = m.first_refusal.empty() ? ojson(nullptr) : ojson(m.first_refusal);
    ojson polishes = ojson::array();
    for (const Polish& p : m.polishes)
      polishes.push_back({{"from_eval", p.start_index},
                          {"from", montecarlo::JsonNumber(rho ? -p.start_value : p.start_value)},
                          {"to", montecarlo::JsonNumber(rho ? -p.end_value : p.end_value)},
                          {"evaluations", p.evaluations},
                          {"maximum", p.cluster + 1},
                          {"stop", p.stop}});
    o["polishes"] = polishes;
    o["stop"] = m.stop;
    const SampleWorst& w = samples.size() > c ? samples[c] : SampleWorst();
    o["worst_sample"] =
        w.present ? ojson{{"value", WorstJson(rho, w.value)}, {"run", w.run}, {"samples", w.samples}} : ojson(nullptr);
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
