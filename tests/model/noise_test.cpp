// Sensor noise (src/model/noise.cpp): a seeded, platform-independent normal
// stream, the noise of one run, and the noise file format with its errors.
#include "model/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/params.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::vector<double> Draw(std::uint64_t seed, int n) {
  NormalStream s(seed);
  std::vector<double> out(n);
  for (auto& x : out) x = s.Next();
  return out;
}

TEST(NormalStream, SameSeedSameStreamOtherSeedDiffers) {
  const auto a = Draw(42, 1001);  // odd count: ends on the first of a pair
  const auto b = Draw(42, 1001);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(Bits(a[i]), Bits(b[i])) << i;
  const auto c = Draw(43, 1001);
  int same = 0;
  for (size_t i = 0; i < a.size(); ++i) same += (a[i] == c[i]);
  EXPECT_EQ(same, 0);
  const auto z = Draw(0, 10);  // seed 0 is a seed like any other
  for (double x : z) EXPECT_TRUE(std::isfinite(x));
}

// The stream documented in noise.hpp, built independently here: the
// Marsaglia polar method on uniforms in (-1, 1) made from the top 53 bits of
// std::mt19937_64 (whose output the C++ standard fixes for every platform),
// two deviates per accepted pair, the first one first.
TEST(NormalStream, IsThePolarMethodOnMt19937_64) {
  for (std::uint64_t seed : {1ULL, 2ULL, 12345ULL, 0xFFFFFFFFFFFFFFFFULL}) {
    std::mt19937_64 engine(seed);
    std::vector<double> expected;
    while (expected.size() < 20) {
      const double u = 2.0 * std::ldexp(static_cast<double>(engine() >> 11), -53) - 1.0;
      const double v = 2.0 * std::ldexp(static_cast<double>(engine() >> 11), -53) - 1.0;
      const double q = u * u + v * v;
      if (q >= 1.0 || q == 0.0) continue;
      const double f = std::sqrt(-2.0 * std::log(q) / q);
      expected.push_back(u * f);
      expected.push_back(v * f);
    }
    const auto got = Draw(seed, 20);
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(Bits(got[i]), Bits(expected[i])) << "seed " << seed << " i " << i;
  }
  // The standard's own check value of mt19937_64 (the 10000th output for
  // the default seed), so the engine itself is the one named.
  std::mt19937_64 engine;
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042ULL);
}

TEST(NormalStream, MeanVarianceAndShape) {
  // n draws of N(0, 1): the standard error of the sample mean is 1/sqrt(n);
  // that of the sample variance is sqrt(Var(z^2)/n) = sqrt(2/n) (Var(z^2) = 2
  // for a standard normal). A correct generator passes 4 standard errors
  // with probability 1 - 6e-5 for each check; and the seed is fixed, so the
  // test is deterministic anyway.
  const int n = 200000;
  NormalStream s(2024);
  double sum = 0, sum2 = 0;
  long within1 = 0;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) {
    x[i] = s.Next();
    sum += x[i];
    if (std::fabs(x[i]) < 1.0) ++within1;
  }
  const double mean = sum / n;
  for (double v : x) sum2 += (v - mean) * (v - mean);
  const double var = sum2 / (n - 1);
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 4.0 * std::sqrt(2.0 / n));
  // P(|z| < 1) = erf(1/sqrt 2) = 0.682689...; SE of a fraction p is sqrt(p(1-p)/n).
  const double p = std::erf(1.0 / std::sqrt(2.0));
  EXPECT_NEAR(static_cast<double>(within1) / n, p, 4.0 * std::sqrt(p * (1 - p) / n));
}

TEST(NoiseGenerator, DrawsBothChannelsFromOneStream) {
  NormalStream s(9);
  NoiseGenerator g(9, 2.0, 3.0);
  for (int k = 0; k < 50; ++k) {
    const double a = s.Next(), b = s.Next();
    const NoiseSample n = g.Next();
    EXPECT_EQ(n.n_phi, 2.0 * a);
    EXPECT_EQ(n.n_rate, 3.0 * b);
  }
}

TEST(GenerateNoise, LengthSeedAndScale) {
  Params p;  // t_end 10, Ts 0.001: N = 10000
  p.sensor.rate_noise_std_deg = 0.5;
  const std::vector<NoiseSample> noise = GenerateNoise(p);
  ASSERT_EQ(noise.size(), 10001u);

  // Sample standard deviations: the relative standard error of a sample
  // std is about 1/sqrt(2n); allow 4 of them.
  const double n = static_cast<double>(noise.size());
  double sp = 0, sr = 0;
  for (const auto& s : noise) {
    sp += s.n_phi * s.n_phi;
    sr += s.n_rate * s.n_rate;
  }
  const double std_phi = std::sqrt(sp / n), std_rate = std::sqrt(sr / n);
  const double rel = 4.0 / std::sqrt(2.0 * n);
  EXPECT_NEAR(std_phi / DegToRad(0.115), 1.0, rel);
  EXPECT_NEAR(std_rate / DegToRad(0.5), 1.0, rel);

  // Deterministic from the seed; the same as the generator; another seed differs.
  const std::vector<NoiseSample> again = GenerateNoise(p);
  NoiseGenerator g(p.sensor.seed, DegToRad(0.115), DegToRad(0.5));
  for (size_t k = 0; k < noise.size(); ++k) {
    ASSERT_EQ(Bits(noise[k].n_phi), Bits(again[k].n_phi));
    ASSERT_EQ(Bits(noise[k].n_rate), Bits(again[k].n_rate));
    const NoiseSample s = g.Next();
    ASSERT_EQ(Bits(noise[k].n_phi), Bits(s.n_phi));
    ASSERT_EQ(Bits(noise[k].n_rate), Bits(s.n_rate));
  }
  Params q = p;
  q.sensor.seed = 2;
  EXPECT_NE(GenerateNoise(q)[0].n_phi, noise[0].n_phi);

  // Changing one channel's level never shifts the other channel's stream.
  Params r = p;
  r.sensor.rate_noise_std_deg = 0;
  const std::vector<NoiseSample> quiet = GenerateNoise(r);
  for (size_t k = 0; k < noise.size(); ++k) {
    ASSERT_EQ(Bits(quiet[k].n_phi), Bits(noise[k].n_phi));
    ASSERT_EQ(quiet[k].n_rate, 0.0);
  }
}

TEST(GenerateNoise, LengthFollowsTheGrid) {
  Params p;
  p.sim.t_end = 2;
  EXPECT_EQ(GenerateNoise(p).size(), 2001u);
  p.controller.sample_time = 0.01;
  EXPECT_EQ(GenerateNoise(p).size(), 201u);
}

class NoiseFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (int attempt = 0;; ++attempt) {
      dir_ = fs::temp_directory_path() / ("tra-noise-test-" + name + "-" + std::to_string(rd()) + std::to_string(rd()));
      if (fs::create_directory(dir_)) break;
      ASSERT_LT(attempt, 100) << "cannot create a temporary folder";
    }
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary);
    out << text;
    return path.string();
  }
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
  fs::path dir_;
};

TEST_F(NoiseFileTest, WriteReadRoundTripIsBitExact) {
  Params p;
  p.sim.t_end = 3;
  p.sensor.rate_noise_std_deg = 0.3;
  std::vector<NoiseSample> noise = GenerateNoise(p);
  // Values with no short decimal form, signed zero, subnormal and extremes.
  noise[0] = {-0.0, 0.0};
  noise[1] = {0.1 + 0.2, -1.0 / 3.0};
  noise[2] = {5e-324, -2.2250738585072014e-308};
  noise[3] = {1e-310, 1.7976931348623157e308};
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

TEST_F(NoiseFileTest, WriteToAnUnwritablePathThrows) {
  const std::string file = Write("plain", "x");
  EXPECT_THROW(WriteNoiseFile(file + "/sub/noise.csv", {}), std::runtime_error);
}

}  // namespace
}  // namespace tra
