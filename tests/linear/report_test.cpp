// The analysis report of `tra linearize STUDY --report DIR`: the committed
// reports/analysis/README.md is the text the command writes, and it opens
// with what the analysis shows, before how it was computed and the tables;
// the answer's margins are the tables' own.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/scratch_dir.hpp"

namespace fs = std::filesystem;

namespace tra::testing {
namespace {

const fs::path kCommitted = fs::path(TRA_SOURCE_DIR) / "reports/analysis/README.md";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The "## " headings of a Markdown text, in order.
std::vector<std::string> Headings(const std::string& md) {
  std::vector<std::string> out;
  std::istringstream lines(md);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("## ", 0) == 0) out.push_back(line);
  return out;
}

// The cells of the first table row that starts with `prefix`.
std::vector<std::string> RowCells(const std::string& md, const std::string& prefix) {
  std::vector<std::string> cells;
  const size_t at = md.find(prefix);
  if (at == std::string::npos) return cells;
  std::istringstream row(md.substr(at, md.find('\n', at) - at));
  for (std::string cell; std::getline(row, cell, '|');) {
    const size_t b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return cells;
}

using AnalysisReport = ScratchDirTest;

TEST(AnalysisReportCommitted, OpensWithWhatItShowsThenHowThenTheTables) {
  const std::string md = ReadFile(kCommitted);
  ASSERT_FALSE(md.empty()) << kCommitted << " is missing";
  const std::vector<std::string> headings = Headings(md);
  ASSERT_GE(headings.size(), 4u);
  EXPECT_EQ(headings[0], "## What this shows");
  EXPECT_EQ(headings[1], "## How it was computed");
  EXPECT_EQ(headings[2], "## The paper's gains at the Case 1 operating points");
  // The answer's delay margins are those of the table: "21.6 (21.6)" in the
  // table, "21.6 samples (21.6 ms)" in the answer (1 sample = 1 ms).
  for (const char* controller : {"PID", "AISMC"}) {
    const std::vector<std::string> cells = RowCells(md, std::string("| ") + controller + " | 10 |");
    ASSERT_GE(cells.size(), 12u) << controller;
    const std::string margin = cells[10];  // "ms (samples)"
    const std::string ms = margin.substr(0, margin.find(' '));
    const std::string samples = margin.substr(margin.find('(') + 1, margin.find(')') - margin.find('(') - 1);
    const std::string said = std::string("- **") + controller + "** at the end of Case 1: the delay margin is " +
                             samples + " samples (" + ms + " ms)";
    const size_t at = md.find(said);
    EXPECT_NE(at, std::string::npos) << said;
    EXPECT_LT(at, md.find("## How it was computed")) << controller << "'s margin is not in the answer";
  }
}

TEST_F(AnalysisReport, TheCommittedReportIsTheOneTheCommandWrites) {
  const CliOutcome o = Tra({"linearize", std::string(TRA_SOURCE_DIR) + "/studies/case1.ini", "--report",
                            (dir_ / "analysis").string(), "--no-figures"});
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(ReadFile(dir_ / "analysis/README.md"), ReadFile(kCommitted))
      << "reports/analysis is not what build/src/tra linearize studies/case1.ini --report reports/analysis writes";
}

}  // namespace
}  // namespace tra::testing
