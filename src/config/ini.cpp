#include "config/ini.hpp"

#include <cerrno>
#include <cstring>

#include "base/errors.hpp"
#include "base/input_file.hpp"
#include "base/text.hpp"

namespace tra::config {
namespace {

// The lines of `text`, each without its terminator (LF, CRLF or CR).
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      lines.push_back(line);
      line.clear();
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// Reads the state of one file line by line.
class Parser {
 public:
  explicit Parser(IniFile& file) : file_(file) {}

  void Line(int number, const std::string& raw) {
    number_ = number;
    if (raw.find('\0') != std::string::npos) Throw("holds a NUL byte (not a text file?)");
    const std::string text = Trim(raw);
    if (text.empty()) {
      if (after_header_ && !comments_.empty()) file_.section_notes[section_] = comments_;
      after_header_ = false;
      comments_.clear();
      return;
    }
    if (text.front() == '#') {
      comments_.push_back(Trim(text.substr(1)));
      return;
    }
    const size_t hash = text.find('#');
    const std::string body = Trim(hash == std::string::npos ? text : text.substr(0, hash));
    const std::string trailing = hash == std::string::npos ? "" : Trim(text.substr(hash + 1));
    if (body.front() == '[') {
      Header(body);
    } else {
      Entry(body, trailing);
    }
  }

 private:
  [[noreturn]] void Throw(const std::string& rule) const { throw UsageError(file_.Where(number_) + ": " + rule); }

  void Header(const std::string& body) {
    const std::string name = body.size() >= 2 ? body.substr(1, body.size() - 2) : "";
    if (body.back() != ']' || name.empty() || Trim(name) != name)
      Throw("malformed section header '" + Excerpt(body) + "'");
    section_ = name;
    comments_.clear();
    after_header_ = true;
  }

  void Entry(const std::string& body, const std::string& trailing) {
    after_header_ = false;
    const size_t eq = body.find('=');
    if (eq == std::string::npos) Throw("expected 'key = value' or '[section]', found '" + Excerpt(body) + "'");
    const std::string key = Trim(body.substr(0, eq));
    if (key.empty()) Throw("missing key before '='");
    IniEntry entry;
    entry.key = section_.empty() ? key : section_ + "." + key;
    entry.value = Trim(body.substr(eq + 1));
    entry.line = number_;
    entry.note = comments_;
    if (!trailing.empty()) entry.note.push_back(trailing);
    if (const IniEntry* first = file_.Find(entry.key))
      Throw(entry.key + " is given twice (first on line " + std::to_string(first->line) + ")");
    file_.entries.push_back(std::move(entry));
    comments_.clear();
  }

  IniFile& file_;
  int number_ = 0;
  std::string section_;
  std::vector<std::string> comments_;
  bool after_header_ = false;
};

}  // namespace

const IniEntry* IniFile::Find(const std::string& key) const {
  for (const auto& e : entries)
    if (e.key == key) return &e;
  return nullptr;
}

std::string Excerpt(const std::string& text) { return text.size() <= 80 ? text : text.substr(0, 60) + "..."; }

IniFile ParseIni(const std::string& path, const std::string& text) {
  IniFile file;
  file.path = path;
  Parser parser(file);
  int number = 0;
  for (const std::string& line : Lines(text)) parser.Line(++number, line);
  return file;
}

IniFile ReadIni(const std::string& path) { return ParseIni(path, ReadInputFile(path, "study file", kMaxIniBytes)); }

}  // namespace tra::config
