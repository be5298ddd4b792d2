// The one reader of INI study files: `[section]` headers, `key = value`
// lines, `#` comments (a whole line, or the rest of a line). Every key keeps
// its line number for messages, and the comment lines just above it as its
// note (the reports quote why an uncertain input has its range).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace tra::config {

struct IniEntry {
  std::string key;    ///< "section.key" ("key" before any section)
  std::string value;  ///< trimmed
  int line = 0;
  std::vector<std::string> note;  ///< the comment lines just above, then a trailing comment, '#' stripped
};

struct IniFile {
  std::string path;
  std::vector<IniEntry> entries;  ///< in file order, each key once
  /// The comment block right below a section header, ended by a blank line:
  /// the section's note ("uncertain" -> lines).
  std::map<std::string, std::vector<std::string>> section_notes;

  const IniEntry* Find(const std::string& key) const;
  /// "PATH:LINE".
  std::string Where(int line) const { return path + ":" + std::to_string(line); }
};

/// Largest study file read [bytes]: far above any real study, it stops a
/// device or a wrong file from being read without end.
constexpr std::size_t kMaxIniBytes = 4 << 20;

/// Reads and parses `path`. Lines end with LF, CRLF or a lone CR.
/// @throws UsageError "PATH:LINE: RULE" (malformed header, a line that is not
///         `key = value`, a key given twice, a NUL byte), or "PATH: ..." when it
///         cannot be read, is a folder, or is larger than kMaxIniBytes.
IniFile ReadIni(const std::string& path);

/// Parses `text` as the contents of `path` (for messages).
IniFile ParseIni(const std::string& path, const std::string& text);

/// `text` for a message: as it is when short, else its first 60 characters and "...".
std::string Excerpt(const std::string& text);

}  // namespace tra::config
