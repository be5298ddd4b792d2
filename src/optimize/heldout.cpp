#include "optimize/heldout.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>

#include "base/errors.hpp"
#include "io/csv.hpp"
#include "base/text.hpp"
#include "montecarlo/bootstrap.hpp"

namespace tra::optimize {

namespace {

constexpr std::uint64_t kHeldOutBootstrapSeed = 0x68656c646f7574ULL;  // "heldout": fixed, so the report is reproducible

long Column(const std::vector<std::string>& header, const std::string& name, const std::string& where,
            const std::string& option) {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<long>(i);
  throw UsageError(option + ": " + where + ": no column '" + name + "' (not a runs.csv of tra montecarlo)");
}

// The number of field c, or NaN when the run did not complete or the field is not a finite number.
double Value(const std::vector<std::string>& f, long c, bool ok) {
  char* end = nullptr;
  const std::string& text = f[static_cast<size_t>(c)];
  const double v = std::strtod(text.c_str(), &end);
  return ok && end != text.c_str() && !*end && std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

HeldOutRuns ReadHeldOutRuns(const std::string& dir, const std::string& option) {
  std::unique_ptr<CsvReader> opened;
  try {
    opened = std::make_unique<CsvReader>(dir + "/runs.csv");
  } catch (const std::exception& e) {
    throw UsageError(option + ": " + e.what());
  }
  CsvReader& csv = *opened;
  CsvRecord record;
  auto fail = [&](const std::string& rule) { throw UsageError(option + ": " + csv.Where(record.line) + ": " + rule); };
  try {
    if (!csv.Next(record)) throw UsageError(option + ": " + csv.path() + ": empty (not a runs.csv of tra montecarlo)");
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(option + ": " + e.what());
  }
  const std::vector<std::string> header = record.fields;
  const std::string where = csv.Where(record.line);
  auto column = [&](const char* name) { return Column(header, name, where, option); };
  const long c_run = column("run"), c_controller = column("controller");
  const long c_seed = column("seed"), c_status = column("status");
  const long c_failed = column("failed"), c_rmse = column("rmse_deg");
  const long c_tv = column("tv_u"), c_effort = column("effort");
  if (c_seed > c_status) fail("the column 'seed' must come before 'status'");
  long c_lost = -1;  // lost_control, when the Monte Carlo wrote it
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == "lost_control") c_lost = static_cast<long>(i);

  HeldOutRuns out;
  out.path = csv.path();
  try {
    while (csv.Next(record)) {
      const auto& f = record.fields;
      if (f.size() != header.size())
        fail("has " + std::to_string(f.size()) + " fields, the header " + std::to_string(header.size()));
      char* end = nullptr;
      const long run = std::strtol(f[static_cast<size_t>(c_run)].c_str(), &end, 10);
      if (end == f[static_cast<size_t>(c_run)].c_str() || *end || run < 0) fail("run '" + f[static_cast<size_t>(c_run)] + "' is not a run index");
      const std::string& name = f[static_cast<size_t>(c_controller)];
      size_t c = 0;
      while (c < out.controllers.size() && out.controllers[c] != name) ++c;
      if (c == out.controllers.size()) {
        out.controllers.push_back(name);
        out.runs.emplace_back();
      }
      auto& runs = out.runs[c];
      if (static_cast<size_t>(run) != runs.size())
        fail("run " + std::to_string(run) + " of " + name + " out of order (expected run " + std::to_string(runs.size()) + ")");
      // The sample: the seed and every uncertain input between it and the status.
      std::string sample;
      for (long k = c_seed; k < c_status; ++k) sample += f[static_cast<size_t>(k)] + ",";
      if (static_cast<size_t>(run) == out.samples.size()) {
        out.samples.push_back(sample);
        out.sample_lines.push_back(record.line);
      } else if (out.samples[static_cast<size_t>(run)] != sample) {
        fail("run " + std::to_string(run) + " of " + name + " drew another sample than at line " +
             std::to_string(out.sample_lines[static_cast<size_t>(run)]));
      }
      HeldOutRun r;
      const bool ok = f[static_cast<size_t>(c_status)] == "ok";
      r.rmse_deg = Value(f, c_rmse, ok);
      r.tv_u = Value(f, c_tv, ok);
      r.effort = Value(f, c_effort, ok);
      r.sample = static_cast<std::uint64_t>(run);
      r.failed = !ok || f[static_cast<size_t>(c_failed)] == "1";
      r.lost = c_lost < 0 ? r.failed : !ok || f[static_cast<size_t>(c_lost)] == "1";
      runs.push_back(r);
    }
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(option + ": " + e.what());
  }
  for (size_t c = 0; c < out.runs.size(); ++c)
    if (out.runs[c].size() != out.samples.size())
      throw UsageError(option + ": " + csv.path() + ": " + out.controllers[c] + " has " +
                       std::to_string(out.runs[c].size()) + " runs, the study " + std::to_string(out.samples.size()));
  if (out.samples.empty()) throw UsageError(option + ": " + csv.path() + ": no runs");
  return out;
}

LossOfControlBound LossOfControlNonInferiority(long only_set, long only_base, long n, double margin) {
  if (n < 1 || only_set < 0 || only_base < 0 || only_set + only_base > n)
    throw std::invalid_argument("LossOfControlNonInferiority: discordant pairs " + std::to_string(only_set) + " + " +
                                std::to_string(only_base) + " of " + std::to_string(n) + " runs");
  constexpr double z95 = 1.6448536269514722, z80 = 0.8416212335729143;
  const double b = only_set + 0.5, c = only_base + 0.5, m = static_cast<double>(n) + 2;
  LossOfControlBound r;
  r.margin = margin;
  r.diff = static_cast<double>(only_set - only_base) / static_cast<double>(n);
  const double d = (b - c) / m;
  r.upper = d + z95 * std::sqrt(std::max(0.0, b + c - (b - c) * (b - c) / m)) / m;
  r.detectable = (z95 + z80) * std::sqrt((only_set + only_base + 1.0) / m / static_cast<double>(n));
  r.non_inferior = r.upper < margin;
  return r;
}

PairedComparison ComparePaired(const std::vector<HeldOutRun>& base, const std::vector<HeldOutRun>& set,
                               std::uint64_t seed, int replicates) {
  if (base.size() != set.size()) throw std::invalid_argument("ComparePaired: the two sets have different runs");
  PairedComparison p;
  montecarlo::PoissonBootstrap boot(seed, replicates, 1);
  double sum = 0;
  for (size_t i = 0; i < base.size(); ++i) {
    if (set[i].lost && !base[i].lost) ++p.fail_only_set;
    if (base[i].lost && !set[i].lost) ++p.fail_only_base;
    if (!std::isfinite(base[i].rmse_deg) || !std::isfinite(set[i].rmse_deg)) continue;
    const double d = set[i].rmse_deg - base[i].rmse_deg;
    ++p.pairs;
    sum += d;
    if (d < 0) ++p.better;
    if (d > 0) ++p.worse;
    boot.Begin(base[i].sample);
    boot.Add(0, d);
  }
  p.mean_diff = p.pairs ? sum / static_cast<double>(p.pairs) : std::numeric_limits<double>::quiet_NaN();
  boot.Interval(0, 0.95, p.lo, p.hi);
  p.runs = static_cast<long>(base.size());
  if (p.runs > 0) p.loss = LossOfControlNonInferiority(p.fail_only_set, p.fail_only_base, p.runs);
  return p;
}

const PairedComparison* HeldOutComparison::Of(const std::string& title, const std::string& controller) const {
  for (const auto& set : sets)
    if (set.title == title) {
      const auto it = set.controllers.find(controller);
      if (it != set.controllers.end()) return &it->second;
    }
  return nullptr;
}

void to_json(nlohmann::json& out, const HeldOutComparison& c) {
  out = nlohmann::json::object();
  if (c.baseline.empty()) return;
  out["baseline"] = c.baseline;
  out["baseline_title"] = c.baseline_title;
  out["method"] =
      "run i of every folder is the same sample and noise; d = rmse(set) - rmse(baseline) over the runs both "
      "completed, its mean with the 95 % Poisson-bootstrap interval (4000 replicates); loss of control compared "
      "by the runs that fail under one set only: the one-sided 95 % upper bound of p(set) - p(baseline) (Agresti-Min "
      "adjusted Wald interval for matched pairs) must lie below the margin of 2 percentage points (non-inferiority), "
      "with the smallest difference the runs could detect at 80 % power";
  out["sets"] = nlohmann::json::array();
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  auto paired = [&num](const PairedComparison& p) {
    return nlohmann::json{{"pairs", p.pairs},
                                  {"rmse_diff_mean_deg", num(p.mean_diff)},
                                  {"rmse_diff_ci95_deg", {num(p.lo), num(p.hi)}},
                                  {"better_runs", p.better},
                                  {"worse_runs", p.worse},
                                  {"fail_only_set", p.fail_only_set},
                                  {"fail_only_baseline", p.fail_only_base},
                                  {"runs", p.runs},
                                  {"loss_of_control_diff", num(p.loss.diff)},
                                  {"loss_of_control_diff_upper95", num(p.loss.upper)},
                                  {"loss_of_control_margin", p.loss.margin},
                                  {"loss_of_control_detectable_diff", num(p.loss.detectable)},
                                  {"loss_of_control_non_inferior", p.loss.non_inferior},
                                  {"rmse_improved", p.rmse_improved()},
                                  {"loss_of_control_worse", p.loss_of_control_worse()}};
  };
  for (const auto& s : c.sets) {
    nlohmann::json set = {{"dir", s.dir}, {"title", s.title}, {"controllers", nlohmann::json::object()},
                          {"cases", nlohmann::json::array()}};
    for (const auto& [name, p] : s.controllers) set["controllers"][name] = paired(p);
    for (const auto& one : s.cases) {
      nlohmann::json controllers = nlohmann::json::object();
      for (const auto& [name, p] : one) controllers[name] = paired(p);
      set["cases"].push_back(controllers);
    }
    out["sets"].push_back(set);
  }
}

namespace {

// The runs of `controller` in one folder, or null.
const std::vector<HeldOutRun>* RunsOf(const HeldOutRuns& folder, const std::string& controller) {
  for (size_t c = 0; c < folder.controllers.size(); ++c)
    if (folder.controllers[c] == controller) return &folder.runs[c];
  return nullptr;
}

}  // namespace

std::vector<HeldOutRun> PooledRuns(const HeldOutGainSet& set, const std::string& controller) {
  std::vector<HeldOutRun> out;
  for (const HeldOutRuns& one : set.cases) {
    const std::vector<HeldOutRun>* runs = RunsOf(one, controller);
    if (!runs) return {};
    out.insert(out.end(), runs->begin(), runs->end());
  }
  return out;
}

HeldOutComparison CompareHeldOut(const std::vector<HeldOutGainSet>& sets, const std::string& option) {
  HeldOutComparison out;
  if (sets.size() < 2) return out;
  const HeldOutGainSet& base = sets[0];
  out.baseline = Join(base.labels, ", ");
  out.baseline_title = base.title;
  for (size_t k = 1; k < sets.size(); ++k) {
    const HeldOutGainSet& set = sets[k];
    if (set.cases.size() != base.cases.size())
      throw UsageError(option + ": the " + set.title + " has " + std::to_string(set.cases.size()) + " folder(s) (" +
                       Join(set.labels, ", ") + "), the " + base.title + " " + std::to_string(base.cases.size()) + " (" +
                       out.baseline + "): each gain set needs one folder per case");
    for (size_t c = 0; c < base.cases.size(); ++c) {
      const HeldOutRuns& b = base.cases[c];
      const HeldOutRuns& o = set.cases[c];
      if (o.samples.size() != b.samples.size())
        throw UsageError(option + ": " + o.path + " has " + std::to_string(o.samples.size()) + " runs, " + b.path +
                         " " + std::to_string(b.samples.size()) + ": not the same held-out set");
      for (size_t i = 0; i < b.samples.size(); ++i)
        if (o.samples[i] != b.samples[i])
          throw UsageError(option + ": " + o.path + ":" + std::to_string(o.sample_lines[i]) + ": run " +
                           std::to_string(i) + " is not the sample of " + b.path + ":" +
                           std::to_string(b.sample_lines[i]) + " (seed or uncertain inputs differ): not the same "
                           "held-out set");
    }
    SetComparison cmp{Join(set.labels, ", "), set.title, {}, {}};
    if (base.cases.size() > 1) cmp.cases.resize(base.cases.size());
    for (const std::string& controller : base.cases[0].controllers) {
      const std::vector<HeldOutRun> b = PooledRuns(base, controller), o = PooledRuns(set, controller);
      if (b.empty() || o.empty())
        throw UsageError(option + ": " + (b.empty() ? out.baseline : cmp.dir) + ": not every folder has runs of " +
                         controller);
      cmp.controllers[controller] = ComparePaired(b, o, kHeldOutBootstrapSeed);
      for (size_t c = 0; c < cmp.cases.size(); ++c)  // pooled runs exist, so every folder has the controller's
        cmp.cases[c][controller] =
            ComparePaired(*RunsOf(base.cases[c], controller), *RunsOf(set.cases[c], controller), kHeldOutBootstrapSeed);
    }
    out.sets.push_back(std::move(cmp));
  }
  return out;
}

}  // namespace tra::optimize
