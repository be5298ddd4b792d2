// Input files (src/base/input_file.cpp): only regular files, refused at once otherwise (a FIFO is not
// waited on), read within their bound, lines ended by LF, CRLF or a lone CR.
#include "base/input_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>
#include <vector>

#include "base/errors.hpp"
#include "support/scratch_dir.hpp"

namespace tra {
namespace {

using InputFileTest = tra::testing::ScratchDirTest;

std::string Refusal(const std::string& path, std::size_t max_bytes = kMaxInputBytes) {
  try {
    ReadInputFile(path, "study file", max_bytes);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST_F(InputFileTest, ReadsARegularFileWhole) {
  const std::string path = Write("a.ini", std::string("[sim]\nt_end = 2\n\0x", 18));
  EXPECT_EQ(ReadInputFile(path, "study file"), std::string("[sim]\nt_end = 2\n\0x", 18));
}

TEST_F(InputFileTest, RefusesWhatIsNotARegularFileAtOnce) {
  const std::string fifo = (dir_ / "pipe").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Without O_NONBLOCK the open would wait for a writer for ever (the test's time limit would end it).
  EXPECT_EQ(Refusal(fifo), fifo + ": is a FIFO (a named pipe), not a study file");
  EXPECT_EQ(Refusal("/dev/zero"), "/dev/zero: is a device, not a study file");
  EXPECT_EQ(Refusal(dir_.string()), dir_.string() + ": is a folder, not a study file");
  EXPECT_EQ(Refusal((dir_ / "none").string()),
            (dir_ / "none").string() + ": cannot be opened for reading (No such file or directory)");
}

TEST_F(InputFileTest, RefusesAFileLargerThanItsBound) {
  const std::string path = Write("big.csv", std::string(1001, 'x'));
  EXPECT_EQ(Refusal(path, 1000), path + ": is 1001 bytes, larger than the 1000 bytes a study file may have");
  EXPECT_EQ(ReadInputFile(path, "study file", 1001).size(), 1001u);
}

TEST_F(InputFileTest, LinesEndWithLfCrlfOrALoneCr) {
  const std::string path = Write("lines.csv", "a,b\r\n1,2\r3,4\n\n5,6");
  InputFile in(path, "data file");
  std::vector<std::string> lines;
  std::vector<long> numbers;
  for (std::string line; in.ReadLine(line);) {
    lines.push_back(line);
    numbers.push_back(in.line_number());
  }
  EXPECT_EQ(lines, (std::vector<std::string>{"a,b", "1,2", "3,4", "", "5,6"}));
  EXPECT_EQ(numbers, (std::vector<long>{1, 2, 3, 4, 5}));
}

TEST_F(InputFileTest, ALineWithoutEndIsRefusedAtItsBound) {
  const std::string path = Write("long.csv", "t,phi\n" + std::string(kMaxLineBytes + 1, '1'));
  InputFile in(path, "data file");
  std::string line;
  ASSERT_TRUE(in.ReadLine(line));
  try {
    in.ReadLine(line);
    FAIL() << "a line of " << kMaxLineBytes + 1 << " bytes was read";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":2: line longer than 1048576 bytes (not a data file?)");
  }
}

}  // namespace
}  // namespace tra
