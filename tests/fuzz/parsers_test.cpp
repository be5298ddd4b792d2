// A deterministic mutation fuzzer of the input readers: the INI reader
// (config::ParseIni), the noise-file reader (ReadNoiseFile) and the option
// parser (cli::ParseArgs + Invocation::Load + Params::Validate, as every
// command runs them). Inputs are the files of tests/fuzz/corpus/ mutated by a
// fixed-seed generator for a fixed number of rounds; each input must be taken
// or refused with the documented exception (UsageError, std::invalid_argument),
// never crash, hang or throw anything else. Under the sanitizers (the ASan CI
// build) this also checks every read and write of the readers.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "base/errors.hpp"
#include "cli/command_line.hpp"
#include "config/ini.hpp"
#include "io/noise_file.hpp"
#include "model/options.hpp"
#include "model/params.hpp"
#include "support/time_guard.hpp"

namespace tra {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(TRA_SOURCE_DIR) / "tests/fuzz/corpus";
constexpr unsigned kSeed = 20261215;
constexpr int kRounds = 1500;       // per reader: about a second in Release
constexpr int kFileRounds = 400;    // the noise reader's, each through a file
constexpr double kLimitS = 120.0;   // wall time of one reader's rounds, sanitizers included

std::string ReadCorpus(const std::string& name) {
  std::ifstream in(kCorpus / name, std::ios::binary);
  EXPECT_TRUE(in) << "missing corpus file " << name;
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Pieces that readers treat specially: separators, number forms, limits.
const std::vector<std::string> kTokens = {
    "=",  "[",   "]",  "#",   "\r", "\n",  "\r\n", std::string(1, '\0'), ",", "-",    "--", "0x10", "0x1p-3",
    "1e999", "nan", "inf", "-0", "1e-300", "18446744073709551616", "9223372036854775808", " ", "\t", "none",
    "[controller]", "[mass]", "l_max = 1e-290", "Gamma = 1e-9", "sample_time = 0", "k,n_phi,n_rate",
    std::string(5000, '9'), "\xff\xfe", "=="};

// One random change of `text`: a byte flipped, inserted or removed, a token
// inserted, a piece duplicated or cut.
void Mutate(std::string& text, std::mt19937_64& rng) {
  auto pick = [&](size_t n) { return n == 0 ? size_t{0} : static_cast<size_t>(rng() % n); };
  const size_t at = pick(text.size() + 1);
  switch (rng() % 6) {
    case 0:
      if (!text.empty()) text[pick(text.size())] = static_cast<char>(rng() & 0xff);
      break;
    case 1: text.insert(at, 1, static_cast<char>(rng() & 0xff)); break;
    case 2:
      if (at < text.size()) text.erase(at, 1 + pick(8));
      break;
    case 3: text.insert(at, kTokens[pick(kTokens.size())]); break;
    case 4: {
      const size_t from = pick(text.size() + 1);
      text.insert(at, text.substr(from, pick(64)));
      break;
    }
    default: text.resize(at); break;
  }
}

std::string Mutant(const std::string& seed, std::mt19937_64& rng) {
  std::string text = seed;
  const int changes = 1 + static_cast<int>(rng() % 8);
  for (int i = 0; i < changes; ++i) Mutate(text, rng);
  return text;
}

// The options a command parses, as `tra simulate` declares them.
void ParseLikeSimulate(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  po::options_description flags("simulate options");
  flags.add_options()("help,h", "print this help")("out,o", po::value<std::string>(), "output folder");
  Params params;
  config::TableGroup<Params> model(ModelOptions(), params);
  cli::Invocation inv = cli::ParseArgs(args, flags, {&model});
  inv.Load({&model});
  inv.Check([&] { params.Validate(); });
}

TEST(Fuzz, IniReaderTakesOrRefusesEveryMutant) {
  std::mt19937_64 rng(kSeed);
  const std::vector<std::string> seeds = {ReadCorpus("study.ini"), ReadCorpus("crlf.ini"), ReadCorpus("cr.ini")};
  int taken = 0;
  testing::WithinSeconds(kLimitS, "the INI reader", [&] {
    for (int round = 0; round < kRounds; ++round) {
      const std::string text = Mutant(seeds[static_cast<size_t>(round) % seeds.size()], rng);
      try {
        config::ParseIni("fuzz.ini", text);
        ++taken;
      } catch (const UsageError&) {
      }
    }
    return 0;
  });
  EXPECT_GT(taken, 0);  // the mutants are not all refused: the reader is reached beyond its first check
}

TEST(Fuzz, NoiseReaderTakesOrRefusesEveryMutant) {
  std::mt19937_64 rng(kSeed + 1);
  const std::vector<std::string> seeds = {ReadCorpus("noise.csv"), ReadCorpus("noise_no_header.csv")};
  const fs::path file = fs::temp_directory_path() / ("tra_fuzz_noise_" + std::to_string(::getpid()) + ".csv");
  int taken = 0;
  testing::WithinSeconds(kLimitS, "the noise-file reader", [&] {
    for (int round = 0; round < kFileRounds; ++round) {
      const std::string text = Mutant(seeds[static_cast<size_t>(round) % seeds.size()], rng);
      std::ofstream(file, std::ios::binary | std::ios::trunc) << text;  // kFileRounds of them
      try {
        ReadNoiseFile(file.string(), static_cast<long>(rng() % 4));
        ++taken;
      } catch (const std::invalid_argument&) {
      }
    }
    return 0;
  });
  fs::remove(file);
  EXPECT_GT(taken, 0);
}

TEST(Fuzz, OptionParserTakesOrRefusesEveryMutant) {
  std::mt19937_64 rng(kSeed + 2);
  std::vector<std::string> words;
  std::istringstream lines(ReadCorpus("args.txt"));
  for (std::string line; std::getline(lines, line);) words.push_back(line);
  const std::string study = ReadCorpus("study.ini");
  const fs::path file = fs::temp_directory_path() / ("tra_fuzz_study_" + std::to_string(::getpid()) + ".ini");
  int taken = 0;
  testing::WithinSeconds(kLimitS, "the option parser", [&] {
    for (int round = 0; round < kRounds; ++round) {
      std::vector<std::string> args;
      const size_t n = rng() % 6;
      for (size_t i = 0; i < n; ++i) {
        std::string w = words[rng() % words.size()];
        if (rng() % 2) w = Mutant(w, rng);
        args.push_back(w);
      }
      if (rng() % 3 == 0) {
        std::ofstream(file, std::ios::binary | std::ios::trunc) << Mutant(study, rng);
        args.insert(args.begin() + static_cast<long>(rng() % (args.size() + 1)), file.string());
      }
      try {
        ParseLikeSimulate(args);
        ++taken;
      } catch (const UsageError&) {
      }
    }
    return 0;
  });
  fs::remove(file);
  EXPECT_GT(taken, 0);
}

}  // namespace
}  // namespace tra
