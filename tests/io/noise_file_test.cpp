// The noise file of sensor.noise_file (src/io/noise_file.cpp): a bit-exact
// round trip of what WriteNoiseFile writes, and every rule of the format with
// the message that names the file, the line and the rule.
#include "io/noise_file.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/noise.hpp"
#include "model/params.hpp"

#include "support/scratch_dir.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class NoiseFileTest : public testing::ScratchDirTest {
 protected:
  // The message of ReadNoiseFile's std::invalid_argument, or a failure.
  static std::string ReadError(const std::string& path, long min_rows) {
    try {
      ReadNoiseFile(path, min_rows);
    } catch (const std::invalid_argument& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not std::invalid_argument: " << e.what();
      return "";
    }
    ADD_FAILURE() << path << " was accepted";
    return "";
  }
};

TEST_F(NoiseFileTest, WriteReadRoundTripIsBitExact) {
  Params p;
  p.sim.t_end = 3;
  p.sensor.rate_noise_std_deg = 0.3;
  std::vector<NoiseSample> noise = GenerateNoise(p);
  // Values with no short decimal form, signed zero, subnormals and the extremes a noise sample may have.
  noise[0] = {-0.0, 0.0};
  noise[1] = {0.1 + 0.2, -1.0 / 3.0};
  noise[2] = {5e-324, -2.2250738585072014e-308};
  noise[3] = {1e-310, std::nextafter(10.0, 0.0)};
  noise[4] = {-10.0, 10.0};
  const std::string path = (dir_ / "noise.csv").string();
  WriteNoiseFile(path, noise);
  const std::vector<NoiseSample> back = ReadNoiseFile(path, static_cast<long>(noise.size()));
  ASSERT_EQ(back.size(), noise.size());
  for (size_t k = 0; k < noise.size(); ++k) {
    ASSERT_EQ(Bits(back[k].n_phi), Bits(noise[k].n_phi)) << k;
    ASSERT_EQ(Bits(back[k].n_rate), Bits(noise[k].n_rate)) << k;
  }
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "k,n_phi,n_rate");
}

TEST_F(NoiseFileTest, HeaderIsOptionalAndExtraRowsAreAllowed) {
  const std::string path = Write("plain.csv", "0,0.001,0\r\n1,-0.002,0.5\r\n\r\n2,0.003,-0.5\r\n");
  const std::vector<NoiseSample> n = ReadNoiseFile(path, 2);
  ASSERT_EQ(n.size(), 3u);
  EXPECT_EQ(n[1].n_phi, -0.002);
  EXPECT_EQ(n[2].n_rate, -0.5);
}

TEST_F(NoiseFileTest, UnreadablePath) {
  const std::string path = (dir_ / "no_such_noise.csv").string();
  const std::string m = ReadError(path, 1);
  EXPECT_TRUE(Contains(m, "sensor.noise_file")) << m;
  EXPECT_TRUE(Contains(m, path)) << m;
  EXPECT_TRUE(Contains(m, "cannot be opened")) << m;
  // A folder is not a file either.
  EXPECT_TRUE(Contains(ReadError(dir_.string(), 1), dir_.string()));
}

TEST_F(NoiseFileTest, TooFewRowsSaysHowManyItHasAndNeeds) {
  const std::string path = Write("short.csv", "k,n_phi,n_rate\n0,0.1,0\n1,0.2,0\n2,0.3,0\n");
  const std::string m = ReadError(path, 2001);
  EXPECT_TRUE(Contains(m, path)) << m;
  EXPECT_TRUE(Contains(m, "has 3 rows")) << m;
  EXPECT_TRUE(Contains(m, "needs 2001")) << m;
  EXPECT_EQ(ReadNoiseFile(path, 3).size(), 3u);  // exactly enough
  const std::string empty = Write("empty.csv", "");
  EXPECT_TRUE(Contains(ReadError(empty, 1), "has 0 rows"));
}

TEST_F(NoiseFileTest, NonNumericFieldNamesFileAndLine) {
  const std::string path = Write("text.csv", "k,n_phi,n_rate\n0,0.1,0\n1,abc,0\n2,0.3,0\n");
  const std::string m = ReadError(path, 1);
  EXPECT_TRUE(Contains(m, path + ":3")) << m;
  EXPECT_TRUE(Contains(m, "'abc'")) << m;
}

TEST_F(NoiseFileTest, BlankFieldIsNotZero) {
  const std::string path = Write("blank.csv", "0,0.1,0\n1, ,0\n");
  const std::string m = ReadError(path, 1);
  EXPECT_TRUE(Contains(m, path + ":2")) << m;
  const std::string empty_field = Write("empty_field.csv", "0,,0\n");
  EXPECT_TRUE(Contains(ReadError(empty_field, 1), empty_field + ":1"));
}

TEST_F(NoiseFileTest, WrongKOrder) {
  const std::string skipped = Write("skip.csv", "k,n_phi,n_rate\n0,0.1,0\n2,0.2,0\n");
  std::string m = ReadError(skipped, 1);
  EXPECT_TRUE(Contains(m, skipped + ":3")) << m;
  EXPECT_TRUE(Contains(m, "expected 1")) << m;
  const std::string from_one = Write("from_one.csv", "1,0.1,0\n2,0.2,0\n");
  m = ReadError(from_one, 1);
  EXPECT_TRUE(Contains(m, from_one + ":1")) << m;
  EXPECT_TRUE(Contains(m, "expected 0")) << m;
  const std::string fraction = Write("fraction.csv", "0,0.1,0\n1.5,0.2,0\n");
  EXPECT_TRUE(Contains(ReadError(fraction, 1), fraction + ":2"));
}

TEST_F(NoiseFileTest, WrongFieldCount) {
  const std::string two = Write("two.csv", "k,n_phi,n_rate\n0,0.1,0\n1,0.2\n");
  std::string m = ReadError(two, 1);
  EXPECT_TRUE(Contains(m, two + ":3")) << m;
  EXPECT_TRUE(Contains(m, "exactly 3 fields")) << m;
  const std::string four = Write("four.csv", "0,0.1,0,7\n");
  m = ReadError(four, 1);
  EXPECT_TRUE(Contains(m, four + ":1")) << m;
  EXPECT_TRUE(Contains(m, "exactly 3 fields")) << m;
}

TEST_F(NoiseFileTest, NanAndInfinityAreRejected) {
  const std::string nan = Write("nan.csv", "k,n_phi,n_rate\n0,nan,0\n");
  std::string m = ReadError(nan, 1);
  EXPECT_TRUE(Contains(m, nan + ":2")) << m;
  EXPECT_TRUE(Contains(m, "not a finite number")) << m;
  const std::string inf = Write("inf.csv", "0,0,inf\n");
  EXPECT_TRUE(Contains(ReadError(inf, 1), inf + ":1"));
  const std::string huge = Write("huge.csv", "0,1e999,0\n");
  EXPECT_TRUE(Contains(ReadError(huge, 1), huge + ":1"));
}

TEST_F(NoiseFileTest, BadHeader) {
  const std::string path = Write("header.csv", "time,noise,rate\n0,0,0\n");
  const std::string m = ReadError(path, 1);
  EXPECT_TRUE(Contains(m, path + ":1")) << m;
  EXPECT_TRUE(Contains(m, "header")) << m;
}

TEST_F(NoiseFileTest, AHeaderIsExactlyTheThreeColumnNames) {
  // A header that begins with "k," but names other columns is no noise file's header.
  for (const std::string header : {"k,", "k,phi,rate", "k,n_phi", "k,n_phi,n_rate,x"}) {
    const std::string path = Write("h.csv", header + "\n0,0.1,0\n");
    EXPECT_TRUE(Contains(ReadError(path, 1), path + ":1: header must be k,n_phi,n_rate, is '" + header + "'"))
        << header;
  }
  EXPECT_EQ(ReadNoiseFile(Write("ok.csv", " k , n_phi ,n_rate\r\n0,0.1,0\n"), 1).size(), 1u);
}

TEST_F(NoiseFileTest, ASampleBeyondTenRadiansIsNoSensorNoise) {
  const std::string path = Write("huge.csv", "k,n_phi,n_rate\n0,0.1,0\n1,1e300,0\n");
  EXPECT_TRUE(Contains(ReadError(path, 1), path + ":3: n_phi = 1e300 is no sensor noise: |n| must be <= 10 rad"));
  const std::string rate = Write("rate.csv", "0,0.1,-10.5\n");
  EXPECT_TRUE(Contains(ReadError(rate, 1), rate + ":1: n_rate = -10.5 is no sensor noise"));
  EXPECT_EQ(ReadNoiseFile(Write("edge.csv", "0,10,-10\n"), 1)[0].n_phi, 10.0);
}

TEST_F(NoiseFileTest, WriteToAnUnwritablePathThrows) {
  const std::string file = Write("plain", "x");
  EXPECT_THROW(WriteNoiseFile(file + "/sub/noise.csv", {}), std::runtime_error);
}

TEST_F(NoiseFileTest, ReadRunNoiseReadsOneRowPerSampleOfTheRun) {
  Params p;
  p.sim.t_end = 0.002;  // samples k = 0, 1, 2
  EXPECT_FALSE(ReadRunNoise(p).has_value());  // no file named
  p.sensor.noise_file = Write("run.csv", "k,n_phi,n_rate\n0,0.1,0\n1,0.2,0\n2,0.3,-0.5\n");
  const auto noise = ReadRunNoise(p);
  ASSERT_TRUE(noise.has_value());
  ASSERT_EQ(noise->size(), 3u);
  EXPECT_EQ((*noise)[2].n_phi, 0.3);
  EXPECT_EQ((*noise)[2].n_rate, -0.5);
  p.sim.t_end = 0.003;  // 4 samples: the file is too short
  try {
    ReadRunNoise(p);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "has 3 rows, the run needs 4")) << e.what();
  }
  p.controller.sample_time = 0;  // the continuous controller takes no noise
  EXPECT_FALSE(ReadRunNoise(p).has_value());
}

}  // namespace
}  // namespace tra

namespace tra {
namespace {

TEST_F(NoiseFileTest, AFolderADeviceALongLineAndANulByteAreNamedAsSuch) {
  EXPECT_TRUE(Contains(ReadError(dir_.string(), 1), "is a folder, not a noise file"));
  // /dev/zero never ends: refused before anything is read, not read into memory.
  EXPECT_TRUE(Contains(ReadError("/dev/zero", 1), "/dev/zero: is not a regular file"));
  const std::string long_line = Write("long.csv", "k,n_phi,n_rate\n0," + std::string(kMaxNoiseLine, '1') + ",0\n");
  EXPECT_TRUE(Contains(ReadError(long_line, 1), long_line + ":2: line longer than 4096 characters"));
  const std::string nul = Write("nul.csv", std::string("k,n_phi,n_rate\n0,0.5\0junk,0\n", 28));
  EXPECT_TRUE(Contains(ReadError(nul, 1), nul + ":2: holds a NUL byte"));
}

TEST_F(NoiseFileTest, HexadecimalNumbersAreRefused) {
  for (const char* field : {"0x10", "0x1p-3", "-0X1"}) {
    const std::string path = Write("hex.csv", std::string("k,n_phi,n_rate\n0,") + field + ",0\n");
    EXPECT_TRUE(Contains(ReadError(path, 1), std::string("field 2 '") + field + "' is not a finite number")) << field;
  }
}

}  // namespace
}  // namespace tra
