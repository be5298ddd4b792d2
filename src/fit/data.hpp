// The data a trajectory is fitted to: a CSV of times and trajectory columns,
// read and checked once (every rule broken names the file and the line), and
// the simulated values at the data's times, taken from the grid rows as the
// simulation produces them.
#pragma once

#include <string>
#include <vector>

#include "sim/result.hpp"

namespace tra::fit {

/// A column of trajectory.csv that data can give.
struct TrajectoryColumn {
  const char* name;
  double TrajectoryRow::*field;
  const char* unit;
  /// Constant between sample instants in sampled mode (the held command and
  /// what is computed with it): the value at t is the row at or before t.
  /// The others are interpolated linearly between the rows that bracket t.
  bool held;
};

/// phi, phi_dot, l_m, l_m_dot, phi_ref, phi_meas, u_cmd, u, s, f_hat, f_r
/// (trajectory.csv's columns but t and mass_mode).
const std::vector<TrajectoryColumn>& TrajectoryColumns();
/// The column called `name`, or null.
const TrajectoryColumn* FindColumn(const std::string& name);

/// One measured column: a value per data row, NaN where the row's field is empty.
struct DataColumn {
  const TrajectoryColumn* column = nullptr;
  std::vector<double> values;
  long measured = 0;  ///< values that are not NaN
};

/// The data file, as read.
struct DataSet {
  std::string path;
  std::vector<double> t;      ///< strictly increasing [s]
  std::vector<long> lines;    ///< the file line of each row (0 for data made in memory)
  std::vector<DataColumn> columns;

  /// Number of values (residuals): the measured values of every column.
  long values() const;
  /// "PATH:LINE" of row i.
  std::string Where(size_t row) const { return path + ":" + std::to_string(lines[row]); }
};

/// Reads and checks a data file: a header naming `t` and trajectory columns
/// (each once), then one row per time, every field a finite number or empty
/// (t never empty), times strictly increasing, at least one value.
/// @throws UsageError "PATH:LINE: RULE" (or "PATH: RULE").
DataSet ReadDataFile(const std::string& path);

/// Checks that every time lies in [0, t_end] (the simulated span).
/// @throws UsageError "PATH:LINE: t = T lies outside the simulated span [0, t_end] s (sim.t_end)".
void CheckTimes(const DataSet& data, double t_end);

/// The simulation's values at the data's times, from the grid rows (an
/// observer: rows in time order, each once). A time within 1e-9 s of a grid
/// instant takes that row exactly.
class DataSampler {
 public:
  /// @param grid_step the rows' spacing (Params::GridStep()); @param sampled
  ///        whether held columns are held (sampled controller).
  DataSampler(const DataSet& data, double grid_step, bool sampled);

  void operator()(const TrajectoryRow& row);

  /// Whether every data time has been reached.
  bool complete() const { return next_ == data_.t.size(); }
  /// values()[i * columns + c]: column c of the simulation at data time i.
  const std::vector<double>& values() const { return values_; }

 private:
  void Take(size_t i, const TrajectoryRow* before, const TrajectoryRow& at, double weight);

  const DataSet& data_;
  bool sampled_;
  std::vector<long> row_;       // index of the grid row at or before t_i
  std::vector<bool> on_grid_;   // t_i is that row's instant
  std::vector<double> values_;
  size_t next_ = 0;
  long count_ = 0;
  TrajectoryRow previous_;
};

}  // namespace tra::fit
