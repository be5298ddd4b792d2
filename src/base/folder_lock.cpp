#include "base/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>

#include "base/errors.hpp"
#include "base/files.hpp"

namespace tra {
namespace {

constexpr const char* kLockName = ".tra.lock";

struct Held {
  int fd = -1;
  bool exclusive = false;
  std::string path;
  int slot = -1;  // removal on a signal (base/files.hpp)
};

struct Registry {
  std::mutex mutex;
  pid_t owner = 0;
  int active = 0;  // scopes alive
  std::string command;
  std::map<std::string, Held> held;  // by the folder's canonical path
};

// The registry of this process. A child made by fork() (without exec: the lock files are O_CLOEXEC)
// starts with none of its parent's locks: it closes its copies of their descriptors, which releases
// nothing (the parent's descriptors still hold them), and takes its own.
Registry& Locks() {
  static Registry registry;
  std::lock_guard<std::mutex> guard(registry.mutex);
  if (registry.owner != ::getpid()) {
    for (auto& [dir, h] : registry.held) {
      ReleaseTemporary(h.slot);
      ::close(h.fd);
    }
    registry.held.clear();
    registry.active = 0;
    registry.owner = ::getpid();
  }
  return registry;
}

std::string Canonical(const std::string& dir) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(dir, ec);
  return ec ? dir : p.string();
}

// What the holder wrote into the lock file: "pid N: COMMAND".
std::string Holder(int fd) {
  char buffer[512];
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  if (n <= 0) return "a process that has not said which";
  std::string text(buffer, static_cast<size_t>(n));
  while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
  return text;
}

// Opens DIR/.tra.lock and locks it; a lock file removed by its holder between our open and our lock
// is opened again (the inode the path names must be the one locked).
void Take(const std::string& dir, bool exclusive, Registry& r) {
  const std::string key = Canonical(dir);
  auto it = r.held.find(key);
  if (it != r.held.end() && (it->second.exclusive || !exclusive)) return;
  const std::string path = dir + "/" + kLockName;
  for (int attempt = 0; attempt < 100; ++attempt) {
    // A reader creates no lock file: without one no writer is at work (a writer makes it first).
    const int fd = exclusive ? ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)
                             : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      if (!exclusive) return;
      throw UsageError("--out " + dir + ": cannot create " + path + ": " + std::strerror(errno));
    }
    if (::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
      const std::string holder = Holder(fd);
      ::close(fd);
      if (exclusive)
        throw UsageError("--out " + dir + ": in use by another tra run (" + holder +
                         "); one run writes into a folder at a time");
      throw UsageError(dir + ": being written by another tra run (" + holder + "); read it once that run has ended");
    }
    struct stat open_st, path_st;
    if (::fstat(fd, &open_st) == 0 && ::stat(path.c_str(), &path_st) == 0 && open_st.st_ino == path_st.st_ino &&
        open_st.st_dev == path_st.st_dev) {
      if (exclusive) {
        const std::string text = "pid " + std::to_string(::getpid()) + ": " + r.command + "\n";
        if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, text.data(), text.size(), 0) < 0) {
          // The lock holds all the same; only the message of a second run is the poorer.
        }
      }
      if (it != r.held.end()) {  // a shared lock this run held becomes the exclusive one
        ReleaseTemporary(it->second.slot);
        ::close(it->second.fd);
        r.held.erase(it);
      }
      r.held[key] = Held{fd, exclusive, path, exclusive ? RegisterTemporary(path) : -1};
      return;
    }
    ::close(fd);  // its holder removed it as we opened it: open the new one
  }
  throw UsageError("--out " + dir + ": its lock file " + path + " keeps being replaced");
}

}  // namespace

FolderLockScope::FolderLockScope(std::string command) {
  Registry& r = Locks();
  std::lock_guard<std::mutex> guard(r.mutex);
  if (r.active++ == 0) r.command = std::move(command);
}

FolderLockScope::~FolderLockScope() {
  Registry& r = Locks();
  std::lock_guard<std::mutex> guard(r.mutex);
  if (--r.active > 0) return;
  for (auto& [dir, h] : r.held) {
    // Removed while still locked, so that a run waiting on this inode finds it gone and opens anew.
    if (h.exclusive) ::unlink(h.path.c_str());
    ReleaseTemporary(h.slot);
    ::close(h.fd);
  }
  r.held.clear();
}

void LockFolderForWriting(const std::string& dir) {
  Registry& r = Locks();
  std::lock_guard<std::mutex> guard(r.mutex);
  if (r.active) Take(dir, true, r);
}

void LockFolderForReading(const std::string& dir) {
  Registry& r = Locks();
  std::lock_guard<std::mutex> guard(r.mutex);
  if (r.active) Take(dir, false, r);
}

}  // namespace tra
