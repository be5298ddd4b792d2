// One writer per output folder (src/base/folder_lock.cpp): a second process is refused while the
// first holds a folder, and names it; a lock of a process that ended (SIGKILL included) blocks no
// one; readers are refused while a writer works, and create no file; without a run's scope no lock.
#include "base/folder_lock.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "base/errors.hpp"
#include "support/scratch_dir.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;
using FolderLockTest = tra::testing::ScratchDirTest;

// Runs `fn` in a child process; returns what it wrote to its pipe (its refusal, or "taken").
template <class Fn>
std::string InChild(Fn fn) {
  int fds[2];
  if (::pipe(fds) != 0) return "no pipe";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::string said = "taken";
    try {
      const FolderLockScope scope("tra child");
      fn();
    } catch (const UsageError& e) {
      said = e.what();
    }
    if (::write(fds[1], said.data(), said.size()) < 0) _exit(2);
    _exit(0);
  }
  ::close(fds[1]);
  std::string said;
  char buffer[512];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) > 0;) said.append(buffer, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return said;
}

std::string Text(const fs::path& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST_F(FolderLockTest, ASecondProcessIsRefusedAndToldWhoHoldsTheFolder) {
  const std::string dir = dir_.string();
  {
    const FolderLockScope scope("tra simulate --out x");
    LockFolderForWriting(dir);
    EXPECT_EQ(Text(dir_ / ".tra.lock"), "pid " + std::to_string(::getpid()) + ": tra simulate --out x\n");
    LockFolderForWriting(dir);  // again by the same run: nothing
    EXPECT_EQ(InChild([&] { LockFolderForWriting(dir); }),
              "--out " + dir + ": in use by another tra run (pid " + std::to_string(::getpid()) +
                  ": tra simulate --out x); one run writes into a folder at a time");
    EXPECT_EQ(InChild([&] { LockFolderForReading(dir); }),
              dir + ": being written by another tra run (pid " + std::to_string(::getpid()) +
                  ": tra simulate --out x); read it once that run has ended");
  }
  EXPECT_FALSE(fs::exists(dir_ / ".tra.lock"));  // removed at the end of the run
  EXPECT_EQ(InChild([&] { LockFolderForWriting(dir); }), "taken");
}

TEST_F(FolderLockTest, ALockLeftByAKilledProcessBlocksNoOne) {
  const std::string dir = dir_.string();
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const FolderLockScope scope("tra montecarlo --out x");
    LockFolderForWriting(dir);
    if (::write(ready[1], "1", 1) < 0) _exit(2);
    ::pause();
    _exit(0);
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_NE(InChild([&] { LockFolderForWriting(dir); }).find("in use by another tra run (pid " + std::to_string(pid)),
            std::string::npos);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  EXPECT_TRUE(fs::exists(dir_ / ".tra.lock"));  // left behind, but no one holds it
  EXPECT_EQ(InChild([&] { LockFolderForWriting(dir); }), "taken");
  ::close(ready[0]);
  ::close(ready[1]);
}

TEST_F(FolderLockTest, ReadersShareAFolderAndCreateNoFile) {
  const std::string dir = dir_.string();
  const FolderLockScope scope("tra worstcase --compare x");
  LockFolderForReading(dir);
  EXPECT_FALSE(fs::exists(dir_ / ".tra.lock"));
  std::ofstream(dir_ / ".tra.lock").close();  // a lock file of an earlier run, held by no one
  EXPECT_EQ(InChild([&] { LockFolderForReading(dir); }), "taken");
}

TEST_F(FolderLockTest, NoLockOutsideARun) {
  LockFolderForWriting(dir_.string());
  EXPECT_FALSE(fs::exists(dir_ / ".tra.lock"));
  EXPECT_EQ(InChild([&] { LockFolderForWriting(dir_.string()); }), "taken");
}

}  // namespace
}  // namespace tra
