#include "base/text.hpp"

#include <algorithm>
#include <sstream>

namespace tra {

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? separator : std::string()) + items[i];
  return out;
}

std::vector<std::string> SplitList(const std::string& text, char separator) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, separator)) {
    item = Trim(item);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string Commented(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out += "# " + line + "\n";
  return out;
}

namespace {

std::size_t Columns(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

// The byte offset of the last space at or before column `width` (after `from`), or npos.
std::size_t BreakAt(const std::string& line, std::size_t from, std::size_t width) {
  std::size_t columns = 0, best = std::string::npos;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if ((static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) continue;
    if (columns > width) break;
    if (line[i] == ' ' && i > from) best = i;
    ++columns;
  }
  return best;
}

// One line broken at spaces to `width` columns; continuations start with `lead`.
std::string WrapOne(std::string line, std::size_t width, const std::string& lead) {
  std::string out;
  const std::size_t indent = line.find_first_not_of(' ') == std::string::npos ? 0 : line.find_first_not_of(' ');
  while (Columns(line) > width) {
    std::size_t cut = BreakAt(line, indent, width);
    if (cut == std::string::npos) cut = line.find(' ', line.find_first_not_of(' ', indent));
    if (cut == std::string::npos) break;
    out += line.substr(0, cut) + "\n";
    const std::size_t next = line.find_first_not_of(' ', cut);
    line = lead + (next == std::string::npos ? std::string() : line.substr(next));
  }
  return out + line;
}

bool StartsItem(const std::string& line) {
  return line.rfind("- ", 0) == 0 || line.rfind("* ", 0) == 0 || line.rfind("usage: ", 0) == 0 ||
         line.rfind("       tra ", 0) == 0;
}

}  // namespace

std::string WrapLines(const std::string& text, std::size_t width) {
  std::vector<std::string> lines;
  for (std::size_t start = 0;;) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    const std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos || indent > 0 || StartsItem(line)) {
      // A table row, an indented line or a usage line: wrapped alone, under itself.
      const bool usage = line.rfind("usage: ", 0) == 0 || line.rfind("       tra ", 0) == 0;
      const std::size_t lead = usage ? 7 : (indent == std::string::npos ? 0 : indent);
      out += WrapOne(line, width, std::string(lead + (line.rfind("- ", 0) == 0 ? 2 : 0), ' '));
    } else {
      // Prose: the lines of a paragraph joined, then wrapped (its own line breaks were for another width).
      std::string paragraph = line;
      while (i + 1 < lines.size() && !lines[i + 1].empty() && lines[i + 1][0] != ' ' && !StartsItem(lines[i + 1]) &&
             paragraph.back() != ':')
        paragraph += " " + lines[++i];
      out += WrapOne(paragraph, width, "");
    }
    if (i + 1 < lines.size()) out += "\n";
  }
  return out;
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
  const std::size_t n = a.size(), m = b.size();
  // Three rows of the dynamic programme: i - 2, i - 1 and i.
  std::vector<std::size_t> before(m + 1), previous(m + 1), row(m + 1);
  for (std::size_t j = 0; j <= m; ++j) previous[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    row[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const bool same = lower(a[i - 1]) == lower(b[j - 1]);
      row[j] = std::min({previous[j] + 1, row[j - 1] + 1, previous[j - 1] + (same ? 0 : 1)});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
        row[j] = std::min(row[j], before[j - 2] + 1);
    }
    before.swap(previous);
    previous.swap(row);
  }
  return previous[m];
}

std::vector<std::string> Nearest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::size_t limit = word.size() <= 3 ? 1 : std::max<std::size_t>(2, word.size() / 3);
  std::size_t best = limit + 1;
  std::vector<std::string> out;
  for (const std::string& c : candidates) {
    const std::size_t d = EditDistance(word, c);
    if (d == 0) return {};
    if (d < best) {
      best = d;
      out.clear();
    }
    if (d == best && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

}  // namespace tra
