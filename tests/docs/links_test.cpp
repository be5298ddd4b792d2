// The documentation's references resolve in the repository:
// - every relative Markdown link and every backquoted repository path in
//   README.md, docs/*.md and reports/**/*.md names a file or folder that
//   exists (a path's first component is one of the repository's top-level
//   folders; a stem such as `src/sim/dopri5` names its .hpp/.cpp pair);
// - the model is cited by its path in the repository, docs/model.md, and
//   under no other name, in src/, tests/, studies/, docs/, reports/ and
//   README.md;
// - a citation "docs/model.md section N" names a section that the page has.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kRoot = fs::path(TRA_SOURCE_DIR);

// The folders a repository path starts with (the build folder is not one).
const std::set<std::string> kTopFolders = {"src", "tests", "studies", "docs", "reports", "cmake", ".ci"};

std::string Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string Relative(const fs::path& path) { return fs::relative(path, kRoot).generic_string(); }

// 1-based line of byte offset `at` of `text`.
long LineOf(const std::string& text, size_t at) {
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// README.md, docs/*.md and reports/**/*.md.
std::vector<fs::path> MarkdownFiles() {
  std::vector<fs::path> files = {kRoot / "README.md"};
  for (const auto& e : fs::directory_iterator(kRoot / "docs"))
    if (e.is_regular_file() && e.path().extension() == ".md") files.push_back(e.path());
  for (const auto& e : fs::recursive_directory_iterator(kRoot / "reports"))
    if (e.is_regular_file() && e.path().extension() == ".md") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// The text with the lines of fenced code blocks blanked (kept as empty lines,
// so that offsets still give the right line): shell commands there are
// neither links nor code spans.
std::string WithoutFences(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  std::string line;
  bool fenced = false;
  while (std::getline(in, line)) {
    const size_t first = line.find_first_not_of(" \t");
    const bool fence = first != std::string::npos && line.compare(first, 3, "```") == 0;
    if (fence) fenced = !fenced;
    out += (fence || fenced) ? "" : line;
    out += '\n';
  }
  return out;
}

// True if `target` of a Markdown link leaves the repository (a URL, mail) or
// stays on the page (an anchor).
bool External(const std::string& target) {
  static const std::regex kScheme("^[A-Za-z][A-Za-z0-9+.-]*:");
  return target.empty() || target[0] == '#' || std::regex_search(target, kScheme);
}

// True if `span`, the text of a code span, is a path in the repository:
// one word with a slash whose first component is a top-level folder, and no
// placeholder or pattern characters (`tests/<dir>/<name>_test.cpp`, `reports/**/*.md`).
bool RepositoryPath(const std::string& span) {
  if (span.find_first_of(" \t*?<>{}[]$|=") != std::string::npos) return false;
  const size_t slash = span.find('/');
  return slash != std::string::npos && kTopFolders.count(span.substr(0, slash)) > 0;
}

// True if `path` names a file or folder, or is the stem of a source file.
bool Exists(const fs::path& path) {
  if (fs::exists(path)) return true;
  return fs::exists(fs::path(path.string() + ".hpp")) || fs::exists(fs::path(path.string() + ".cpp"));
}

// Every link and path of one Markdown file that names nothing, as "FILE:LINE: ...".
std::vector<std::string> BrokenReferences(const fs::path& file) {
  const std::string text = WithoutFences(Read(file));
  std::vector<std::string> broken;
  const std::string where = Relative(file) + ":";
  // [text](target) and ![alt](target), with an optional "title".
  static const std::regex kLink(R"(\]\(\s*<?([^)\s>]*)>?(?:\s+"[^"]*")?\s*\))");
  for (std::sregex_iterator it(text.begin(), text.end(), kLink), end; it != end; ++it) {
    std::string target = (*it)[1].str();
    if (External(target)) continue;
    target = target.substr(0, target.find_first_of("#?"));
    const fs::path resolved = target[0] == '/' ? kRoot / target.substr(1) : file.parent_path() / target;
    if (!fs::exists(resolved))
      broken.push_back(where + std::to_string(LineOf(text, static_cast<size_t>(it->position(1)))) + ": link '" +
                       (*it)[1].str() + "' names nothing (" + resolved.lexically_normal().generic_string() + ")");
  }
  static const std::regex kCode("`([^`\n]+)`");
  for (std::sregex_iterator it(text.begin(), text.end(), kCode), end; it != end; ++it) {
    std::string span = (*it)[1].str();
    if (!RepositoryPath(span)) continue;
    while (span.size() > 1 && span.back() == '/') span.pop_back();
    if (!Exists(kRoot / span))
      broken.push_back(where + std::to_string(LineOf(text, static_cast<size_t>(it->position(1)))) + ": path `" +
                       (*it)[1].str() + "` names no file or folder of the repository");
  }
  return broken;
}

std::string Lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

TEST(DocsLinks, TheCheckFindsABrokenLinkAndABrokenPath) {
  // The checker itself, on a page with one good and one bad reference of each kind.
  const fs::path dir = fs::temp_directory_path() / ("tra_links_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path page = dir / "page.md";
  std::ofstream(page) << "[ok](page.md) [bad](missing.md) [web](https://example.org/x.md) [here](#top)\n"
                         "`docs/model.md` `src/sim/dopri5` `src/no_such_file.cpp` `out/DIR/x.csv`\n"
                         "```\n[fenced](nothing.md) `src/fenced_nothing.cpp`\n```\n";
  const std::vector<std::string> broken = BrokenReferences(page);
  fs::remove_all(dir);
  ASSERT_EQ(broken.size(), 2u) << Lines(broken);
  EXPECT_NE(broken[0].find("'missing.md'"), std::string::npos) << broken[0];
  EXPECT_NE(broken[1].find("`src/no_such_file.cpp`"), std::string::npos) << broken[1];
}

TEST(DocsLinks, EveryLinkAndPathOfTheDocumentationNamesAFileOfTheRepository) {
  std::vector<std::string> broken;
  const std::vector<fs::path> files = MarkdownFiles();
  ASSERT_GT(files.size(), 3u);
  for (const fs::path& file : files) {
    const std::vector<std::string> b = BrokenReferences(file);
    broken.insert(broken.end(), b.begin(), b.end());
  }
  EXPECT_TRUE(broken.empty()) << Lines(broken);
}

// Every file of the folders (and files) that cite the model document.
std::vector<fs::path> CitingFiles() {
  std::vector<fs::path> files = {kRoot / "README.md"};
  for (const char* folder : {"src", "tests", "studies", "docs", "reports"})
    for (const auto& e : fs::recursive_directory_iterator(kRoot / folder))
      if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TEST(DocsLinks, TheModelIsCitedAsDocsModelMdOnly) {
  const std::string kPath = "docs/model.md";
  // The file name in any letter case, written in two parts so that this
  // source does not match itself.
  const std::string name = std::string("model") + ".md";
  ASSERT_TRUE(fs::exists(kRoot / kPath));
  std::vector<std::string> wrong;
  for (const fs::path& file : CitingFiles()) {
    const std::string text = Read(file);
    const std::string lower = Lower(text);
    for (size_t at = lower.find(name); at != std::string::npos; at = lower.find(name, at + 1)) {
      const size_t start = at >= 5 ? at - 5 : 0;
      if (text.compare(start, at + name.size() - start, kPath) == 0) continue;
      // The whole word cited ("docs/model.md", "`docs/model.md`") and its line.
      size_t word = at;
      while (word > 0 && !std::isspace(static_cast<unsigned char>(text[word - 1]))) --word;
      const size_t line_start = text.rfind('\n', at) == std::string::npos ? 0 : text.rfind('\n', at) + 1;
      const size_t line_end = std::min(text.find('\n', at), line_start + 160);
      wrong.push_back(Relative(file) + ":" + std::to_string(LineOf(text, at)) + ": '" +
                      text.substr(word, at + name.size() - word) + "' instead of " + kPath + ": " +
                      text.substr(line_start, line_end - line_start));
    }
  }
  EXPECT_TRUE(wrong.empty()) << wrong.size() << " citations:\n" << Lines(wrong);
}

TEST(DocsLinks, EverySectionCitedOfTheModelExists) {
  const std::string page = Read(kRoot / "docs/model.md");
  std::set<std::string> sections;
  static const std::regex kHeading("(^|\n)## ([0-9]+)\\. ");
  for (std::sregex_iterator it(page.begin(), page.end(), kHeading), end; it != end; ++it)
    sections.insert((*it)[2].str());
  // Sections 1-8 are the numbering that citations rely on.
  for (int n = 1; n <= 8; ++n) EXPECT_EQ(sections.count(std::to_string(n)), 1u) << "section " << n;
  static const std::regex kCitation(R"(docs/model\.md(?:'s)? (?:sections? )?([0-9]+))");
  std::vector<std::string> missing;
  long citations = 0;
  for (const fs::path& file : CitingFiles()) {
    const std::string text = Read(file);
    for (std::sregex_iterator it(text.begin(), text.end(), kCitation), end; it != end; ++it) {
      ++citations;
      if (!sections.count((*it)[1].str()))
        missing.push_back(Relative(file) + ":" + std::to_string(LineOf(text, static_cast<size_t>(it->position(0)))) +
                          ": '" + (*it)[0].str() + "' cites a section docs/model.md does not have");
    }
  }
  EXPECT_TRUE(missing.empty()) << Lines(missing);
  EXPECT_GT(citations, 0) << "no file cites a section of docs/model.md";
}

}  // namespace
