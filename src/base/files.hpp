// Files: output folders, files written under a temporary name and renamed
// into place (so that a failure never leaves a half-written file or touches
// an earlier result), and reading a whole file.
#pragma once

#include <cstdio>
#include <string>

namespace tra {

/// Creates DIR if needed and checks that a file can be created in it.
/// @throws UsageError "--out DIR: ..." otherwise.
void EnsureWritableDir(const std::string& dir);

/// A file written under a temporary name in the same folder, renamed to its
/// final name by Commit(); removed by the destructor if never committed.
class AtomicFile {
 public:
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::FILE* get() { return file_; }
  /// Closes and renames to `path` (default: the final path given).
  /// @throws std::runtime_error if the file could not be written or renamed.
  void Commit(const std::string& path = "");

 private:
  std::string final_path_, temp_path_;
  std::FILE* file_ = nullptr;
};

/// Writes `text` to `path` atomically.
/// @throws std::runtime_error if it cannot be written.
void WriteFileAtomically(const std::string& path, const std::string& text);

/// The whole file, bytes as they are.
/// @throws std::runtime_error "PATH: cannot be opened for reading".
std::string ReadFile(const std::string& path);

/// A temporary name beside `path`, unique per process and per call.
std::string TemporaryName(const std::string& path);

}  // namespace tra
