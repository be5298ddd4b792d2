// One writer per output folder. A command's run holds an advisory lock (flock) on DIR/.tra.lock of
// every folder it writes, from the moment the folder is made ready (EnsureWritableDir) to the end of
// the run; a second run into a folder in use is refused at once, naming the process that holds it.
// The kernel drops the lock when its holder ends in any way, SIGKILL included, so a lock file left
// behind never blocks the next run. Readers of a result folder (reports, replays, comparisons)
// take the same lock shared: they wait for no one, but are refused while a writer is at work.
#pragma once

#include <string>

namespace tra {

/// The span of one command's run: locks are taken only while one is alive (so that library code
/// and tests that make folders outside a run take none), and all of them are released, and their
/// lock files removed, when the last one alive ends (scopes of one process nest and share the locks).
class FolderLockScope {
 public:
  /// `command`: the run's own description, written into the lock file for the message a second run gets.
  explicit FolderLockScope(std::string command);
  ~FolderLockScope();
  FolderLockScope(const FolderLockScope&) = delete;
  FolderLockScope& operator=(const FolderLockScope&) = delete;
};

/// Takes DIR for writing for the rest of the run (nothing without a FolderLockScope; again for a
/// folder this run holds already, nothing).
/// @throws UsageError "--out DIR: in use by another tra run (pid N: COMMAND); one run writes into a
///         folder at a time" if another process holds it.
void LockFolderForWriting(const std::string& dir);

/// Takes DIR for reading for the rest of the run: refused while another process writes into it.
/// @throws UsageError "DIR: being written by another tra run (pid N: COMMAND)".
void LockFolderForReading(const std::string& dir);

}  // namespace tra
