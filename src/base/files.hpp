// Files: output folders, files written under a temporary name and renamed
// into place (so that a failure never leaves a half-written file or touches
// an earlier result), and reading a whole file.
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace tra {

/// Creates DIR if needed and checks that a file can be created in it; takes it
/// for this run's writing (LockFolderForWriting, base/folder_lock.hpp); removes
/// the stale temporaries of killed runs there (RemoveStaleTemporaries).
/// @throws UsageError "--out DIR: ..." otherwise, or when another run writes there.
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
  int slot_ = -1;  // in the signal handler's list of temporaries
};

/// Writes `text` to `path` atomically.
/// @throws std::runtime_error if it cannot be written.
void WriteFileAtomically(const std::string& path, const std::string& text);

/// The whole file, bytes as they are.
/// @throws std::runtime_error "PATH: cannot be opened for reading".
std::string ReadFile(const std::string& path);

/// A temporary name beside `path`, unique per process and per call.
std::string TemporaryName(const std::string& path);

/// Removes the temporaries (TemporaryName) in `dir` left by processes that no
/// longer run (a SIGKILL); those of running processes stay.
void RemoveStaleTemporaries(const std::string& dir);

/// Registers `path` to be removed if SIGINT, SIGTERM or SIGHUP ends the process
/// (RemoveTemporariesOnSignal); returns the slot for ReleaseTemporary, or -1
/// when every slot is taken (the file then stays behind, harmlessly).
int RegisterTemporary(const std::string& path);
/// Forgets a path registered by RegisterTemporary (the caller removes it).
void ReleaseTemporary(int slot);

/// Makes SIGINT, SIGTERM and SIGHUP remove the temporaries of the AtomicFiles
/// still open before the process ends the default way. Called once by main().
void RemoveTemporariesOnSignal();

/// Files that belong together, written under temporary names and renamed into
/// place by Commit() in the order added (so the last one added, e.g. a
/// summary that describes the others, appears last); the earlier version of
/// the last file is removed before the others are renamed, so that no reader
/// sees it beside the new ones. Uncommitted temporaries are removed.
class FileSet {
 public:
  /// Writes `text` under a temporary name beside `path`.
  /// @throws std::runtime_error if it cannot be written.
  void Add(const std::string& path, const std::string& text);
  /// Copies the file `source` (which stays where it is) under a temporary
  /// name beside `path`, in blocks: a large file is never held in memory.
  /// @throws std::runtime_error if `source` cannot be read or the copy written.
  void AddCopy(const std::string& path, const std::string& source);
  /// @throws std::runtime_error if a file cannot be renamed.
  void Commit();

 private:
  std::vector<std::unique_ptr<AtomicFile>> files_;
  std::vector<std::string> paths_;
};

}  // namespace tra
