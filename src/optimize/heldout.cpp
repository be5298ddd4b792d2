#include "optimize/heldout.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "base/errors.hpp"
#include "io/csv.hpp"
#include "montecarlo/bootstrap.hpp"

namespace tra::optimize {

namespace {

constexpr std::uint64_t kHeldOutBootstrapSeed = 0x68656c646f7574ULL;  // "heldout": fixed, so the report is reproducible

long Column(const std::vector<std::string>& header, const std::string& name, const std::string& where) {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<long>(i);
  throw UsageError("--heldout: " + where + ": no column '" + name + "' (not a runs.csv of tra montecarlo)");
}

}  // namespace

HeldOutRuns ReadHeldOutRuns(const std::string& dir) {
  CsvReader csv(dir + "/runs.csv");
  CsvRecord record;
  auto fail = [&](const std::string& rule) { throw UsageError("--heldout: " + csv.Where(record.line) + ": " + rule); };
  try {
    if (!csv.Next(record)) throw UsageError("--heldout: " + csv.path() + ": empty (not a runs.csv of tra montecarlo)");
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(std::string("--heldout: ") + e.what());
  }
  const std::vector<std::string> header = record.fields;
  const std::string where = csv.Where(record.line);
  const long c_run = Column(header, "run", where), c_controller = Column(header, "controller", where);
  const long c_seed = Column(header, "seed", where), c_status = Column(header, "status", where);
  const long c_failed = Column(header, "failed", where), c_rmse = Column(header, "rmse_deg", where);
  if (c_seed > c_status) fail("the column 'seed' must come before 'status'");
  long c_lost = -1;  // lost_control, when the Monte Carlo wrote it
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == "lost_control") c_lost = static_cast<long>(i);

  HeldOutRuns out;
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
      const double rmse = std::strtod(f[static_cast<size_t>(c_rmse)].c_str(), &end);
      r.rmse_deg = ok && end != f[static_cast<size_t>(c_rmse)].c_str() && std::isfinite(rmse)
                       ? rmse
                       : std::numeric_limits<double>::quiet_NaN();
      r.failed = !ok || f[static_cast<size_t>(c_failed)] == "1";
      r.lost = c_lost < 0 ? r.failed : !ok || f[static_cast<size_t>(c_lost)] == "1";
      runs.push_back(r);
    }
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(std::string("--heldout: ") + e.what());
  }
  for (size_t c = 0; c < out.runs.size(); ++c)
    if (out.runs[c].size() != out.samples.size())
      throw UsageError("--heldout: " + csv.path() + ": " + out.controllers[c] + " has " +
                       std::to_string(out.runs[c].size()) + " runs, the study " + std::to_string(out.samples.size()));
  if (out.samples.empty()) throw UsageError("--heldout: " + csv.path() + ": no runs");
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
    boot.Begin(i);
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
  for (const auto& s : c.sets) {
    nlohmann::json set = {{"dir", s.dir}, {"title", s.title}, {"controllers", nlohmann::json::object()}};
    for (const auto& [name, p] : s.controllers)
      set["controllers"][name] = {{"pairs", p.pairs},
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
    out["sets"].push_back(set);
  }
}

HeldOutComparison CompareHeldOut(const std::vector<std::string>& dirs, const std::vector<std::string>& labels,
                                 const std::vector<std::string>& titles) {
  HeldOutComparison out;
  if (dirs.size() < 2) return out;
  const HeldOutRuns base = ReadHeldOutRuns(dirs[0]);
  out.baseline = labels[0];
  out.baseline_title = titles[0];
  for (size_t k = 1; k < dirs.size(); ++k) {
    const HeldOutRuns other = ReadHeldOutRuns(dirs[k]);
    if (other.samples.size() != base.samples.size())
      throw UsageError("--heldout: " + dirs[k] + "/runs.csv has " + std::to_string(other.samples.size()) + " runs, " +
                       dirs[0] + "/runs.csv " + std::to_string(base.samples.size()) + ": not the same held-out set");
    for (size_t i = 0; i < base.samples.size(); ++i)
      if (other.samples[i] != base.samples[i])
        throw UsageError("--heldout: " + dirs[k] + "/runs.csv:" + std::to_string(other.sample_lines[i]) + ": run " +
                         std::to_string(i) + " is not the sample of " + dirs[0] + "/runs.csv:" +
                         std::to_string(base.sample_lines[i]) + " (seed or uncertain inputs differ): not the same "
                         "held-out set");
    SetComparison set{labels[k], titles[k], {}};
    for (size_t c = 0; c < base.controllers.size(); ++c) {
      size_t o = 0;
      while (o < other.controllers.size() && other.controllers[o] != base.controllers[c]) ++o;
      if (o == other.controllers.size())
        throw UsageError("--heldout: " + dirs[k] + "/runs.csv has no runs of " + base.controllers[c] + ", " +
                         dirs[0] + "/runs.csv has");
      set.controllers[base.controllers[c]] = ComparePaired(base.runs[c], other.runs[o], kHeldOutBootstrapSeed);
    }
    out.sets.push_back(std::move(set));
  }
  return out;
}

}  // namespace tra::optimize
