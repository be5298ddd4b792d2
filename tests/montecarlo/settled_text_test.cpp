// The report says over which runs a settling time is averaged: a run that
// never settles has none (docs/model.md section 6), and the counts the report
// gives are those of runs.csv.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/scratch_dir.hpp"

namespace tra {
namespace {

class SettledText : public testing::ScratchDirTest {};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

TEST_F(SettledText, TheReportCountsTheRunsThatSettled) {
  const std::string out = (dir_ / "mc").string();
  const auto o = testing::Tra({"montecarlo", std::string(TRA_SOURCE_DIR) + "/studies/robustness.ini", "--mc.runs=24",
                               "--mc.controllers=pid", "--mc.crosscheck=0", "--no-figures", "--no-progress", "--out", out});
  ASSERT_EQ(o.code, 0) << o.err;
  std::ifstream csv(out + "/runs.csv");
  std::string line;
  std::getline(csv, line);
  const auto header = Split(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  long completed = 0, settled = 0;
  while (std::getline(csv, line)) {
    const auto f = Split(line);
    if (f[col["status"]] != "ok") continue;
    ++completed;
    if (!f[col["settling_time"]].empty()) ++settled;
  }
  ASSERT_GT(completed, settled) << "the study must have runs that never settle";
  ASSERT_GT(settled, 0);
  std::ifstream md(out + "/report.md");
  const std::string report((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  const std::string expected = "`settling_time` is over the " + std::to_string(settled) + " of these " +
                               std::to_string(completed) + " runs that settled; the other " +
                               std::to_string(completed - settled) + " never entered the band";
  EXPECT_NE(report.find(expected), std::string::npos) << expected;
}

}  // namespace
}  // namespace tra
