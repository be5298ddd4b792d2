// The one CSV reader: fields of a line (quoted ones included) and a file
// read record by record with its line numbers, blank lines skipped, CRLF
// line ends, and the messages that name the file and the line.
#include "io/csv.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "base/errors.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;

using Fields = std::vector<std::string>;

TEST(SplitCsvLine, PlainQuotedAndEmptyFields) {
  EXPECT_EQ(SplitCsvLine("a,b,c"), (Fields{"a", "b", "c"}));
  EXPECT_EQ(SplitCsvLine(""), (Fields{""}));
  EXPECT_EQ(SplitCsvLine("a,,c,"), (Fields{"a", "", "c", ""}));
  EXPECT_EQ(SplitCsvLine("\"x, y\",2"), (Fields{"x, y", "2"}));
  EXPECT_EQ(SplitCsvLine("\"say \"\"hi\"\"\""), (Fields{"say \"hi\""}));
  EXPECT_EQ(SplitCsvLine(" a ,b\r"), (Fields{" a ", "b\r"})) << "the line is taken as it is";
}

TEST(QuotedCsvField, ReadsBackAsOneFieldOnOneLine) {
  EXPECT_EQ(QuotedCsvField(""), "\"\"");
  EXPECT_EQ(QuotedCsvField("say \"hi\", twice"), "\"say \"\"hi\"\", twice\"");
  EXPECT_EQ(QuotedCsvField("two\nlines\r\n"), "\"two lines  \"");
  for (const std::string text : {"", "a, b", "\"", "x \"\" y", ",\",\""})
    EXPECT_EQ(SplitCsvLine("1," + QuotedCsvField(text) + ",2"), (Fields{"1", text, "2"})) << text;
}

TEST(SplitCsvLine, BrokenQuotesThrow) {
  try {
    SplitCsvLine("1,\"open");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "unterminated quoted field");
  }
  try {
    SplitCsvLine("\"a\"b,c");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "text after a quoted field");
  }
}

class CsvFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() / ("tra-csv-test-" + std::to_string(::getpid()) + ".csv")).string();
  }
  void TearDown() override { fs::remove(path_); }
  void Write(const std::string& text) { std::ofstream(path_, std::ios::binary) << text; }
  std::string path_;
};

TEST_F(CsvFile, RecordsCarryTheirLineNumbers) {
  Write("t,phi\r\n0,1\r\n\r\n  \n0.5,\"2\"\n");
  CsvReader reader(path_);
  CsvRecord r;
  ASSERT_TRUE(reader.Next(r));
  EXPECT_EQ(r.line, 1);
  EXPECT_EQ(r.fields, (Fields{"t", "phi"})) << "CR of CRLF removed";
  ASSERT_TRUE(reader.Next(r));
  EXPECT_EQ(r.line, 2);
  ASSERT_TRUE(reader.Next(r));
  EXPECT_EQ(r.line, 5) << "blank lines 3 and 4 skipped";
  EXPECT_EQ(r.fields, (Fields{"0.5", "2"}));
  EXPECT_FALSE(reader.Next(r));
  EXPECT_EQ(reader.Where(5), path_ + ":5");
}

TEST_F(CsvFile, MessagesNameTheFileAndLine) {
  Write("t,phi\n0,\"1\n");
  CsvReader reader(path_);
  CsvRecord r;
  ASSERT_TRUE(reader.Next(r));
  try {
    reader.Next(r);
    FAIL() << "no throw";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), path_ + ":2: unterminated quoted field");
  }
  EXPECT_THROW(CsvReader(path_ + ".missing"), UsageError);
  try {
    CsvReader reader2(fs::temp_directory_path().string());
    FAIL() << "a folder was opened";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tra
