// The Monte Carlo report as a reader sees it: report.html loaded in headless
// Chromium, every embedded figure decoded by the browser, and a screenshot.
//
// A probe script is appended to a copy of the page (the page itself holds no
// script); after the load event it writes, for every <img>, whether the
// browser decoded it and at what natural size. The sizes are compared with
// the PNG headers of the figure files the command wrote beside the report, so
// a figure that is embedded wrongly (bad base64, a truncated file, the wrong
// file) fails here even when the HTML looks right. A copy with one figure
// damaged on purpose shows that the probe reports a broken image.
//
// The page is laid out in a window 1280 px wide, a common laptop screen; the
// probe also writes the document's scroll width and each table's right edge,
// so that a page that scrolls sideways, or a table wider than the text column,
// fails here.
//
// Chromium comes from the packages of packages-test.txt, which the README's
// test command installs; set TRA_CHROMIUM to use another browser binary.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/process.hpp"
#include "support/scratch_dir.hpp"

namespace fs = std::filesystem;

namespace tra::testing {
namespace {

constexpr double kBrowserLimitS = 120.0;
constexpr int kWindowWidth = 1280;  // px: the probe's window

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The browser: TRA_CHROMIUM, else the first of the usual names on PATH.
std::string FindChromium() {
  if (const char* env = std::getenv("TRA_CHROMIUM"); env && *env) return env;
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin");
  std::vector<std::string> folders;
  for (std::string d; std::getline(dirs, d, ':');) folders.push_back(d.empty() ? "." : d);
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    for (const auto& d : folders) {
      const fs::path candidate = fs::path(d) / name;
      if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
  }
  return "";
}

// Width and height from a PNG's IHDR chunk; {0, 0} if the file is not a PNG.
std::pair<uint32_t, uint32_t> PngSize(const std::string& bytes) {
  static const std::string kSignature = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 24 || bytes.compare(0, 8, kSignature) != 0 || bytes.compare(12, 4, "IHDR") != 0) return {0, 0};
  auto be32 = [&](size_t at) {
    uint32_t v = 0;
    for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

class BrowserTest : public ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    chromium_ = FindChromium();
    ASSERT_FALSE(chromium_.empty())
        << "Chromium not found (looked for TRA_CHROMIUM, then chromium, chromium-browser, google-chrome on PATH): "
           "install the packages of packages-test.txt, as the README's test command does";
  }

  // Runs the browser headless on `page` with the extra arguments; its stdout.
  // The browser (and the processes it starts, one process group) is killed
  // if it has not finished within kBrowserLimitS.
  std::string Browse(const fs::path& page, const std::vector<std::string>& extra) {
    const std::string tag = std::to_string(runs_++);
    std::vector<std::string> argv = {chromium_,
                                     "--headless",
                                     "--no-sandbox",
                                     "--disable-gpu",
                                     "--disable-dev-shm-usage",
                                     "--no-first-run",
                                     "--no-default-browser-check",
                                     "--disable-extensions",
                                     "--hide-scrollbars",
                                     "--user-data-dir=" + (dir_ / ("profile" + tag)).string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    argv.push_back("file://" + fs::absolute(page).string());
    const fs::path out = dir_ / ("browser" + tag + ".out"), err = dir_ / ("browser" + tag + ".err");

    const pid_t pid = Spawn(argv, {}, out, err, /*own_group=*/true);
    if (pid < 0) {
      ADD_FAILURE() << "cannot start " << chromium_;
      return "";
    }
    const int code = WaitWithin(pid, kBrowserLimitS);
    kill(-pid, SIGKILL);  // any helper process the browser left behind
    if (code == kTimedOut) {
      ADD_FAILURE() << chromium_ << " did not finish within " << kBrowserLimitS << " s on " << page;
      return "";
    }
    EXPECT_EQ(code, 0) << chromium_ << " failed on " << page << ":\n" << ReadFile(err).substr(0, 4000);
    return ReadFile(out);
  }

  struct Probe {
    bool found = false;
    int images = -1;
    std::vector<std::string> broken;                       // alt texts of images not decoded
    std::vector<std::pair<uint32_t, uint32_t>> sizes;      // natural sizes of the decoded ones
    int page_height = 0;
    int scroll_width = 0;      // document.documentElement.scrollWidth
    int text_right = 0;        // the right edge of the body's content box
    std::vector<int> tables;   // the right edge of each <table>
  };

  // A copy of `html` with the probe script, loaded in the browser; what the
  // probe wrote into the page.
  Probe ProbePage(const std::string& html, const std::string& name) {
    static const std::string kScript =
        "<script>\n"
        "window.addEventListener('load', function () {\n"
        "  var body = document.body, style = getComputedStyle(body);\n"
        "  var lines = ['images ' + document.images.length, 'height ' + body.scrollHeight,\n"
        "               'scroll ' + document.documentElement.scrollWidth,\n"
        "               'text ' + Math.round(body.getBoundingClientRect().right - parseFloat(style.paddingRight))];\n"
        "  var tables = document.getElementsByTagName('table');\n"
        "  for (var t = 0; t < tables.length; ++t) lines.push('table ' + Math.round(tables[t].getBoundingClientRect().right));\n"
        "  for (var i = 0; i < document.images.length; ++i) {\n"
        "    var im = document.images[i];\n"
        "    if (im.complete && im.naturalWidth > 0) lines.push('size ' + im.naturalWidth + ' ' + im.naturalHeight);\n"
        "    else lines.push('broken ' + im.alt);\n"
        "  }\n"
        "  var p = document.createElement('pre'); p.id = 'tra-probe';\n"
        "  p.textContent = lines.join('\\n');\n"
        "  document.body.appendChild(p);\n"
        "});\n"
        "</script>\n";
    Probe probe;
    const size_t body_end = html.rfind("</body>");
    if (body_end == std::string::npos) {
      ADD_FAILURE() << name << ": no </body>";
      return probe;
    }
    const fs::path page = dir_ / (name + ".probe.html");
    {
      std::ofstream out(page, std::ios::binary);
      out << html.substr(0, body_end) << kScript << html.substr(body_end);
    }
    const std::string dom = Browse(page, {"--allow-file-access-from-files", "--virtual-time-budget=20000",
                                          "--window-size=" + std::to_string(kWindowWidth) + ",1000", "--dump-dom"});
    static const std::regex kProbe("<pre id=\"tra-probe\">([^<]*)</pre>");
    std::smatch m;
    if (!std::regex_search(dom, m, kProbe)) return probe;
    probe.found = true;
    std::istringstream lines(m[1].str());
    for (std::string line; std::getline(lines, line);) {
      std::istringstream words(line);
      std::string key;
      words >> key;
      if (key == "images") {
        words >> probe.images;
      } else if (key == "height") {
        words >> probe.page_height;
      } else if (key == "scroll") {
        words >> probe.scroll_width;
      } else if (key == "text") {
        words >> probe.text_right;
      } else if (key == "table") {
        int right = 0;
        words >> right;
        probe.tables.push_back(right);
      } else if (key == "size") {
        uint32_t w = 0, h = 0;
        words >> w >> h;
        probe.sizes.emplace_back(w, h);
      } else if (key == "broken") {
        std::string alt;
        std::getline(words, alt);
        probe.broken.push_back(alt);
      }
    }
    return probe;
  }

  static size_t CountImgTags(const std::string& html) {
    size_t n = 0;
    for (size_t at = html.find("<img "); at != std::string::npos; at = html.find("<img ", at + 1)) ++n;
    return n;
  }

  // The page does not scroll sideways in a window kWindowWidth px wide, and no
  // table reaches past the text column. `where` names the page in a failure.
  static void ExpectFitsTheWindow(const Probe& probe, const std::string& where) {
    ASSERT_TRUE(probe.found) << where << " did not load";
    ASSERT_GT(probe.text_right, 0) << where;
    EXPECT_LE(probe.text_right, kWindowWidth) << where << ": the text column is wider than the window";
    EXPECT_LE(probe.scroll_width, kWindowWidth) << where << " scrolls sideways in a window " << kWindowWidth << " px wide";
    for (size_t t = 0; t < probe.tables.size(); ++t)
      EXPECT_LE(probe.tables[t], probe.text_right)
          << where << ": table " << t + 1 << " of " << probe.tables.size() << " ends at " << probe.tables[t]
          << " px, past the text column's right edge at " << probe.text_right << " px";
  }

  // A small study with its report: loss of control, exceedance, envelope,
  // Sobol-free, both controllers; the report's every figure kind.
  fs::path MakeStudyReport() {
    const fs::path out = dir_ / "study";
    const CliOutcome o = Tra({"montecarlo", "--mc.runs=32", "--mc.threads=2", "--out", out.string()});
    EXPECT_EQ(o.code, 0) << o.err;
    return out;
  }

  std::string chromium_;
  int runs_ = 0;
};

TEST_F(BrowserTest, EveryFigureOfAFreshStudyReportIsDecodedAtTheSizeOfItsFile) {
  const fs::path study = MakeStudyReport();
  const std::string html = ReadFile(study / "report.html");
  ASSERT_FALSE(html.empty());

  std::vector<std::pair<uint32_t, uint32_t>> file_sizes;
  for (const auto& entry : fs::directory_iterator(study / "figures")) {
    if (entry.path().extension() != ".png") continue;
    const auto size = PngSize(ReadFile(entry.path()));
    ASSERT_GT(size.first, 0u) << entry.path() << " is not a PNG";
    file_sizes.push_back(size);
  }
  ASSERT_GE(file_sizes.size(), 8u) << "the study's report has fewer figures than expected";

  const Probe probe = ProbePage(html, "fresh");
  ASSERT_TRUE(probe.found) << "the probe did not run: the page did not load";
  EXPECT_EQ(probe.images, static_cast<int>(CountImgTags(html)));
  EXPECT_EQ(static_cast<size_t>(probe.images), file_sizes.size()) << "one <img> per figure file";
  EXPECT_TRUE(probe.broken.empty()) << "not decoded: " << ::testing::PrintToString(probe.broken);
  auto decoded = probe.sizes;
  std::sort(decoded.begin(), decoded.end());
  std::sort(file_sizes.begin(), file_sizes.end());
  EXPECT_EQ(decoded, file_sizes) << "the decoded figures are not the figure files";
  EXPECT_GT(probe.page_height, 2000) << "the page lays out shorter than its figures";
}

TEST_F(BrowserTest, AFreshStudyReportFitsA1280PxWindow) {
  const fs::path study = MakeStudyReport();
  const Probe probe = ProbePage(ReadFile(study / "report.html"), "fresh-width");
  EXPECT_GE(probe.tables.size(), 8u);
  ExpectFitsTheWindow(probe, "a fresh study's report.html");
}

// The robustness study of reports/robustness (its committed runs, its Sobol
// study and its worst case, the widest tables a report has) reported again
// by this build: the page fits the window.
TEST_F(BrowserTest, TheRobustnessReportWithItsSobolAndWorstCaseTablesFitsA1280PxWindow) {
  const fs::path committed = fs::path(TRA_SOURCE_DIR) / "reports/robustness", study = dir_ / "robustness";
  fs::copy(committed, study, fs::copy_options::recursive);
  const CliOutcome o = Tra({"montecarlo", "--report", study.string()});
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string html = ReadFile(study / "report.html");
  ASSERT_NE(html.find("Sobol indices of"), std::string::npos) << "the report has no Sobol tables";
  ASSERT_NE(html.find("<h2>Worst case</h2>"), std::string::npos) << "the report has no worst case";
  const Probe probe = ProbePage(html, "robustness-width");
  EXPECT_GE(probe.tables.size(), 12u);
  ExpectFitsTheWindow(probe, "reports/robustness reported again");
}

TEST_F(BrowserTest, ADamagedFigureIsReportedBroken) {
  const fs::path study = MakeStudyReport();
  std::string html = ReadFile(study / "report.html");
  const std::string marker = "src=\"data:image/png;base64,";
  const size_t first = html.find(marker);
  ASSERT_NE(first, std::string::npos);
  const size_t data = first + marker.size();
  const size_t end = html.find('"', data);
  ASSERT_NE(end, std::string::npos);
  // Keep the PNG signature and header, cut the rest: a truncated image.
  html.replace(data + 64, end - data - 64, "");
  const size_t alt_at = html.rfind("alt=\"", first);
  ASSERT_NE(alt_at, std::string::npos);
  const std::string alt = html.substr(alt_at + 5, html.find('"', alt_at + 5) - alt_at - 5);

  const Probe probe = ProbePage(html, "damaged");
  ASSERT_TRUE(probe.found);
  ASSERT_EQ(probe.broken.size(), 1u) << "the truncated figure was decoded";
  EXPECT_NE(probe.broken[0].find(alt), std::string::npos) << probe.broken[0] << " is not " << alt;
  EXPECT_EQ(probe.sizes.size() + 1, static_cast<size_t>(probe.images));
}

TEST_F(BrowserTest, AScreenshotOfTheReportIsAPictureOfThePage) {
  const fs::path study = MakeStudyReport();
  const fs::path shot = dir_ / "report.png", blank_shot = dir_ / "blank.png";
  Browse(study / "report.html", {"--window-size=1280,2400", "--screenshot=" + shot.string()});
  const std::string bytes = ReadFile(shot);
  const auto size = PngSize(bytes);
  EXPECT_EQ(size, std::make_pair(1280u, 2400u)) << "no screenshot of the window's size";

  // The same window on an empty page: the report's picture holds far more.
  const fs::path blank = dir_ / "blank.html";
  std::ofstream(blank) << "<!DOCTYPE html><html><body></body></html>\n";
  Browse(blank, {"--window-size=1280,2400", "--screenshot=" + blank_shot.string()});
  const std::string blank_bytes = ReadFile(blank_shot);
  ASSERT_EQ(PngSize(blank_bytes), std::make_pair(1280u, 2400u));
  EXPECT_GT(bytes.size(), 5 * blank_bytes.size()) << "the screenshot looks like an empty page";
}

TEST_F(BrowserTest, EveryCommittedReportLoadsWithEveryFigure) {
  const fs::path reports = fs::path(TRA_SOURCE_DIR) / "reports";
  int pages = 0;
  for (const auto& entry : fs::recursive_directory_iterator(reports)) {
    if (entry.path().filename() != "report.html") continue;
    ++pages;
    const std::string html = ReadFile(entry.path());
    const Probe probe = ProbePage(html, "committed" + std::to_string(pages));
    const std::string where = fs::relative(entry.path(), fs::path(TRA_SOURCE_DIR)).string();
    ASSERT_TRUE(probe.found) << where << " did not load";
    EXPECT_EQ(probe.images, static_cast<int>(CountImgTags(html))) << where;
    EXPECT_GT(probe.images, 0) << where;
    EXPECT_TRUE(probe.broken.empty()) << where << ": not decoded: " << ::testing::PrintToString(probe.broken);
  }
  EXPECT_GE(pages, 1) << "no report.html under reports/";
}

}  // namespace
}  // namespace tra::testing
