// The layers of src/: every file's `#include "FOLDER/..."` lines read from
// the source tree, and the folders' include graph checked against the one
// order written down below (kLayers): no cycle between folders, no folder
// including a folder of its own or a higher layer, Boost.Program_options
// only under src/cli/, and no library but tra_cli linking tra_paper (the
// paper's reproduction) or Boost::program_options in src/CMakeLists.txt.
// The checks run first on small made-up trees, where each must find the
// fault put in on purpose.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace tra {
namespace {

namespace fs = std::filesystem;

// The folders of src/, lowest layer first. A folder includes its own headers
// and those of lower layers only; the folders of one layer do not include
// each other.
const std::vector<std::vector<std::string>> kLayers = {
    {"base"},                   // text, numbers, files, errors, the thread pool
    {"requirements"},           // signal temporal logic, subset simulation (on base alone)
    {"config", "parallel"},     // option tables and settings; the processes of a study (MPI)
    {"model"},                  // parameters, plant
    {"control"},                // the control laws
    {"metrics"},                //
    {"sim"},                    // the simulator
    {"io"},                     // writers, study files read alone
    {"plot"},                   // gnuplot figures
    {"fit", "linear"},          // tra fit, tra linearize
    {"montecarlo"},             // tra montecarlo
    {"optimize", "worstcase"},  // tra optimize and pareto, tra worstcase
    {"paper"},                  // tra reproduce: the paper's reproduction
    {"cli"},                    // the commands: argv, --help, exit codes
    {"python"},                 // the Python module over the commands' settings and library calls
};

struct Include {
  std::string file;    // "src/optimize/readme.cpp"
  int line = 0;
  std::string from;    // the folder of the file: "optimize"
  std::string target;  // the text between the quotes: "paper/format.hpp"
  std::string to;      // its first folder: "paper" ("" for a header without a folder)
};

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The quoted includes of one file's text.
std::vector<Include> IncludesOf(const std::string& file, const std::string& from, const std::string& text) {
  static const std::regex kQuoted(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<Include> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::smatch m;
    if (!std::regex_search(line, m, kQuoted)) continue;
    const std::string target = m[1];
    const size_t slash = target.find('/');
    out.push_back({file, n, from, target, slash == std::string::npos ? "" : target.substr(0, slash)});
  }
  return out;
}

// Every file under `src` (relative names "src/FOLDER/..."), by folder.
std::map<std::string, std::vector<fs::path>> FilesByFolder(const fs::path& src) {
  std::map<std::string, std::vector<fs::path>> out;
  for (const auto& entry : fs::recursive_directory_iterator(src)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), src);
    if (rel.begin() == rel.end() || std::next(rel.begin()) == rel.end()) continue;  // src/CMakeLists.txt
    out[rel.begin()->string()].push_back(entry.path());
  }
  return out;
}

// The layer of each folder of `layers`.
std::map<std::string, int> LayerOf(const std::vector<std::vector<std::string>>& layers) {
  std::map<std::string, int> out;
  for (size_t i = 0; i < layers.size(); ++i)
    for (const auto& folder : layers[i]) out[folder] = static_cast<int>(i);
  return out;
}

// One message per folder of no declared layer and per include that is not of
// the file's own folder or a lower layer.
std::vector<std::string> LayerViolations(const std::vector<std::vector<std::string>>& layers,
                                         const std::set<std::string>& folders, const std::vector<Include>& includes) {
  const std::map<std::string, int> layer = LayerOf(layers);
  std::vector<std::string> out;
  for (const auto& f : folders)
    if (!layer.count(f)) out.push_back("src/" + f + "/ is in no layer: declare it in kLayers");
  for (const Include& i : includes) {
    const std::string where = i.file + ":" + std::to_string(i.line) + " includes \"" + i.target + "\": ";
    if (i.to.empty()) {
      out.push_back(where + "a header of no folder");
    } else if (!layer.count(i.to)) {
      out.push_back(where + i.to + "/ is in no layer");
    } else if (i.to != i.from && layer.count(i.from) && layer.at(i.to) >= layer.at(i.from)) {
      out.push_back(where + i.from + " (layer " + std::to_string(layer.at(i.from)) + ") may include only lower " +
                    "layers, " + i.to + " is layer " + std::to_string(layer.at(i.to)));
    }
  }
  return out;
}

// A cycle of the graph as "a -> b -> a", or "" when it has none.
std::string CycleOf(const std::map<std::string, std::set<std::string>>& graph) {
  std::map<std::string, int> state;  // 0 unvisited, 1 on the path, 2 done
  std::vector<std::string> path;
  std::string cycle;
  std::function<bool(const std::string&)> visit = [&](const std::string& node) {
    state[node] = 1;
    path.push_back(node);
    const auto it = graph.find(node);
    if (it != graph.end()) {
      for (const auto& next : it->second) {
        if (state[next] == 1) {
          const auto start = std::find(path.begin(), path.end(), next);
          for (auto p = start; p != path.end(); ++p) cycle += *p + " -> ";
          cycle += next;
          return true;
        }
        if (state[next] == 0 && visit(next)) return true;
      }
    }
    path.pop_back();
    state[node] = 2;
    return false;
  };
  for (const auto& [node, edges] : graph)
    if (state[node] == 0 && visit(node)) return cycle;
  return "";
}

// The folder graph of the includes (a folder's includes of itself left out).
std::map<std::string, std::set<std::string>> FolderGraph(const std::vector<Include>& includes) {
  std::map<std::string, std::set<std::string>> graph;
  for (const Include& i : includes)
    if (!i.to.empty() && i.to != i.from) graph[i.from].insert(i.to);
  return graph;
}

// The files whose text includes Boost.Program_options, outside `allowed_folder`.
std::vector<std::string> ProgramOptionsOutside(const std::string& allowed_folder,
                                               const std::map<std::string, std::string>& text_by_file) {
  static const std::regex kInclude(R"(#\s*include\s*[<"]boost/program_options)");
  std::vector<std::string> out;
  for (const auto& [file, text] : text_by_file)
    if (file.rfind("src/" + allowed_folder + "/", 0) != 0 && std::regex_search(text, kInclude)) out.push_back(file);
  return out;
}

// The targets of `target_link_libraries(TARGET ...)` calls in CMake text that name `library`.
std::vector<std::string> TargetsLinking(const std::string& cmake, const std::string& library) {
  std::string code;  // without comments
  std::istringstream in(cmake);
  std::string line;
  while (std::getline(in, line)) code += line.substr(0, line.find('#')) + "\n";
  static const std::regex kCall(R"(target_link_libraries\s*\(\s*([A-Za-z0-9_:]+)([^)]*)\))");
  std::vector<std::string> out;
  for (std::sregex_iterator it(code.begin(), code.end(), kCall), end; it != end; ++it) {
    std::istringstream words((*it)[2].str());
    std::string word;
    while (words >> word)
      if (word == library) out.push_back((*it)[1].str());
  }
  return out;
}

// The quoted includes of every file under src/, and their texts by file.
struct SourceTree {
  std::set<std::string> folders;
  std::vector<Include> includes;
  std::map<std::string, std::string> text_by_file;
};

SourceTree ReadSourceTree(const fs::path& root) {
  SourceTree tree;
  for (const auto& [folder, files] : FilesByFolder(root / "src")) {
    tree.folders.insert(folder);
    for (const fs::path& path : files) {
      const std::string file = fs::relative(path, root).generic_string();
      const std::string text = ReadText(path);
      tree.text_by_file[file] = text;
      for (Include& i : IncludesOf(file, folder, text)) tree.includes.push_back(std::move(i));
    }
  }
  return tree;
}

std::string Lines(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += "\n  " + s;
  return out;
}

// The checks on made-up trees: each finds the fault put in.
TEST(Layers, TheChecksFindAnUpwardIncludeACycleAndABadLink) {
  const std::vector<std::vector<std::string>> layers = {{"low"}, {"mid", "side"}, {"top"}};
  std::vector<Include> ok = IncludesOf("src/top/a.cpp", "top", "#include \"top/a.hpp\"\n#include \"mid/b.hpp\"\n");
  const std::vector<Include> more = IncludesOf("src/mid/b.cpp", "mid", "// x\n  #  include \"low/c.hpp\"  // why\n");
  ok.insert(ok.end(), more.begin(), more.end());
  ASSERT_EQ(ok.size(), 3u);
  EXPECT_EQ(ok[2].line, 2);
  EXPECT_EQ(ok[2].to, "low");
  EXPECT_EQ(LayerViolations(layers, {"low", "mid", "top"}, ok), std::vector<std::string>{});
  EXPECT_EQ(CycleOf(FolderGraph(ok)), "");

  std::vector<Include> up = ok;
  const std::vector<Include> bad = IncludesOf("src/low/c.cpp", "low", "#include <vector>\n#include \"top/a.hpp\"\n");
  up.insert(up.end(), bad.begin(), bad.end());
  EXPECT_EQ(LayerViolations(layers, {"low", "mid", "top"}, up),
            std::vector<std::string>{"src/low/c.cpp:2 includes \"top/a.hpp\": low (layer 0) may include only lower "
                                     "layers, top is layer 2"});
  EXPECT_EQ(CycleOf(FolderGraph(up)), "low -> top -> mid -> low");

  const std::vector<Include> sideways = IncludesOf("src/side/d.cpp", "side", "#include \"mid/b.hpp\"\n");
  EXPECT_EQ(LayerViolations(layers, {"side"}, sideways).size(), 1u) << "one layer's folders include each other";
  EXPECT_EQ(LayerViolations(layers, {"new"}, {}),
            std::vector<std::string>{"src/new/ is in no layer: declare it in kLayers"});
  EXPECT_EQ(LayerViolations(layers, {"top"}, IncludesOf("src/top/e.cpp", "top", "#include \"e.hpp\"\n")).size(), 1u);

  EXPECT_EQ(ProgramOptionsOutside("cli", {{"src/cli/a.cpp", "#include <boost/program_options.hpp>\n"},
                                          {"src/fit/b.hpp", "#include <boost/program_options/variables_map.hpp>\n"},
                                          {"src/io/c.cpp", "// boost/program_options is not needed here\n"}}),
            std::vector<std::string>{"src/fit/b.hpp"});

  const std::string cmake =
      "target_link_libraries(tra_cli PUBLIC tra_paper)\n"
      "target_link_libraries(tra_montecarlo PUBLIC tra_core\n  tra_plot tra_paper)  # tra_paper: formats\n"
      "# target_link_libraries(tra_old PUBLIC tra_paper)\n"
      "target_link_libraries(tra_fit PUBLIC tra_paper_extra)\n";
  EXPECT_EQ(TargetsLinking(cmake, "tra_paper"), (std::vector<std::string>{"tra_cli", "tra_montecarlo"}));
}

TEST(Layers, EveryIncludeOfSrcIsOfItsFolderOrALowerLayer) {
  const SourceTree tree = ReadSourceTree(TRA_SOURCE_DIR);
  ASSERT_GT(tree.includes.size(), 100u) << "the includes of " << TRA_SOURCE_DIR << "/src were not read";
  EXPECT_TRUE(tree.folders.count("base") && tree.folders.count("cli"));
  const std::vector<std::string> violations = LayerViolations(kLayers, tree.folders, tree.includes);
  EXPECT_TRUE(violations.empty()) << Lines(violations);
}

TEST(Layers, TheFoldersIncludeEachOtherWithoutACycle) {
  const SourceTree tree = ReadSourceTree(TRA_SOURCE_DIR);
  const std::string cycle = CycleOf(FolderGraph(tree.includes));
  EXPECT_EQ(cycle, "") << "the folders of src/ include each other in a cycle";
}

TEST(Layers, ProgramOptionsOnlyInCli) {
  const SourceTree tree = ReadSourceTree(TRA_SOURCE_DIR);
  const std::vector<std::string> files = ProgramOptionsOutside("cli", tree.text_by_file);
  EXPECT_TRUE(files.empty()) << "Boost.Program_options is included outside src/cli/:" << Lines(files);
  const std::string cmake = ReadText(fs::path(TRA_SOURCE_DIR) / "src" / "CMakeLists.txt");
  EXPECT_EQ(TargetsLinking(cmake, "Boost::program_options"), std::vector<std::string>{"tra_cli"});
}

TEST(Layers, OnlyTheCommandsLinkThePaperLibrary) {
  const std::string cmake = ReadText(fs::path(TRA_SOURCE_DIR) / "src" / "CMakeLists.txt");
  EXPECT_EQ(TargetsLinking(cmake, "tra_paper"), std::vector<std::string>{"tra_cli"});
}

}  // namespace
}  // namespace tra
