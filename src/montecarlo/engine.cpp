#include "montecarlo/engine.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>

#include "base/errors.hpp"
#include "base/files.hpp"
#include "base/parallel.hpp"
#include "base/progress.hpp"
#include "base/stop_signal.hpp"
#include "io/output.hpp"
#include "montecarlo/stats.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/crosscheck.hpp"
#include "montecarlo/run.hpp"
#include "sim/simulator.hpp"

namespace tra::montecarlo {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;


constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;  // FNV-1a 64 of no bytes

// runs.csv while it is written: DIR/runs.partial.csv (copied into runs.csv
// by the final set of results), appended to, its
// length and FNV-1a hash kept as it grows. A checkpoint records both after
// Sync(); rows written after the last checkpoint (a SIGKILL) are cut off by
// the resume, which opens the file at the recorded length.
class RunsFile {
 public:
  /// A new, empty file at `path`.
  explicit RunsFile(std::string path) : path_(std::move(path)) { Open("wb"); }
  /// The file at `path` cut to its first `bytes` bytes, whose hash is `hash`, appended to.
  RunsFile(std::string path, std::uint64_t bytes, std::uint64_t hash) : path_(std::move(path)), bytes_(bytes), hash_(hash) {
    if (::truncate(path_.c_str(), static_cast<off_t>(bytes)) != 0)
      throw std::runtime_error("cannot cut " + path_ + " to its checkpoint: " + std::strerror(errno));
    Open("ab");
  }
  ~RunsFile() {
    if (file_) std::fclose(file_);
  }
  RunsFile(const RunsFile&) = delete;
  RunsFile& operator=(const RunsFile&) = delete;

  void Append(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size())
      throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
    bytes_ += text.size();
    hash_ = Fnv1a(text.data(), text.size(), hash_);
  }
  /// Everything appended so far on the disk.
  void Sync() {
    if (std::fflush(file_) != 0 || std::ferror(file_) || ::fsync(::fileno(file_)) != 0)
      throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  void Close() {
    if (!file_) return;
    Sync();
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!closed) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  const std::string& path() const { return path_; }
  std::uint64_t bytes() const { return bytes_; }
  std::uint64_t hash() const { return hash_; }

 private:
  void Open(const char* mode) {
    file_ = std::fopen(path_.c_str(), mode);
    if (!file_) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t bytes_ = 0;
  std::uint64_t hash_ = kFnvOffset;
};

// CPU time of this process so far (user + system, all threads) [s].
double CpuSeconds() {
  struct rusage usage;
  if (getrusage(RUSAGE_SELF, &usage) != 0) return kNaN;
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return s(usage.ru_utime) + s(usage.ru_stime);
}

constexpr std::uint64_t kStopByHook = 1000;  // AllMax code: the interrupt_after hook

}  // namespace

nlohmann::ordered_json ShardDesign(const Study& study) {
  return {{"runs", study.mc.runs},
          {"seed", study.mc.seed},
          {"sampling", SamplingName(study.mc.sampling)},
          {"sensitivity", study.mc.sensitivity == Sensitivity::kSobol ? "sobol" : "spearman"}};
}

void WriteStudyResults(const Study& study, const std::string& dir, const std::string& envelope_csv,
                       const std::string& runs_csv, const StudySummary& summary) {
  FileSet results;
  results.Add(dir + "/" + kStudyIni, StudyIni(study));
  results.Add(dir + "/" + kEnvelopeCsv, envelope_csv);
  results.AddCopy(dir + "/" + kRunsCsv, runs_csv);
  results.Add(dir + "/" + kSummaryJson, SummaryText(summary));
  results.Commit();
}

void RefuseInterruptedStudy(const std::string& dir) {
  if (fs::exists(dir + "/" + kCheckpointJson))
    throw UsageError("--out " + dir + " holds an interrupted study (" + kCheckpointJson + "): continue it with --resume " +
                     dir + ", or remove that file to start afresh");
}

nlohmann::json ReadCheckpoint(const std::string& dir) {
  const std::string path = dir + "/" + kCheckpointJson;
  if (!fs::exists(path)) {
    if (fs::exists(dir + "/" + kSummaryJson))
      throw UsageError("--resume " + dir + ": the study there is complete (no " + kCheckpointJson + ")");
    if (fs::exists(dir + "/" + kShardJson))
      throw UsageError("--resume " + dir + ": the shard there is finished (no " + kCheckpointJson +
                       "); tra montecarlo --merge joins it with the other shards");
    throw UsageError("--resume " + dir + ": no interrupted study there (no " + std::string(kCheckpointJson) + ")");
  }
  nlohmann::json cp;
  try {
    cp = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(path + ": not a checkpoint: " + e.what());
  }
  if (!cp.is_object() || cp.value("format", "") != "tra-montecarlo-checkpoint-1")
    throw UsageError(path + ": not a tra montecarlo checkpoint");
  for (const char* key : {"study_ini_fnv", "runs_done", "runs_csv_bytes", "runs_csv_fnv", "envelope"})
    if (!cp.contains(key)) throw UsageError(path + ": lacks '" + std::string(key) + "'");
  return cp;
}

namespace {

// One session of a study on every rank: the folder's state (fresh, or the
// checkpoint's), the blocks of runs, and what is written at the end.
class Session {
 public:
  Session(const Study& study, const EngineOptions& options, parallel::Comm& comm)
      : study_(study),
        options_(options),
        comm_(comm),
        dir_(options.out_dir),
        sampler_(StudySampler(study)),
        times_(EnvelopeTimes(study)),
        simulators_(static_cast<size_t>(std::max(1, options.threads))),
        study_ini_(StudyIni(study)),
        range_(ShardRange(study)),
        sharded_(study.mc.shards > 0) {}

  EngineResult Run() {
    StopSignals signals;
    Prepare();
    const auto t_sim = Clock::now();
    const double cpu_sim = CpuSeconds();
    const std::uint64_t first = start_;
    const std::uint64_t stop_code = RunBlocks();
    sim_s_ = std::chrono::duration<double>(Clock::now() - t_sim).count();
    sim_cpu_s_ = CpuSeconds() - cpu_sim;
    result_.runs_done = start_;
    result_.interrupted = start_ < range_.end;
    result_.signal = stop_code != 0 && stop_code != kStopByHook ? static_cast<int>(stop_code) : 0;
    if (comm_.root()) {
      if (result_.interrupted)
        WriteCheckpoint();
      else
        sharded_ ? WriteShard(start_ - first) : WriteResults(start_ - first);
    }
    return result_;
  }

 private:
  // Rank 0 prepares the folder (a fresh file, or the checkpoint's state); its
  // verdict goes to every rank, so that all stop together on bad input.
  void Prepare() {
    std::string error;
    if (comm_.root()) {
      try {
        acc_ = std::make_unique<StudyAccumulator>(study_);
        if (options_.resume) {
          Resume();
        } else {
          RefuseInterruptedStudy(dir_);
          // A folder is a shard or a study, never both at once: what marks the other goes.
          for (const char* stale : sharded_ ? std::vector<const char*>{kSummaryJson, kEnvelopeCsv}
                                            : std::vector<const char*>{kShardJson})
            std::remove((dir_ + "/" + stale).c_str());
          start_ = range_.first;
          // A study that starts is resumable from its first run: study.ini and
          // an empty checkpoint first, so that even a SIGKILL leaves a study folder.
          WriteFileAtomically(dir_ + "/" + kStudyIni, study_ini_);
          if (sharded_) WriteFileAtomically(dir_ + "/" + kShardJson, ShardJson(false).dump(1) + "\n");
          csv_ = std::make_unique<RunsFile>(dir_ + "/" + kRunsPartialCsv);
          csv_->Append(RunsCsvHeader(study_));
          WriteCheckpoint();
        }
      } catch (const UsageError& e) {
        error = e.what();
      }
    }
    comm_.Broadcast(error);
    if (!error.empty()) throw UsageError(error);
    comm_.Broadcast(start_);
    // Block size: 64 samples per worker of the job, so that the idle tail of
    // each block (at most one run per worker) costs under 2 %.
    block_ = 64 * static_cast<std::uint64_t>(simulators_.size()) * static_cast<std::uint64_t>(comm_.size());
    comm_.Broadcast(block_);
  }

  void Resume() {
    const nlohmann::json cp = ReadCheckpoint(dir_);
    const std::string ini_path = dir_ + "/" + kStudyIni;
    if (cp["study_ini_fnv"].get<std::string>() != Hex64(Fnv1a(study_ini_.data(), study_ini_.size())))
      throw UsageError("--resume " + dir_ + ": " + ini_path + " is not the study the checkpoint was written for");
    const std::string partial_path = dir_ + "/" + kRunsPartialCsv;
    if (!fs::exists(partial_path)) throw UsageError("--resume " + dir_ + ": " + partial_path + " is missing");
    // Rows beyond the checkpoint (written before a SIGKILL) are cut off: the
    // checkpoint's prefix must be there unchanged.
    const std::uint64_t bytes = cp["runs_csv_bytes"].get<std::uint64_t>();
    std::string partial = ReadFile(partial_path);
    if (partial.size() < bytes || Hex64(Fnv1a(partial.data(), bytes)) != cp["runs_csv_fnv"].get<std::string>())
      throw UsageError("--resume " + dir_ + ": " + partial_path +
                       " does not match the checkpoint (changed since the interruption?)");
    partial.resize(bytes);
    csv_ = std::make_unique<RunsFile>(partial_path, bytes, Fnv1a(partial.data(), partial.size()));
    start_ = cp["runs_done"].get<std::uint64_t>();
    if (start_ > range_.end || start_ < range_.first)
      throw UsageError("--resume " + dir_ + ": the checkpoint's runs do not fit the study");
    const std::uint64_t seen = AccumulateRunsCsv(partial_path, start_ - range_.first);
    if (seen != start_ - range_.first)
      throw UsageError("--resume " + dir_ + ": " + partial_path + " holds " + std::to_string(seen) +
                       " runs, the checkpoint says " + std::to_string(start_ - range_.first));
    AsUsage("--resume " + dir_ + ": checkpoint: ", [&] { acc_->MergeEnvelope(cp["envelope"]); });
    previous_wall_ = cp.value("wall_s", 0.0);
    sessions_ = cp.value("sessions", 1) + 1;
  }

  // The statistics of the first `runs` runs of `path` (from the range's
  // first run; a shard keeps no statistics, only the envelope); the runs read.
  std::uint64_t AccumulateRunsCsv(const std::string& path, std::uint64_t runs) {
    std::uint64_t seen = 0;
    try {
      ReadRunsCsv(
          path, study_, runs,
          [&](const RunRecord& record) {
            if (!sharded_) acc_->Add(record);
            ++seen;
          },
          range_.first);
    } catch (const std::runtime_error& e) {
      throw UsageError(std::string("--resume: ") + e.what());
    }
    return seen;
  }

  // This rank's runs of [start, end): items handed out in order, every one
  // handed out finished, so the finished ones are a prefix; the hand-out
  // stops on a signal or at the interrupt_after hook.
  std::vector<RunRecord> RunMine(std::uint64_t start, std::uint64_t end, Progress* progress) {
    std::vector<std::uint64_t> mine;
    size_t all = 0;
    for (std::uint64_t i = start + static_cast<std::uint64_t>(comm_.rank()); i < end;
         i += static_cast<std::uint64_t>(comm_.size()), ++all)
      if (options_.interrupt_after == 0 || i < options_.interrupt_after) mine.push_back(i);
    const bool hook = mine.size() < all;
    std::vector<RunRecord> records(mine.size());
    std::atomic<std::uint64_t> done{0};
    // With lanes, a work item is a group of samples whose runs share the lanes of one thread.
    const int lanes = ResolveLanes(study_.base.sim.lanes);
    const size_t group = SamplesPerItem(lanes, mine.size(), simulators_.size());
    const size_t items = (mine.size() + group - 1) / group;
    const long finished = ParallelFor(
        static_cast<long>(items), static_cast<int>(simulators_.size()),
        [&](long i, int worker) {
          const size_t from = static_cast<size_t>(i) * group, to = std::min(from + group, mine.size());
          Simulator& simulator = simulators_[static_cast<size_t>(worker)];
          if (group == 1) {
            records[from] = SimulateSample(study_, sampler_, mine[from], simulator, times_);
          } else {
            std::vector<StudySample> samples;
            for (size_t k = from; k < to; ++k) samples.push_back({&study_, &sampler_, mine[k]});
            std::vector<RunRecord> done_here = SimulateSamples(samples, simulator, times_, lanes);
            std::move(done_here.begin(), done_here.end(), records.begin() + static_cast<long>(from));
          }
          // While a block runs, rank 0 sees only its own runs: it scales them by the rank count.
          const std::uint64_t n = to - from;
          if (progress)
            progress->Update(start - range_.first + (done.fetch_add(n) + n) * static_cast<std::uint64_t>(comm_.size()));
        },
        [] { return StopSignals::Caught() != 0; });
    const size_t finished_runs = std::min(mine.size(), static_cast<size_t>(finished) * group);
    hook_fired_ = hook_fired_ || (hook && finished_runs == mine.size());
    records.resize(finished_runs);
    return records;
  }

  // On rank 0: every rank's records of the block, in run order.
  std::vector<RunRecord> Gather(std::vector<RunRecord> records) {
    if (!comm_.distributed()) return records;
    std::string bytes;
    for (const RunRecord& r : records) AppendRecord(r, bytes);
    const std::vector<std::string> gathered = comm_.GatherToRoot(bytes);
    if (!comm_.root()) return {};
    records.clear();
    for (const std::string& b : gathered) {
      size_t offset = 0;
      while (offset < b.size()) records.push_back(ReadRecord(b, offset));
    }
    std::sort(records.begin(), records.end(), [](const RunRecord& a, const RunRecord& b) { return a.run < b.run; });
    return records;
  }

  // Rank 0 takes the block's records that continue the prefix of finished runs.
  std::uint64_t Take(const std::vector<RunRecord>& records, std::uint64_t next) {
    if (!comm_.root()) return next;
    std::string rows;
    for (const RunRecord& r : records) {
      if (r.run != next) {
        ++result_.dropped;  // finished, but after a run another rank did not finish
        continue;
      }
      rows += RunsCsvRows(study_, r);
      if (!sharded_) acc_->Add(r);
      acc_->AddEnvelope(r);
      ++next;
    }
    csv_->Append(rows);
    return next;
  }

  // The blocks until the study is done or stopped; returns the stop code (0: done).
  std::uint64_t RunBlocks() {
    std::unique_ptr<Progress> progress;
    if (comm_.root())
      progress = std::make_unique<Progress>(*options_.progress_stream, options_.progress, "tra montecarlo",
                                            range_.size(), "runs", start_ - range_.first);
    while (start_ < range_.end) {
      const std::uint64_t end = std::min(range_.end, start_ + block_);
      std::uint64_t next = Take(Gather(RunMine(start_, end, progress.get())), start_);
      comm_.Broadcast(next);
      start_ = next;
      if (progress) progress->Update(start_ - range_.first);
      if (comm_.root() && start_ < range_.end && CheckpointDue()) WriteCheckpoint();
      const int caught = StopSignals::Caught();
      const std::uint64_t mine = caught != 0 ? static_cast<std::uint64_t>(caught) : (hook_fired_ ? kStopByHook : 0);
      const std::uint64_t code = comm_.AllMax(mine);
      if (code != 0) return code;
    }
    return 0;
  }

  double WallSoFar() const { return previous_wall_ + std::chrono::duration<double>(Clock::now() - t0_).count(); }

  // Whether mc.checkpoint_runs runs or mc.checkpoint_s seconds have passed since the last checkpoint.
  bool CheckpointDue() const {
    return start_ - checkpoint_runs_ >= study_.mc.checkpoint_runs ||
           std::chrono::duration<double>(Clock::now() - checkpoint_time_).count() >= study_.mc.checkpoint_s;
  }

  // runs.partial.csv on the disk up to the last finished run, then
  // checkpoint.json (atomically) saying how far it goes: whenever the process
  // dies, the last checkpoint and the file agree.
  void WriteCheckpoint() {
    csv_->Sync();
    const std::uint64_t bytes = csv_->bytes(), hash = csv_->hash();
    checkpoint_runs_ = start_;
    checkpoint_time_ = Clock::now();
    nlohmann::json cp;
    cp["format"] = "tra-montecarlo-checkpoint-1";
    cp["study_ini_fnv"] = Hex64(Fnv1a(study_ini_.data(), study_ini_.size()));
    cp["runs_done"] = start_;
    cp["runs_total"] = study_.mc.runs;
    cp["runs_csv_bytes"] = bytes;
    cp["runs_csv_fnv"] = Hex64(hash);
    cp["wall_s"] = WallSoFar();
    cp["sessions"] = sessions_;
    cp["envelope"] = acc_->EnvelopeState();
    cp["report"] = options_.report;
    cp["figures"] = options_.figures;
    if (sharded_) cp["shard"] = {{"shard", study_.mc.shard}, {"shards", study_.mc.shards}};
    WriteFileAtomically(dir_ + "/" + kCheckpointJson, cp.dump() + "\n");
  }

  PerformanceSummary Performance(std::uint64_t runs_this_session) const {
    const double wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    const double sims = static_cast<double>(runs_this_session * study_.mc.controllers.size());
    PerformanceSummary perf;
    perf.lanes = ResolveLanes(study_.base.sim.lanes);
    perf.wall_s = previous_wall_ + wall_s;
    perf.sessions = sessions_;
    perf.session_wall_s = wall_s;
    perf.session_simulation_s = sim_s_;
    perf.session_simulation_cpu_s_rank0 = sim_cpu_s_;
    perf.session_runs = runs_this_session;
    perf.runs_per_s = sim_s_ > 0 ? static_cast<double>(runs_this_session) / sim_s_ : 0.0;
    perf.simulations_per_s = sim_s_ > 0 ? sims / sim_s_ : 0.0;
    perf.threads_per_rank = simulators_.size();
    perf.ranks = comm_.size();
    return perf;
  }

  // The results as one set (FileSet): summary.json, which describes the
  // others, is removed first and appears last, so that a reader never sees
  // it beside files of another study. The checkpoint and the partial runs
  // file stay until the set is in place, so that a failure on the way (or a
  // SIGKILL) leaves a study that --resume completes; the checkpoint goes
  // first, so that it never outlives its runs file.
  void WriteResults(std::uint64_t runs_this_session) {
    csv_->Close();
    result_.summary = acc_->Summary(acc_->ReadBack(csv_->path()));
    result_.summary.performance = Performance(runs_this_session);
    result_.summary.crosscheck = StudyCrosscheck(study_, options_.threads);
    WriteStudyResults(study_, dir_, acc_->EnvelopeCsv(), csv_->path(), result_.summary);
    std::remove((dir_ + "/" + kCheckpointJson).c_str());
    std::remove(csv_->path().c_str());
  }

  // shard.json: the study and the runs of this shard; once finished, what the merge needs.
  nlohmann::ordered_json ShardJson(bool finished, const PerformanceSummary* perf = nullptr) const {
    nlohmann::ordered_json j;
    j["format"] = kShardFormat;
    j["study_hash"] = StudyHash(study_);
    j["study_ini_fnv"] = Hex64(Fnv1a(study_ini_.data(), study_ini_.size()));
    j["design"] = ShardDesign(study_);
    j["shard"] = study_.mc.shard;
    j["shards"] = study_.mc.shards;
    j["first_run"] = range_.first;
    j["end_run"] = range_.end;
    j["finished"] = finished;
    if (!finished) return j;
    j["runs_csv_bytes"] = csv_->bytes();
    j["runs_csv_fnv"] = Hex64(csv_->hash());
    j["performance"] = PerformanceJson(*perf);
    j["envelope"] = acc_->EnvelopeState();
    return j;
  }

  // A finished shard: study.ini, runs.csv of its rows and shard.json (last,
  // the set's marker), then the checkpoint and the partial file go.
  void WriteShard(std::uint64_t runs_this_session) {
    csv_->Close();
    const PerformanceSummary perf = Performance(runs_this_session);
    FileSet results;
    results.Add(dir_ + "/" + kStudyIni, study_ini_);
    results.AddCopy(dir_ + "/" + kRunsCsv, csv_->path());
    results.Add(dir_ + "/" + kShardJson, ShardJson(true, &perf).dump(1) + "\n");
    results.Commit();
    std::remove((dir_ + "/" + kCheckpointJson).c_str());
    std::remove(csv_->path().c_str());
  }

  const Study& study_;
  const EngineOptions& options_;
  parallel::Comm& comm_;
  const std::string dir_;
  const Clock::time_point t0_ = Clock::now();
  const Sampler sampler_;
  const std::vector<double> times_;
  std::vector<Simulator> simulators_;
  const std::string study_ini_;
  const RunRange range_;  // the runs of this process: a shard's, or every run
  const bool sharded_;
  EngineResult result_;
  std::unique_ptr<StudyAccumulator> acc_;
  std::unique_ptr<RunsFile> csv_;
  std::uint64_t start_ = 0, block_ = 0;
  std::uint64_t checkpoint_runs_ = 0;  // start_ at the last checkpoint
  Clock::time_point checkpoint_time_ = Clock::now();
  double previous_wall_ = 0, sim_s_ = 0, sim_cpu_s_ = 0;
  int sessions_ = 1;
  bool hook_fired_ = false;
};

}  // namespace

EngineResult RunStudy(const Study& study, const EngineOptions& options, parallel::Comm& comm) {
  return Session(study, options, comm).Run();
}

}  // namespace tra::montecarlo
