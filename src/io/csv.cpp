#include "io/csv.hpp"

#include <filesystem>
#include <stdexcept>

#include "base/errors.hpp"

namespace tra {

std::string QuotedCsvField(const std::string& text) {
  std::string s = "\"";
  for (char c : text) {
    if (c == '"') {
      s += "\"\"";
    } else if (c == '\n' || c == '\r') {
      s += ' ';
    } else {
      s += c;
    }
  }
  return s + "\"";
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  size_t i = 0;
  while (true) {
    field.clear();
    if (i < line.size() && line[i] == '"') {
      ++i;
      while (true) {
        if (i >= line.size()) throw std::runtime_error("unterminated quoted field");
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += line[i++];
      }
      if (i < line.size() && line[i] != ',') throw std::runtime_error("text after a quoted field");
    } else {
      const size_t comma = line.find(',', i);
      field = line.substr(i, comma == std::string::npos ? std::string::npos : comma - i);
      i = comma == std::string::npos ? line.size() : comma;
    }
    fields.push_back(field);
    if (i >= line.size()) break;
    ++i;  // the comma
    if (i == line.size()) {
      fields.emplace_back();
      break;
    }
  }
  return fields;
}

CsvReader::CsvReader(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec)) throw UsageError(path_ + ": is a folder, not a CSV file");
  in_.open(path_, std::ios::binary);
  if (!in_) throw UsageError(path_ + ": cannot be opened for reading");
}

bool CsvReader::Next(CsvRecord& record) {
  std::string text;
  while (std::getline(in_, text)) {
    ++line_;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos) continue;
    record.line = line_;
    try {
      record.fields = SplitCsvLine(text);
    } catch (const std::runtime_error& e) {
      throw UsageError(Where(line_) + ": " + e.what());
    }
    return true;
  }
  if (in_.bad()) throw std::runtime_error(path_ + ": read error");
  return false;
}

}  // namespace tra
