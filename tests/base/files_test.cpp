// Files written under a temporary name and renamed (src/base/files.cpp).
#include "base/files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "base/errors.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;

class FilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("tra_files_" + std::to_string(::getpid()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  size_t Entries() const { return static_cast<size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator())); }
  fs::path dir_;
};

TEST_F(FilesTest, WriteFileAtomicallyReplacesTheWholeFileAndLeavesNoTemporary) {
  const std::string path = (dir_ / "a.txt").string();
  WriteFileAtomically(path, "first\n");
  WriteFileAtomically(path, "second\n");
  EXPECT_EQ(ReadFile(path), "second\n");
  EXPECT_EQ(Entries(), 1u);
}

TEST_F(FilesTest, AnUncommittedFileLeavesTheOldOneAndNoTemporary) {
  const std::string path = (dir_ / "b.txt").string();
  WriteFileAtomically(path, "old\n");
  {
    AtomicFile f(path);
    std::fputs("half", f.get());
  }  // destroyed without Commit
  EXPECT_EQ(ReadFile(path), "old\n");
  EXPECT_EQ(Entries(), 1u);
}

TEST_F(FilesTest, CommitToAnotherNameKeepsTheFinalName) {
  const std::string path = (dir_ / "c.txt").string(), other = (dir_ / "c.partial.txt").string();
  AtomicFile f(path);
  std::fputs("x", f.get());
  f.Commit(other);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(ReadFile(other), "x");
}

TEST_F(FilesTest, TemporaryNamesAreUnique) {
  EXPECT_NE(TemporaryName("p"), TemporaryName("p"));
  EXPECT_EQ(TemporaryName("dir/p").rfind("dir/p.tmp-", 0), 0u);
}

TEST_F(FilesTest, EnsureWritableDirCreatesAndRefusesWithAUsageError) {
  const std::string sub = (dir_ / "x" / "y").string();
  EnsureWritableDir(sub);
  EXPECT_TRUE(fs::is_directory(sub));
  EXPECT_EQ(static_cast<size_t>(std::distance(fs::directory_iterator(sub), fs::directory_iterator())), 0u)
      << "the write probe is removed";
  const std::string file = (dir_ / "f").string();
  WriteFileAtomically(file, "");
  try {
    EnsureWritableDir(file);
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--out " + file + ": ", 0), 0u) << e.what();
  }
  EXPECT_THROW(EnsureWritableDir(""), UsageError);
}

TEST_F(FilesTest, ReadFileOfAMissingFileNamesIt) {
  const std::string path = (dir_ / "missing").string();
  try {
    ReadFile(path);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot be opened for reading");
  }
}

// A process id no process has: one past the largest possible.
long DeadPid() {
  std::ifstream in("/proc/sys/kernel/pid_max");
  long max = 4194304;
  in >> max;
  return max + 1;
}

TEST_F(FilesTest, EnsureWritableDirRemovesTheTemporariesOfDeadProcessesOnly) {
  const fs::path stale = dir_ / ("summary.json.tmp-" + std::to_string(DeadPid()) + "-0");
  const fs::path live = dir_ / ("summary.json.tmp-" + std::to_string(::getppid()) + "-0");
  const fs::path other = dir_ / "notes.tmp-draft";
  for (const fs::path& p : {stale, live, other}) std::ofstream(p) << "x";
  EnsureWritableDir(dir_.string());
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
}

TEST_F(FilesTest, AFileSetAppearsWithItsLastFileLastAndTheOldLastOneGoesFirst) {
  const std::string a = (dir_ / "data.csv").string(), summary = (dir_ / "summary.json").string();
  WriteFileAtomically(a, "old data\n");
  WriteFileAtomically(summary, "old summary\n");
  {
    FileSet set;
    set.Add(a, "new data\n");
    set.Add(summary, "new summary\n");
    EXPECT_EQ(ReadFile(summary), "old summary\n");  // nothing changes before Commit
    set.Commit();
  }
  EXPECT_EQ(ReadFile(a), "new data\n");
  EXPECT_EQ(ReadFile(summary), "new summary\n");
  EXPECT_EQ(Entries(), 2u);
  {
    FileSet set;
    set.Add(a, "never\n");
  }  // not committed: no temporary left, the files as they were
  EXPECT_EQ(ReadFile(a), "new data\n");
  EXPECT_EQ(Entries(), 2u);
}

// AddCopy: the copy is the source byte for byte (more than one block of it),
// the source stays, and a missing source is named.
TEST_F(FilesTest, AFileSetCopiesAFileThatStaysWhereItIs) {
  const std::string source = (dir_ / "runs.partial.csv").string(), target = (dir_ / "runs.csv").string();
  std::string text;
  for (int i = 0; i < 20000; ++i) text += std::to_string(i) + ",0.125\n";  // about 200 kB
  WriteFileAtomically(source, text);
  {
    FileSet set;
    set.AddCopy(target, source);
    EXPECT_FALSE(fs::exists(target));  // nothing before Commit
    set.Commit();
  }
  EXPECT_EQ(ReadFile(target), text);
  EXPECT_EQ(ReadFile(source), text);
  EXPECT_EQ(Entries(), 2u);
  FileSet set;
  try {
    set.AddCopy(target, (dir_ / "nowhere.csv").string());
    ADD_FAILURE() << "a missing source was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere.csv: cannot be opened for reading"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Entries(), 2u);
}

}  // namespace
}  // namespace tra
