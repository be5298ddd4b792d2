#include "base/files.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "base/errors.hpp"

namespace fs = std::filesystem;

namespace tra {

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
}

std::string TemporaryName(const std::string& path) {
  // Unique per process and per call, so threads writing into one folder
  // never share a temporary name.
  static std::atomic<unsigned long> counter{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
}

AtomicFile::AtomicFile(std::string final_path) : final_path_(std::move(final_path)) {
  temp_path_ = TemporaryName(final_path_);
  file_ = std::fopen(temp_path_.c_str(), "w");
  if (!file_) throw std::runtime_error("cannot write " + temp_path_ + ": " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    std::remove(temp_path_.c_str());
  }
}

void AtomicFile::Commit(const std::string& path) {
  const std::string target = path.empty() ? final_path_ : path;
  const bool write_ok = std::fflush(file_) == 0 && !std::ferror(file_);
  const bool close_ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!write_ok || !close_ok) {
    std::remove(temp_path_.c_str());
    throw std::runtime_error("cannot write " + target + ": " + std::strerror(errno));
  }
  if (std::rename(temp_path_.c_str(), target.c_str()) != 0) {
    std::remove(temp_path_.c_str());
    throw std::runtime_error("cannot rename to " + target + ": " + std::strerror(errno));
  }
}

void WriteFileAtomically(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  std::fwrite(text.data(), 1, text.size(), f.get());
  f.Commit();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be opened for reading");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace tra
