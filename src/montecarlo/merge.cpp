#include "montecarlo/merge.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/folder_lock.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/crosscheck.hpp"
#include "montecarlo/engine.hpp"
#include "montecarlo/run.hpp"

namespace tra::montecarlo {
namespace {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

std::string Runs(std::uint64_t first, std::uint64_t end) {
  return "runs " + std::to_string(first) + ".." + std::to_string(end - 1);
}

std::string ShardName(const ojson& j) {
  return std::to_string(j["shard"].get<std::uint64_t>()) + "/" + std::to_string(j["shards"].get<std::uint64_t>());
}

// `dir` is a shard folder: shard.json and study.ini.
void RefuseNonShard(const std::string& dir) {
  if (!fs::is_directory(dir)) throw UsageError("--merge " + dir + ": no such folder");
  if (!fs::exists(dir + "/" + kShardJson)) {
    const std::string what = fs::exists(dir + "/" + kSummaryJson) ? "it holds a whole study" : "no " + std::string(kShardJson);
    throw UsageError("--merge " + dir + ": not a shard folder (" + what +
                     "); tra montecarlo STUDY --mc.shard=K/N --out DIR writes a shard");
  }
  if (!fs::exists(dir + "/" + kStudyIni))
    throw UsageError("--merge " + dir + ": not a shard folder (no " + kStudyIni + " beside its " + kShardJson + ")");
}

ojson ReadShardJson(const std::string& dir) {
  const std::string path = dir + "/" + kShardJson;
  ojson j;
  try {
    j = ojson::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw UsageError("--merge " + dir + ": " + path + " is not JSON: " + e.what());
  }
  if (!j.is_object() || j.value("format", "") != kShardFormat)
    throw UsageError("--merge " + dir + ": " + path + " is not a tra montecarlo shard's (format " + kShardFormat + ")");
  auto need = [&](const char* key, bool ok) {
    if (!ok) throw UsageError("--merge " + dir + ": " + path + ": '" + key + "' is missing or of the wrong type");
  };
  for (const char* key : {"study_hash", "study_ini_fnv"}) need(key, j.contains(key) && j[key].is_string());
  for (const char* key : {"shard", "shards", "first_run", "end_run"})
    need(key, j.contains(key) && j[key].is_number_unsigned());
  need("design", j.contains("design") && j["design"].is_object());
  need("finished", j.contains("finished") && j["finished"].is_boolean());
  if (j["finished"].get<bool>()) {
    need("runs_csv_bytes", j.contains("runs_csv_bytes") && j["runs_csv_bytes"].is_number_unsigned());
    need("runs_csv_fnv", j.contains("runs_csv_fnv") && j["runs_csv_fnv"].is_string());
    for (const char* key : {"performance", "envelope"}) need(key, j.contains(key));
  }
  return j;
}

// FNV-1a 64 of the file at `path`, read in blocks, and its length.
std::pair<std::uint64_t, std::uint64_t> HashFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> block(1 << 16);
  std::uint64_t hash = 0xcbf29ce484222325ULL, bytes = 0;
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const auto n = static_cast<size_t>(in.gcount());
    hash = Fnv1a(block.data(), n, hash);
    bytes += n;
  }
  return {hash, bytes};
}

// The performance of the merged study: the shards' summed (each ran as its own process).
PerformanceSummary MergedPerformance(const std::vector<Shard>& shards, size_t controllers) {
  PerformanceSummary p;
  p.note = "the only part of summary.json that depends on the machine, the threads, the ranks and the lanes; merged from " +
           std::to_string(shards.size()) +
           " shards, each its own process: the times, sessions and runs are sums over the shards, runs_per_s and "
           "simulations_per_s the runs over the summed simulation time (per process), threads_per_rank, ranks and lanes the "
           "largest of a shard";
  p.shards = shards.size();
  p.sessions = 0;
  p.threads_per_rank = 0;
  p.ranks = 0;
  for (const Shard& s : shards) {
    const PerformanceSummary q = ReadPerformance(s.json["performance"]);
    p.wall_s += q.wall_s;
    p.sessions += q.sessions;
    p.session_wall_s += q.session_wall_s;
    p.session_simulation_s += q.session_simulation_s;
    p.session_simulation_cpu_s_rank0 += q.session_simulation_cpu_s_rank0;
    p.session_runs += q.session_runs;
    p.threads_per_rank = std::max(p.threads_per_rank, q.threads_per_rank);
    p.ranks = std::max(p.ranks, q.ranks);
    p.lanes = std::max(p.lanes, q.lanes);
  }
  const double runs = static_cast<double>(p.session_runs);
  p.runs_per_s = p.session_simulation_s > 0 ? runs / p.session_simulation_s : 0.0;
  p.simulations_per_s = p.runs_per_s * static_cast<double>(controllers);
  return p;
}

// A temporary file in a folder being written, removed at the end of its scope (or by a signal).
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& beside) : path_(TemporaryName(beside)), slot_(RegisterTemporary(path_)) {}
  ~ScratchFile() {
    std::remove(path_.c_str());
    if (slot_ >= 0) ReleaseTemporary(slot_);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int slot_;
};

}  // namespace

std::string ShardStudyFile(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw UsageError("--merge needs the shard folders: --merge DIR_1 ... DIR_N --out DIR");
  RefuseNonShard(dirs.front());
  return dirs.front() + "/" + kStudyIni;
}

std::vector<Shard> CheckShards(const Study& study, const std::vector<std::string>& dirs, const std::string& out) {
  std::vector<Shard> shards;
  for (const std::string& dir : dirs) {
    RefuseNonShard(dir);
    LockFolderForReading(dir);  // refused while a shard is being written there
    shards.push_back({dir, ReadShardJson(dir)});
  }
  std::error_code ec;
  for (const Shard& s : shards)
    if (fs::exists(out) && fs::equivalent(out, s.dir, ec))
      throw UsageError("--out " + out + " is the shard folder " + s.dir +
                       " given to --merge: the merged study goes into a folder of its own");
  const Shard& first = shards.front();
  const std::string hash = StudyHash(study), ini = StudyIni(study);
  const ojson design = ShardDesign(study);
  const std::uint64_t n = first.json["shards"].get<std::uint64_t>();
  for (const Shard& s : shards) {
    const ojson& j = s.json;
    if (j["study_hash"] != hash)
      throw UsageError("--merge " + s.dir + ": a shard of another study (study hash " + j["study_hash"].get<std::string>() +
                       "; " + first.dir + " is a shard of study " + hash + ")");
    for (const auto& [key, value] : design.items())
      if (j["design"].value(key, ojson()) != value)
        throw UsageError("--merge " + s.dir + ": a shard of the study with mc." + key + " = " + j["design"][key].dump() +
                         ", " + first.dir + " has mc." + key + " = " + value.dump() + ": their runs differ");
    if (j["study_ini_fnv"] != Hex64(Fnv1a(ini.data(), ini.size())))
      throw UsageError("--merge " + s.dir + ": its " + kStudyIni + " differs from " + first.dir + "/" + kStudyIni +
                       " (a setting of the summary or the report, such as mc.bootstrap or mc.title): the shards of a "
                       "study share one study.ini");
    if (j["shards"].get<std::uint64_t>() != n)
      throw UsageError("--merge " + s.dir + ": shard " + ShardName(j) + " of " + std::to_string(j["shards"].get<std::uint64_t>()) +
                       " shards; " + first.dir + " is one of " + std::to_string(n));
  }
  for (const Shard& s : shards)
    if (!s.json["finished"].get<bool>())
      throw UsageError("--merge " + s.dir + ": shard " + ShardName(s.json) + " (" +
                       Runs(s.json["first_run"], s.json["end_run"]) +
                       ") is unfinished: complete it with tra montecarlo --resume " + s.dir);
  for (const Shard& s : shards) {
    const RunRange r = ShardRange(study, s.json["shard"], n);
    if (s.json["first_run"] != r.first || s.json["end_run"] != r.end)
      throw UsageError("--merge " + s.dir + ": its " + kShardJson + " records " +
                       Runs(s.json["first_run"], s.json["end_run"]) + ", shard " + ShardName(s.json) +
                       " of the study holds " + Runs(r.first, r.end));
  }
  std::stable_sort(shards.begin(), shards.end(),
                   [](const Shard& a, const Shard& b) { return a.json["shard"] < b.json["shard"]; });
  for (size_t i = 1; i < shards.size(); ++i)
    if (shards[i].json["shard"] == shards[i - 1].json["shard"])
      throw UsageError("--merge " + shards[i - 1].dir + " and " + shards[i].dir + ": both hold shard " +
                       ShardName(shards[i].json) + " (" + Runs(shards[i].json["first_run"], shards[i].json["end_run"]) +
                       "): overlapping ranges");
  std::string missing;
  size_t count = 0;
  for (std::uint64_t k = 1, i = 0; k <= n; ++k) {
    if (i < shards.size() && shards[i].json["shard"] == k) {
      ++i;
      continue;
    }
    if (++count <= 20) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  }
  if (count)
    throw UsageError("--merge: shard" + std::string(count > 1 ? "s " : " ") + missing + (count > 20 ? ", ..." : "") +
                     " of " + std::to_string(n) + " missing (" + std::to_string(count) +
                     " in all): the merge needs every shard 1.." + std::to_string(n) + " of the study");
  for (const Shard& s : shards) {
    const std::string csv = s.dir + "/" + kRunsCsv;
    const auto [fnv, bytes] = HashFile(csv);
    if (!fs::exists(csv) || bytes != s.json["runs_csv_bytes"].get<std::uint64_t>() ||
        Hex64(fnv) != s.json["runs_csv_fnv"].get<std::string>())
      throw UsageError("--merge " + s.dir + ": " + csv + " is not the one its " + kShardJson +
                       " records (missing, or changed since the shard finished)");
  }
  // What the merge reads of shard.json besides the runs, read once here, so that it fails before --out is touched.
  StudyAccumulator probe(study);
  for (const Shard& s : shards) {
    AsUsage("--merge " + s.dir + ": " + kShardJson + ": ", [&] { probe.MergeEnvelope(s.json["envelope"]); });
    try {
      ReadPerformance(s.json["performance"]);
    } catch (const nlohmann::json::exception& e) {
      throw UsageError("--merge " + s.dir + ": " + kShardJson + ": 'performance': " + e.what());
    }
  }
  RefuseInterruptedStudy(out);
  return shards;
}

StudySummary MergeShards(const Study& study, const std::vector<Shard>& shards, const std::string& out, int threads) {
  EnsureWritableDir(out);
  // runs.csv: the header once, then every shard's rows in the order of K.
  const ScratchFile merged(out + "/" + kRunsCsv);
  {
    std::ofstream to(merged.path(), std::ios::binary);
    const std::string header = RunsCsvHeader(study);
    to << header;
    for (const Shard& s : shards) {
      std::ifstream from(s.dir + "/" + kRunsCsv, std::ios::binary);
      std::string line;
      std::getline(from, line);
      if (line + "\n" != header)
        throw UsageError("--merge " + s.dir + ": " + s.dir + "/" + kRunsCsv + ": its header is not the study's");
      if (from.peek() != std::char_traits<char>::eof()) to << from.rdbuf();
    }
    to.flush();
    if (!to) throw std::runtime_error("cannot write " + merged.path());
  }
  // The statistics as --resume reads runs.csv back, the envelope from the shards' states.
  StudyAccumulator acc(study);
  std::uint64_t seen = 0;
  try {
    ReadRunsCsv(merged.path(), study, study.mc.runs, [&](const RunRecord& record) {
      acc.Add(record);
      ++seen;
    });
  } catch (const std::runtime_error& e) {
    throw UsageError(std::string("--merge: the shards' rows: ") + e.what());
  }
  if (seen != study.mc.runs)
    throw UsageError("--merge: the shards hold " + std::to_string(seen) + " runs, the study " +
                     std::to_string(study.mc.runs));
  for (const Shard& s : shards)
    AsUsage("--merge " + s.dir + ": " + kShardJson + ": ", [&] { acc.MergeEnvelope(s.json["envelope"]); });
  StudySummary summary = acc.Summary(acc.ReadBack(merged.path()));
  summary.performance = MergedPerformance(shards, study.mc.controllers.size());
  summary.crosscheck = StudyCrosscheck(study, threads);
  std::remove((out + "/" + kShardJson).c_str());  // the folder becomes a study, no longer a shard
  WriteStudyResults(study, out, acc.EnvelopeCsv(), merged.path(), summary);
  return summary;
}

}  // namespace tra::montecarlo
