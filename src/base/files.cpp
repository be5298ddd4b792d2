#include "base/files.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "base/errors.hpp"
#include "base/folder_lock.hpp"

namespace fs = std::filesystem;

namespace tra {
namespace {

constexpr const char* kTempMark = ".tmp-";

// The temporaries of the open AtomicFiles, for the signal handler: fixed
// slots, so that the handler reads them without locks or allocation.
constexpr int kTempSlots = 64;
constexpr size_t kTempPathMax = 1024;
struct TempSlot {
  std::atomic<bool> used{false};
  char path[kTempPathMax];
};
TempSlot g_temps[kTempSlots];

}  // namespace

int RegisterTemporary(const std::string& path) {
  if (path.size() >= kTempPathMax) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    bool expected = false;
    if (!g_temps[i].used.load() && g_temps[i].used.compare_exchange_strong(expected, true)) {
      std::memcpy(g_temps[i].path, path.c_str(), path.size() + 1);
      return i;
    }
  }
  return -1;  // more open at once than slots: the next run removes it if need be
}

void ReleaseTemporary(int slot) {
  if (slot >= 0) g_temps[slot].used.store(false);
}

namespace {

extern "C" void RemoveTemporariesAndDie(int sig) {
  for (auto& slot : g_temps)
    if (slot.used.load()) ::unlink(slot.path);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// The process id in a temporary's name "NAME.tmp-PID-N" (0 if it is not one).
long TemporaryPid(const std::string& name) {
  const size_t mark = name.rfind(kTempMark);
  if (mark == std::string::npos) return 0;
  const std::string rest = name.substr(mark + std::strlen(kTempMark));
  const size_t dash = rest.find('-');
  if (dash == std::string::npos || dash == 0 || rest.find_first_not_of("0123456789-") != std::string::npos) return 0;
  return std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
}

}  // namespace

void RemoveStaleTemporaries(const std::string& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = TemporaryPid(it->path().filename().string());
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove(it->path(), ec);
  }
}

void RemoveTemporariesOnSignal() {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = RemoveTemporariesAndDie;
  sigemptyset(&action.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &action, nullptr);
}

void EnsureWritableDir(const std::string& dir) {
  if (dir.empty()) throw UsageError("--out must name a folder");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw UsageError("--out " + dir + ": cannot create the folder: " + ec.message());
  if (!fs::is_directory(dir, ec)) throw UsageError("--out " + dir + ": is not a folder");
  const std::string probe = dir + "/.tra-write-test-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (!f) throw UsageError("--out " + dir + ": folder is not writable: " + std::strerror(errno));
  std::fclose(f);
  std::remove(probe.c_str());
  LockFolderForWriting(dir);
  RemoveStaleTemporaries(dir);
}

std::string TemporaryName(const std::string& path) {
  // Unique per process and per call, so threads writing into one folder
  // never share a temporary name.
  static std::atomic<unsigned long> counter{0};
  return path + kTempMark + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
}

AtomicFile::AtomicFile(std::string final_path) : final_path_(std::move(final_path)) {
  temp_path_ = TemporaryName(final_path_);
  slot_ = RegisterTemporary(temp_path_);
  file_ = std::fopen(temp_path_.c_str(), "w");
  if (!file_) {
    ReleaseTemporary(slot_);
    throw std::runtime_error("cannot write " + temp_path_ + ": " + std::strerror(errno));
  }
}

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    std::remove(temp_path_.c_str());
  }
  ReleaseTemporary(slot_);
}

void AtomicFile::Commit(const std::string& path) {
  const std::string target = path.empty() ? final_path_ : path;
  const bool write_ok = std::fflush(file_) == 0 && !std::ferror(file_);
  const bool close_ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!write_ok || !close_ok) {
    std::remove(temp_path_.c_str());
    ReleaseTemporary(slot_);
    slot_ = -1;
    throw std::runtime_error("cannot write " + target + ": " + std::strerror(errno));
  }
  const bool renamed = std::rename(temp_path_.c_str(), target.c_str()) == 0;
  const int error = errno;
  if (!renamed) std::remove(temp_path_.c_str());
  ReleaseTemporary(slot_);
  slot_ = -1;
  if (!renamed) throw std::runtime_error("cannot rename to " + target + ": " + std::strerror(error));
}

void WriteFileAtomically(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  std::fwrite(text.data(), 1, text.size(), f.get());
  f.Commit();
}

void FileSet::Add(const std::string& path, const std::string& text) {
  auto file = std::make_unique<AtomicFile>(path);
  if (std::fwrite(text.data(), 1, text.size(), file->get()) != text.size())
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  files_.push_back(std::move(file));
  paths_.push_back(path);
}

void FileSet::AddCopy(const std::string& path, const std::string& source) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(source.c_str(), "rb"), &std::fclose);
  if (!in) throw std::runtime_error(source + ": cannot be opened for reading");
  auto file = std::make_unique<AtomicFile>(path);
  std::vector<char> block(1 << 16);
  for (size_t n; (n = std::fread(block.data(), 1, block.size(), in.get())) > 0;)
    if (std::fwrite(block.data(), 1, n, file->get()) != n)
      throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  if (std::ferror(in.get())) throw std::runtime_error(source + ": read error");
  files_.push_back(std::move(file));
  paths_.push_back(path);
}

void FileSet::Commit() {
  if (files_.empty()) return;
  std::remove(paths_.back().c_str());
  for (size_t i = 0; i < files_.size(); ++i) files_[i]->Commit(paths_[i]);
  files_.clear();
  paths_.clear();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be opened for reading");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace tra
