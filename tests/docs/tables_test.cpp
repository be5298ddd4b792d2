// Every Markdown table of README.md, docs/ and reports/ is well formed: its delimiter row has as many
// cells as its header, and so has every row of its body. A cell's text that holds a '|' must write it
// as '\|' (GitHub splits a cell at every other '|', inside code spans too), or the row falls apart.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kRoot = fs::path(TRA_SOURCE_DIR);

// The cells of a table row: split at every '|' not escaped by a backslash, without the outer pipes.
std::vector<std::string> Cells(std::string line) {
  while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
  std::vector<std::string> cells;
  std::string cell;
  for (size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size()) {
      cell += line.substr(i, 2);
      ++i;
    } else if (line[i] == '|') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  cells.push_back(cell);
  if (!line.empty() && line.front() == '|') cells.erase(cells.begin());
  if (!line.empty() && line.back() == '|' && (line.size() < 2 || line[line.size() - 2] != '\\')) cells.pop_back();
  return cells;
}

bool IsDelimiterRow(const std::string& line) {
  static const std::regex delimiter(R"(^\s*\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?\s*$)");
  return line.find('-') != std::string::npos && std::regex_match(line, delimiter);
}

// "FILE:LINE: what is wrong" for each malformed table of `text`.
std::vector<std::string> TableDefects(const std::string& name, const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::vector<std::string> defects;
  bool fenced = false;
  for (size_t i = 0; i + 1 < lines.size(); ++i) {
    if (lines[i].rfind("```", 0) == 0) fenced = !fenced;
    if (fenced || lines[i].find('|') == std::string::npos || !IsDelimiterRow(lines[i + 1])) continue;
    const size_t header = Cells(lines[i]).size(), delimiter = Cells(lines[i + 1]).size();
    if (header != delimiter)
      defects.push_back(name + ":" + std::to_string(i + 1) + ": " + std::to_string(header) + " header cells over " +
                        std::to_string(delimiter) + " delimiter cells");
    size_t j = i + 2;
    for (; j < lines.size() && lines[j].find('|') != std::string::npos && !lines[j].empty(); ++j) {
      const size_t cells = Cells(lines[j]).size();
      if (cells != header)
        defects.push_back(name + ":" + std::to_string(j + 1) + ": " + std::to_string(cells) + " cells in a table of " +
                          std::to_string(header) + " columns");
    }
    i = j - 1;
  }
  return defects;
}

std::vector<fs::path> MarkdownFiles() {
  std::vector<fs::path> files = {kRoot / "README.md"};
  for (const char* folder : {"docs", "reports"})
    for (const auto& e : fs::recursive_directory_iterator(kRoot / folder))
      if (e.is_regular_file() && e.path().extension() == ".md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(MarkdownTables, TheCheckFindsAShortDelimiterRowAndASplitCell) {
  EXPECT_TRUE(TableDefects("ok.md", "| a | b |\n|---|---:|\n| 1 | `x \\| y` |\n").empty());
  EXPECT_EQ(TableDefects("d.md", "text\n\n| a | b | c |\n|---|---|\n| 1 | 2 | 3 |\n"),
            (std::vector<std::string>{"d.md:3: 3 header cells over 2 delimiter cells"}));
  EXPECT_EQ(TableDefects("c.md", "| a | b |\n|---|---|\n| 1 | no linearisation: |u_cmd| = 32 |\n"),
            (std::vector<std::string>{"c.md:3: 4 cells in a table of 2 columns"}));
  EXPECT_TRUE(TableDefects("f.md", "```\n| a | b | c |\n|---|---|\n```\n").empty());
}

TEST(MarkdownTables, EveryTableOfTheDocumentationIsWellFormed) {
  std::vector<std::string> defects;
  for (const fs::path& file : MarkdownFiles()) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    for (const std::string& d : TableDefects(fs::relative(file, kRoot).generic_string(), text.str()))
      defects.push_back(d);
  }
  std::string all;
  for (const std::string& d : defects) all += d + "\n";
  EXPECT_TRUE(defects.empty()) << all;
}

}  // namespace
