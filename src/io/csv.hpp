// The one CSV reader: a line split into fields (a field may be
// double-quoted, with quotes doubled inside; QuotedCsvField writes one), and
// a file read record by record with the number of each line, so that a
// message can name the file, the line and the rule.
#pragma once

#include <fstream>
#include <string>
#include <vector>

namespace tra {

/// Splits one CSV line into its fields. A field that starts with '"' runs to
/// the next lone '"' ("" inside stands for one quote) and must be followed by
/// a comma or the end of the line. A trailing comma gives a last empty field.
/// The line is taken as it is: no blank or carriage return is removed.
/// @throws std::runtime_error "unterminated quoted field" or "text after a quoted field".
std::vector<std::string> SplitCsvLine(const std::string& line);

/// `text` as one double-quoted field that SplitCsvLine reads back: quotes
/// doubled, each line break (LF, CR) written as a blank, so that the record
/// stays one line.
std::string QuotedCsvField(const std::string& text);

/// One line of a CSV file: its number (1-based) and its fields.
struct CsvRecord {
  long line = 0;
  std::vector<std::string> fields;
};

/// Reads a CSV file one record at a time. Lines may end with LF or CRLF;
/// blank lines (nothing but blanks and tabs) are skipped.
class CsvReader {
 public:
  /// @throws UsageError "PATH: cannot be opened for reading" (also for a folder).
  explicit CsvReader(std::string path);

  /// The next record into `record`; false at the end of the file.
  /// @throws UsageError "PATH:LINE: unterminated quoted field" (or the other
  ///         rule of SplitCsvLine), std::runtime_error "PATH: read error".
  bool Next(CsvRecord& record);

  const std::string& path() const { return path_; }
  /// "PATH:LINE".
  std::string Where(long line) const { return path_ + ":" + std::to_string(line); }

 private:
  std::string path_;
  std::ifstream in_;
  long line_ = 0;
};

}  // namespace tra
