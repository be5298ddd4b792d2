#include "montecarlo/engine.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <thread>

#include "io/output.hpp"
#include "montecarlo/stats.hpp"
#include "montecarlo/accumulate.hpp"
#include "montecarlo/run.hpp"
#include "sim/simulator.hpp"

namespace tra::montecarlo {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The signal that asks the study to stop (0: none). Set by the handler: a
// lock-free atomic store is async-signal-safe.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be lock-free");

extern "C" void OnStopSignal(int sig) {
  if (g_signal.load() != 0) {
    // A second signal: stop at once, the default way.
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal.store(sig);
}

// Installs the handlers for the duration of a study and restores the old ones.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal.store(0);
    struct sigaction action;
    std::memset(&action, 0, sizeof action);
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_, old_term_;
};

// runs.csv while it is written: a temporary file in the study folder, its
// length and FNV-1a hash kept as it grows (checkpoints record both).
class RunsFile {
 public:
  explicit RunsFile(const std::string& dir)
      : temp_(dir + "/.runs.csv.tmp-" + std::to_string(::getpid())) {
    file_ = std::fopen(temp_.c_str(), "wb");
    if (!file_) throw std::runtime_error("cannot write " + temp_ + ": " + std::strerror(errno));
  }
  ~RunsFile() {
    if (file_) std::fclose(file_);
    if (!committed_) std::remove(temp_.c_str());
  }
  RunsFile(const RunsFile&) = delete;
  RunsFile& operator=(const RunsFile&) = delete;

  void Append(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size())
      throw std::runtime_error("cannot write " + temp_ + ": " + std::strerror(errno));
    bytes_ += text.size();
    hash_ = Fnv1a(text.data(), text.size(), hash_);
  }
  void Close() {
    if (!file_) return;
    const bool ok = std::fflush(file_) == 0 && !std::ferror(file_) && ::fsync(::fileno(file_)) == 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok || !closed) throw std::runtime_error("cannot write " + temp_ + ": " + std::strerror(errno));
  }
  void CommitTo(const std::string& path) {
    Close();
    if (std::rename(temp_.c_str(), path.c_str()) != 0)
      throw std::runtime_error("cannot rename " + temp_ + " to " + path + ": " + std::strerror(errno));
    committed_ = true;
  }
  const std::string& temp_path() const { return temp_; }
  std::uint64_t bytes() const { return bytes_; }
  std::uint64_t hash() const { return hash_; }

 private:
  std::string temp_;
  std::FILE* file_ = nullptr;
  std::uint64_t bytes_ = 0;
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
  bool committed_ = false;
};

// CPU time of this process so far (user + system, all threads) [s].
double CpuSeconds() {
  struct rusage usage;
  if (getrusage(RUSAGE_SELF, &usage) != 0) return kNaN;
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return s(usage.ru_utime) + s(usage.ru_stime);
}

std::string Hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot be opened for reading");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string Duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  std::ostringstream os;
  if (s >= 3600) os << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  else if (s >= 60) os << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  else os << s << "s";
  return os.str();
}

// The progress bar: a thread that redraws one stderr line four times a second.
class Progress {
 public:
  Progress(bool enabled, std::uint64_t total, std::uint64_t start)
      : enabled_(enabled), total_(total), start_(start), begin_(Clock::now()) {
    done_.store(start);
    if (enabled_) thread_ = std::thread([this] { Loop(); });
  }
  ~Progress() {
    if (!enabled_) return;
    stop_.store(true);
    thread_.join();
    Draw();
    std::fputc('\n', stderr);
    std::fflush(stderr);
  }
  void Set(std::uint64_t done) { done_.store(done); }

 private:
  void Loop() {
    while (!stop_.load()) {
      Draw();
      for (int i = 0; i < 5 && !stop_.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  void Draw() {
    const std::uint64_t done = std::min(done_.load(), total_);
    const double elapsed = std::chrono::duration<double>(Clock::now() - begin_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done - start_) / elapsed : 0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : -1;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * static_cast<double>(done) / static_cast<double>(total_));
    std::string bar(static_cast<size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r[%s] %llu/%llu runs  %.1f runs/s  ETA %s   ", bar.c_str(),
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_), rate,
                 eta < 0 ? "?" : Duration(eta).c_str());
    std::fflush(stderr);
  }
  bool enabled_;
  std::uint64_t total_, start_;
  Clock::time_point begin_;
  std::atomic<std::uint64_t> done_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

constexpr std::uint64_t kStopByHook = 1000;  // AllMax code: the interrupt_after hook

// Runs `items` (ascending run indices) on `simulators.size()` threads. Items
// are handed out in order and every one handed out is finished, so the
// finished ones are a prefix; the hand-out stops on a signal or at the hook.
std::vector<RunRecord> RunItems(const Study& study, const Sampler& sampler, const std::vector<double>& times,
                                const std::vector<std::uint64_t>& items, std::vector<Simulator>& simulators,
                                std::uint64_t interrupt_after, bool& hook_fired, std::atomic<std::uint64_t>& counter) {
  const size_t n = items.size();
  std::vector<RunRecord> records(n);
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::atomic<size_t> finished{0};
  auto work = [&](size_t worker) {
    while (true) {
      if (g_signal.load() != 0 || stop.load()) break;
      const size_t i = next.fetch_add(1);
      if (i >= n) break;
      if (interrupt_after != 0 && items[i] >= interrupt_after) {
        stop.store(true);
        break;
      }
      records[i] = SimulateSample(study, sampler, items[i], simulators[worker], times);
      finished.fetch_add(1);
      counter.fetch_add(1);
    }
  };
  const size_t threads = std::min(simulators.size(), std::max<size_t>(n, 1));
  std::vector<std::thread> pool;
  for (size_t w = 1; w < threads; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  hook_fired = hook_fired || stop.load();
  records.resize(finished.load());
  return records;
}

}  // namespace

nlohmann::json ReadCheckpoint(const std::string& dir) {
  const std::string path = dir + "/" + kCheckpointJson;
  if (!fs::exists(path)) {
    if (fs::exists(dir + "/" + kSummaryJson))
      throw std::invalid_argument("--resume " + dir + ": the study there is complete (no " + kCheckpointJson + ")");
    throw std::invalid_argument("--resume " + dir + ": no interrupted study there (no " + std::string(kCheckpointJson) + ")");
  }
  nlohmann::json cp;
  try {
    cp = nlohmann::json::parse(ReadWholeFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(path + ": not a checkpoint: " + e.what());
  }
  if (!cp.is_object() || cp.value("format", "") != "tra-montecarlo-checkpoint-1")
    throw std::invalid_argument(path + ": not a tra montecarlo checkpoint");
  for (const char* key : {"study_ini_fnv", "runs_done", "runs_csv_bytes", "runs_csv_fnv", "envelope"})
    if (!cp.contains(key)) throw std::invalid_argument(path + ": lacks '" + std::string(key) + "'");
  return cp;
}

EngineResult RunStudy(const Study& study, const EngineOptions& options, Comm& comm) {
  const auto t0 = Clock::now();
  SignalGuard signals;
  const std::string& dir = options.out_dir;
  const std::uint64_t total = study.mc.runs;
  const Sampler sampler(study.mc.sampling, study.mc.seed, total, study.inputs.size());
  const std::vector<double> times = EnvelopeTimes(study);
  std::vector<Simulator> simulators(static_cast<size_t>(std::max(1, options.threads)));
  const std::string study_ini = StudyIni(study);

  EngineResult result;
  std::unique_ptr<StudyAccumulator> acc;
  std::unique_ptr<RunsFile> csv;
  std::uint64_t start = 0;
  double previous_wall = 0;
  int sessions = 1;

  // Rank 0 prepares the folder (a fresh file, or the checkpoint's state);
  // its verdict goes to every rank, so that all stop together on bad input.
  std::string error;
  if (comm.root()) {
    try {
      acc = std::make_unique<StudyAccumulator>(study);
      if (options.resume) {
        const nlohmann::json cp = ReadCheckpoint(dir);
        const std::string ini_path = dir + "/" + kStudyIni;
        if (cp["study_ini_fnv"].get<std::string>() != Hex(Fnv1a(study_ini.data(), study_ini.size())))
          throw std::invalid_argument("--resume " + dir + ": " + ini_path +
                                      " is not the study the checkpoint was written for");
        const std::string partial_path = dir + "/" + kRunsPartialCsv;
        const std::string partial = ReadWholeFile(partial_path);
        if (partial.size() != cp["runs_csv_bytes"].get<std::uint64_t>() ||
            Hex(Fnv1a(partial.data(), partial.size())) != cp["runs_csv_fnv"].get<std::string>())
          throw std::invalid_argument("--resume " + dir + ": " + partial_path +
                                      " does not match the checkpoint (changed since the interruption?)");
        start = cp["runs_done"].get<std::uint64_t>();
        if (start > total) throw std::invalid_argument("--resume " + dir + ": the checkpoint has more runs than the study");
        std::uint64_t seen = 0;
        try {
          ReadRunsCsv(partial_path, study, start, [&](const RunRecord& record) {
            acc->Add(record);
            ++seen;
          });
        } catch (const std::runtime_error& e) {
          throw std::invalid_argument(std::string("--resume: ") + e.what());
        }
        if (seen != start)
          throw std::invalid_argument("--resume " + dir + ": " + partial_path + " holds " + std::to_string(seen) +
                                      " runs, the checkpoint says " + std::to_string(start));
        acc->RestoreEnvelope(cp["envelope"]);
        previous_wall = cp.value("wall_s", 0.0);
        sessions = cp.value("sessions", 1) + 1;
        csv = std::make_unique<RunsFile>(dir);
        csv->Append(partial);
      } else {
        if (fs::exists(dir + "/" + kCheckpointJson))
          throw std::invalid_argument("--out " + dir + " holds an interrupted study (" + kCheckpointJson +
                                      "): continue it with --resume " + dir + ", or remove that file to start afresh");
        csv = std::make_unique<RunsFile>(dir);
        csv->Append(RunsCsvHeader(study));
      }
    } catch (const std::invalid_argument& e) {
      error = e.what();
    }
  }
  comm.Broadcast(error);
  if (!error.empty()) throw std::invalid_argument(error);
  comm.Broadcast(start);
  // Block size: 64 samples per worker of the job, so that the idle tail of
  // each block (at most one run per worker) costs under 2 %.
  std::uint64_t block = 64 * static_cast<std::uint64_t>(simulators.size()) * static_cast<std::uint64_t>(comm.size());
  comm.Broadcast(block);

  const std::uint64_t first = start;
  std::atomic<std::uint64_t> local_counter{0};
  std::unique_ptr<Progress> progress;
  if (comm.root()) progress = std::make_unique<Progress>(options.progress, total, start);
  // While a block runs, rank 0 sees only its own runs: it scales them by
  // the rank count for the bar.
  std::atomic<bool> progress_running{true};
  std::thread progress_feeder;
  std::atomic<std::uint64_t> block_start{start};
  if (progress && options.progress) {
    progress_feeder = std::thread([&] {
      while (progress_running.load()) {
        progress->Set(block_start.load() + local_counter.load() * static_cast<std::uint64_t>(comm.size()));
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }

  const auto t_sim = Clock::now();
  const double cpu_sim = CpuSeconds();
  std::uint64_t stop_code = 0;
  bool hook_fired = false;
  try {
    while (start < total) {
      const std::uint64_t end = std::min(total, start + block);
      std::vector<std::uint64_t> mine;
      for (std::uint64_t i = start + static_cast<std::uint64_t>(comm.rank()); i < end;
           i += static_cast<std::uint64_t>(comm.size()))
        mine.push_back(i);
      block_start.store(start);
      local_counter.store(0);
      std::vector<RunRecord> records =
          RunItems(study, sampler, times, mine, simulators, options.interrupt_after, hook_fired, local_counter);
      if (comm.distributed()) {
        std::string bytes;
        for (const RunRecord& r : records) AppendRecord(r, bytes);
        const std::vector<std::string> gathered = comm.GatherToRoot(bytes);
        if (comm.root()) {
          records.clear();
          for (const std::string& b : gathered) {
            size_t offset = 0;
            while (offset < b.size()) records.push_back(ReadRecord(b, offset));
          }
          std::sort(records.begin(), records.end(), [](const RunRecord& a, const RunRecord& b) { return a.run < b.run; });
        }
      }
      std::uint64_t next = start;
      if (comm.root()) {
        std::string rows;
        for (const RunRecord& r : records) {
          if (r.run != next) {
            ++result.dropped;  // finished, but after a run another rank did not finish
            continue;
          }
          rows += RunsCsvRows(study, r);
          acc->Add(r);
          acc->AddEnvelope(r);
          ++next;
        }
        csv->Append(rows);
      }
      comm.Broadcast(next);
      start = next;
      block_start.store(start);
      local_counter.store(0);
      const std::uint64_t mine_code = g_signal.load() != 0 ? static_cast<std::uint64_t>(g_signal.load())
                                                           : (hook_fired ? kStopByHook : 0);
      stop_code = comm.AllMax(mine_code);
      if (stop_code != 0) break;
    }
  } catch (...) {
    progress_running.store(false);
    if (progress_feeder.joinable()) progress_feeder.join();
    throw;
  }
  progress_running.store(false);
  if (progress_feeder.joinable()) progress_feeder.join();
  if (progress) progress->Set(start);
  progress.reset();
  const double sim_s = std::chrono::duration<double>(Clock::now() - t_sim).count();
  const double sim_cpu_s = CpuSeconds() - cpu_sim;

  result.runs_done = start;
  const std::uint64_t runs_this_session = start - first;
  result.interrupted = start < total;
  result.signal = stop_code != 0 && stop_code != kStopByHook ? static_cast<int>(stop_code) : 0;

  if (comm.root()) {
    if (result.interrupted) {
      WriteFileAtomically(dir + "/" + kStudyIni, study_ini);
      const std::uint64_t bytes = csv->bytes(), hash = csv->hash();
      csv->CommitTo(dir + "/" + kRunsPartialCsv);
      const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
      nlohmann::json cp;
      cp["format"] = "tra-montecarlo-checkpoint-1";
      cp["study_ini_fnv"] = Hex(Fnv1a(study_ini.data(), study_ini.size()));
      cp["runs_done"] = start;
      cp["runs_total"] = total;
      cp["runs_csv_bytes"] = bytes;
      cp["runs_csv_fnv"] = Hex(hash);
      cp["wall_s"] = previous_wall + wall_s;
      cp["sessions"] = sessions;
      cp["envelope"] = acc->EnvelopeState();
      WriteFileAtomically(dir + "/" + kCheckpointJson, cp.dump() + "\n");
      return result;
    }
    csv->Close();
    const SpearmanTable spearman = acc->Spearman(csv->temp_path());
    nlohmann::ordered_json summary = acc->Summary(spearman);
    const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
    const double sims = static_cast<double>(runs_this_session * study.mc.controllers.size());
    nlohmann::ordered_json perf;
    perf["note"] = "the only part of summary.json that depends on the machine, the threads and the ranks";
    perf["wall_s"] = previous_wall + wall_s;
    perf["sessions"] = sessions;
    perf["session_wall_s"] = wall_s;
    perf["session_simulation_s"] = sim_s;
    perf["session_simulation_cpu_s_rank0"] = sim_cpu_s;
    perf["session_runs"] = runs_this_session;
    perf["runs_per_s"] = sim_s > 0 ? static_cast<double>(runs_this_session) / sim_s : 0.0;
    perf["simulations_per_s"] = sim_s > 0 ? sims / sim_s : 0.0;
    perf["threads_per_rank"] = simulators.size();
    perf["ranks"] = comm.size();
    summary["performance"] = perf;
    WriteFileAtomically(dir + "/" + kStudyIni, study_ini);
    WriteFileAtomically(dir + "/" + kEnvelopeCsv, acc->EnvelopeCsv());
    WriteFileAtomically(dir + "/" + kSummaryJson, summary.dump(2) + "\n");
    csv->CommitTo(dir + "/" + kRunsCsv);
    std::remove((dir + "/" + kCheckpointJson).c_str());
    std::remove((dir + "/" + kRunsPartialCsv).c_str());
  }
  return result;
}

}  // namespace tra::montecarlo
