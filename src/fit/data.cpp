#include "fit/data.hpp"

#include <cmath>
#include <stdexcept>

#include "base/errors.hpp"
#include "base/input_file.hpp"
#include "base/number.hpp"
#include "base/text.hpp"
#include "io/csv.hpp"

namespace tra::fit {
namespace {

// A time within this of a grid instant is that instant [s]: decimal times
// such as 0.123 differ from 123 * 0.001 by far less.
constexpr double kOnGrid = 1e-9;

std::string ColumnNames() {
  std::vector<std::string> names;
  for (const auto& c : TrajectoryColumns()) names.push_back(c.name);
  return Join(names, ",");
}

// The largest magnitude a data value may have (SI units): far beyond any state of the model, and small
// enough that its square over any sigma fit.sigma.* allows stays finite.
constexpr double kLargestValue = 1e15;

// The data file's records through InputFile (a regular file of bounded size; LF, CRLF or CR line ends),
// blank lines skipped, a UTF-8 byte order mark before the header dropped.
class DataReader {
 public:
  explicit DataReader(const std::string& path) : file_(path, "fit data file") {}
  bool Next(CsvRecord& record) {
    std::string text;
    while (file_.ReadLine(text)) {
      if (first_ && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
      first_ = false;
      if (text.find_first_not_of(" \t") == std::string::npos) continue;
      record.line = file_.line_number();
      try {
        record.fields = SplitCsvLine(text);
      } catch (const std::runtime_error& e) {
        throw UsageError(Where(record.line) + ": " + e.what());
      }
      return true;
    }
    return false;
  }
  std::string Where(long line) const { return file_.path() + ":" + std::to_string(line); }

 private:
  InputFile file_;
  bool first_ = true;
};

// The header: the field index of t, and for every field the data column it
// fills (-1 for t).
std::vector<int> ParseHeader(const DataReader& reader, const CsvRecord& header, DataSet& data, size_t& t_field) {
  std::vector<int> target(header.fields.size(), -1);
  bool has_t = false;
  const std::string where = reader.Where(header.line) + ": ";
  for (size_t f = 0; f < header.fields.size(); ++f) {
    const std::string name = Trim(header.fields[f]);
    for (size_t g = 0; g < f; ++g)
      if (Trim(header.fields[g]) == name) throw UsageError(where + "column '" + name + "' is named twice");
    if (name == "t") {
      has_t = true;
      t_field = f;
      continue;
    }
    if (name == "mass_mode")
      throw UsageError(where + "column mass_mode is the mass's discrete mode, not a measurement: it cannot be fitted");
    const TrajectoryColumn* column = FindColumn(name);
    if (!column)
      throw UsageError(where + "unknown column '" + name + "' (the header names t and any of " + ColumnNames() + ")");
    target[f] = static_cast<int>(data.columns.size());
    data.columns.push_back({column, {}, 0});
  }
  if (!has_t) throw UsageError(where + "no column 't': the header must name the time t [s] and the data's columns");
  if (data.columns.empty())
    throw UsageError(where + "names no column to fit beside t (any of " + ColumnNames() + ")");
  return target;
}

void ParseRow(const DataReader& reader, const CsvRecord& record, size_t t_field, const std::vector<int>& target,
              const std::vector<std::string>& header, DataSet& data) {
  const std::string where = reader.Where(record.line) + ": ";
  if (record.fields.size() != header.size())
    throw UsageError(where + std::to_string(record.fields.size()) + " fields, the header has " +
                     std::to_string(header.size()));
  double t = 0;
  try {
    t = ParseDouble("t", record.fields[t_field]);
  } catch (const std::invalid_argument& e) {
    throw UsageError(where + e.what());
  }
  if (!data.t.empty() && !(t > data.t.back()))
    throw UsageError(where + "t = " + FormatDouble(t) + " does not come after the previous row's t = " +
                     FormatDouble(data.t.back()) + " (times must increase strictly)");
  data.t.push_back(t);
  data.lines.push_back(record.line);
  for (size_t f = 0; f < record.fields.size(); ++f) {
    if (target[f] < 0) continue;
    DataColumn& column = data.columns[static_cast<size_t>(target[f])];
    double v = NAN;
    if (!Trim(record.fields[f]).empty()) {
      try {
        v = ParseDouble(std::string("column ") + Trim(header[f]), record.fields[f]);
      } catch (const std::invalid_argument& e) {
        throw UsageError(where + e.what());
      }
      if (!(std::fabs(v) <= kLargestValue))
        throw UsageError(where + "column " + Trim(header[f]) + " = " + Trim(record.fields[f]) +
                         " is beyond +-" + FormatDouble(kLargestValue) + ": no measurement of this model");
      ++column.measured;
    }
    column.values.push_back(v);
  }
}

}  // namespace

const std::vector<TrajectoryColumn>& TrajectoryColumns() {
  using R = TrajectoryRow;
  static const std::vector<TrajectoryColumn> columns = {
      {"phi", &R::phi, "rad", false},          {"phi_dot", &R::phi_dot, "rad/s", false},
      {"l_m", &R::l_m, "m", false},            {"l_m_dot", &R::l_m_dot, "m/s", false},
      {"phi_ref", &R::phi_ref, "rad", false},  {"phi_meas", &R::phi_meas, "rad", true},
      {"u_cmd", &R::u_cmd, "rad/s^2", true},   {"u", &R::u, "rad/s^2", true},
      {"s", &R::s, "rad/s", true},             {"f_hat", &R::f_hat, "rad/s^2", true},
      {"f_r", &R::f_r, "rad/s^2", false},
  };
  return columns;
}

const TrajectoryColumn* FindColumn(const std::string& name) {
  for (const auto& c : TrajectoryColumns())
    if (name == c.name) return &c;
  return nullptr;
}

long DataSet::values() const {
  long n = 0;
  for (const auto& c : columns) n += c.measured;
  return n;
}

DataSet ReadDataFile(const std::string& path) {
  DataReader reader(path);
  CsvRecord header;
  if (!reader.Next(header))
    throw UsageError(path + ": is empty: it needs a header line naming t and the data's columns");
  DataSet data;
  data.path = path;
  size_t t_field = 0;
  const std::vector<int> target = ParseHeader(reader, header, data, t_field);
  CsvRecord record;
  while (reader.Next(record)) ParseRow(reader, record, t_field, target, header.fields, data);
  if (data.t.empty()) throw UsageError(path + ": has a header but no data rows");
  if (data.values() == 0) throw UsageError(path + ": every data field is empty: there is nothing to fit");
  return data;
}

void CheckTimes(const DataSet& data, double t_end) {
  for (size_t i = 0; i < data.t.size(); ++i) {
    const double t = data.t[i];
    if (t < -kOnGrid || t > t_end + kOnGrid)
      throw UsageError(data.Where(i) + ": t = " + FormatDouble(t) + " lies outside the simulated span [0, " +
                       FormatDouble(t_end) + "] s (sim.t_end)");
  }
}

DataSampler::DataSampler(const DataSet& data, double grid_step, bool sampled)
    : data_(data), sampled_(sampled), row_(data.t.size()), on_grid_(data.t.size()),
      values_(data.t.size() * data.columns.size(), NAN) {
  for (size_t i = 0; i < data.t.size(); ++i) {
    const double k = std::round(data.t[i] / grid_step);
    if (std::fabs(data.t[i] - k * grid_step) <= kOnGrid) {
      row_[i] = static_cast<long>(k);
      on_grid_[i] = true;
    } else {
      row_[i] = static_cast<long>(std::floor(data.t[i] / grid_step));
      on_grid_[i] = false;
    }
  }
}

void DataSampler::Take(size_t i, const TrajectoryRow* before, const TrajectoryRow& at, double weight) {
  const size_t n = data_.columns.size();
  for (size_t c = 0; c < n; ++c) {
    const TrajectoryColumn& column = *data_.columns[c].column;
    double v = at.*column.field;
    if (before) {
      const double a = (*before).*column.field;
      v = sampled_ && column.held ? a : a + weight * (v - a);
    }
    values_[i * n + c] = v;
  }
}

void DataSampler::operator()(const TrajectoryRow& row) {
  const long k = count_++;
  while (next_ < data_.t.size()) {
    if (row_[next_] == k && on_grid_[next_]) {
      Take(next_, nullptr, row, 0.0);
    } else if (row_[next_] == k - 1 && !on_grid_[next_]) {
      // Linear between the bracketing rows, with the rows' own times.
      const double w = (data_.t[next_] - previous_.t) / (row.t - previous_.t);
      Take(next_, &previous_, row, w);
    } else {
      break;
    }
    ++next_;
  }
  previous_ = row;
}

}  // namespace tra::fit
