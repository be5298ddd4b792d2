// The data file of a fit: every rule a file can break gives a UsageError
// naming the file, the line and the rule (exact messages), and the simulated
// values at the data's times are the grid rows themselves at sample
// instants, linear between them, and held for the sampled quantities.
#include "fit/data.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "base/errors.hpp"

namespace tra::fit {
namespace {

namespace fs = std::filesystem;

class DataFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() / ("tra-fit-data-" + std::to_string(::getpid()) + ".csv")).string();
  }
  void TearDown() override { fs::remove(path_); }

  // The message of the UsageError that reading `text` gives, or a failure.
  std::string Error(const std::string& text) {
    std::ofstream(path_, std::ios::binary) << text;
    try {
      ReadDataFile(path_);
    } catch (const UsageError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no UsageError for:\n" << text;
    return "";
  }
  std::string path_;
};

TEST_F(DataFile, ReadsColumnsTimesAndMissingValues) {
  std::ofstream(path_) << "t, phi ,l_m\n0,0.1,-0.1\n\n0.5,,-0.2\r\n1,0.3,\n";
  const DataSet d = ReadDataFile(path_);
  ASSERT_EQ(d.t.size(), 3u);
  EXPECT_EQ(d.t[1], 0.5);
  EXPECT_EQ(d.lines, (std::vector<long>{2, 4, 5})) << "the blank line 3 is skipped";
  ASSERT_EQ(d.columns.size(), 2u);
  EXPECT_STREQ(d.columns[0].column->name, "phi");
  EXPECT_TRUE(std::isnan(d.columns[0].values[1])) << "an empty field is a value not measured";
  EXPECT_EQ(d.columns[0].measured, 2);
  EXPECT_EQ(d.columns[1].values[1], -0.2);
  EXPECT_EQ(d.values(), 4);
  EXPECT_EQ(d.Where(2), path_ + ":5");
}

TEST_F(DataFile, CrOnlyLineEndsAndAByteOrderMarkAreRead) {
  std::ofstream(path_, std::ios::binary) << "\xEF\xBB\xBFt,phi,l_m\r0,0.1,-0.1\r0.5,0.2,-0.2\r";
  const DataSet d = ReadDataFile(path_);
  ASSERT_EQ(d.columns.size(), 2u) << "t found behind the byte order mark";
  EXPECT_STREQ(d.columns[1].column->name, "l_m") << "a lone CR ends a line";
  EXPECT_EQ(d.t, (std::vector<double>{0, 0.5}));
  EXPECT_EQ(d.lines, (std::vector<long>{2, 3}));
  EXPECT_EQ(d.columns[1].values[1], -0.2);
}

TEST_F(DataFile, ADeviceOrAFifoIsRefusedAtOnce) {
  try {
    ReadDataFile("/dev/zero");
    ADD_FAILURE() << "/dev/zero read";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero"), std::string::npos) << e.what();
  }
  const std::string fifo = path_ + ".fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    ReadDataFile(fifo);  // a FIFO nobody writes: returns at once instead of blocking
    ADD_FAILURE() << "a FIFO read";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(fifo), std::string::npos) << e.what();
  }
  fs::remove(fifo);
}

TEST_F(DataFile, EveryBrokenRuleNamesTheFileAndLine) {
  EXPECT_EQ(Error("t,phi\n0,1\n0.1,1e308\n"),
            path_ + ":3: column phi = 1e308 is beyond +-1e+15: no measurement of this model");
  EXPECT_EQ(Error("phi,l_m\n0.1,0.2\n"),
            path_ + ":1: no column 't': the header must name the time t [s] and the data's columns");
  EXPECT_EQ(Error("t,phi,roll\n0,1,2\n"),
            path_ + ":1: unknown column 'roll' (the header names t and any of "
                    "phi,phi_dot,l_m,l_m_dot,phi_ref,phi_meas,u_cmd,u,s,f_hat,f_r)");
  EXPECT_EQ(Error("t,phi,phi\n"), path_ + ":1: column 'phi' is named twice");
  EXPECT_EQ(Error("t,mass_mode\n0,1\n"),
            path_ + ":1: column mass_mode is the mass's discrete mode, not a measurement: it cannot be fitted");
  EXPECT_EQ(Error("t\n0\n"), path_ + ":1: names no column to fit beside t (any of "
                                     "phi,phi_dot,l_m,l_m_dot,phi_ref,phi_meas,u_cmd,u,s,f_hat,f_r)");
  EXPECT_EQ(Error("t,phi\n0,1\n0.2,2\n0.1,3\n"),
            path_ + ":4: t = 0.1 does not come after the previous row's t = 0.2 (times must increase strictly)");
  EXPECT_EQ(Error("t,phi\n0,1\n0,2\n"),
            path_ + ":3: t = 0 does not come after the previous row's t = 0 (times must increase strictly)");
  EXPECT_EQ(Error("t,phi\n0,1\n0.1,nan\n"), path_ + ":3: column phi must be a finite number, is 'nan'");
  EXPECT_EQ(Error("t,phi\n0,1\n0.1,abc\n"), path_ + ":3: column phi must be a number, is 'abc'");
  EXPECT_EQ(Error("t,phi\n,1\n"), path_ + ":2: t must be a number, is ''");
  EXPECT_EQ(Error("t,phi\n0,1,2\n"), path_ + ":2: 3 fields, the header has 2");
  EXPECT_EQ(Error("t,phi\n0,\"1\n"), path_ + ":2: unterminated quoted field");
  EXPECT_EQ(Error(""), path_ + ": is empty: it needs a header line naming t and the data's columns");
  EXPECT_EQ(Error("t,phi\n"), path_ + ": has a header but no data rows");
  EXPECT_EQ(Error("t,phi\n0,\n1,\n"), path_ + ": every data field is empty: there is nothing to fit");
}

TEST_F(DataFile, TimesOutsideTheRunNameTheirRow) {
  std::ofstream(path_) << "t,phi\n0,1\n2,1\n2.5,1\n";
  const DataSet d = ReadDataFile(path_);
  EXPECT_NO_THROW(CheckTimes(d, 2.5));
  try {
    CheckTimes(d, 2.0);
    FAIL() << "no throw";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), path_ + ":4: t = 2.5 lies outside the simulated span [0, 2] s (sim.t_end)");
  }
}

// Rows with t = k * 0.1 and known linear values: phi = 10 t, u = k (held).
std::vector<TrajectoryRow> Grid(int n) {
  std::vector<TrajectoryRow> rows(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    rows[static_cast<size_t>(k)].t = 0.1 * k;
    rows[static_cast<size_t>(k)].phi = 10.0 * 0.1 * k;
    rows[static_cast<size_t>(k)].u = k;
  }
  return rows;
}

DataSet Times(const std::vector<double>& t) {
  DataSet d;
  d.path = "mem";
  d.t = t;
  d.lines.assign(t.size(), 0);
  d.columns = {{FindColumn("phi"), std::vector<double>(t.size(), 0.0), static_cast<long>(t.size())},
               {FindColumn("u"), std::vector<double>(t.size(), 0.0), static_cast<long>(t.size())}};
  return d;
}

TEST(DataSampler, GridRowsExactlyLinearBetweenHeldWhenSampled) {
  // 0.3 is not 3 * 0.1 in binary, but within 1e-9 s of it: row 3 exactly.
  const DataSet d = Times({0.0, 0.3, 0.35, 0.425, 0.5});
  for (const bool sampled : {true, false}) {
    DataSampler sampler(d, 0.1, sampled);
    for (const TrajectoryRow& r : Grid(6)) sampler(r);
    ASSERT_TRUE(sampler.complete());
    const std::vector<double>& v = sampler.values();
    EXPECT_EQ(v[0], 0.0);
    EXPECT_EQ(v[2], Grid(6)[3].phi) << "on the grid: the row itself";
    EXPECT_EQ(v[3], 3.0);
    EXPECT_NEAR(v[4], 3.5, 1e-12) << "phi halfway between rows 3 and 4";
    EXPECT_NEAR(v[6], 4.25, 1e-12);
    EXPECT_NEAR(v[5], sampled ? 3.0 : 3.5, sampled ? 0.0 : 1e-12) << "u is held between samples of a sampled controller";
    EXPECT_NEAR(v[7], sampled ? 4.0 : 4.25, sampled ? 0.0 : 1e-12);
    EXPECT_EQ(v[9], 5.0);
  }
}

TEST(DataSampler, IncompleteWhenTheRunStopsEarly) {
  const DataSet d = Times({0.0, 0.45});
  DataSampler sampler(d, 0.1, true);
  for (const TrajectoryRow& r : Grid(4)) sampler(r);  // rows up to t = 0.3
  EXPECT_FALSE(sampler.complete());
}

}  // namespace
}  // namespace tra::fit
