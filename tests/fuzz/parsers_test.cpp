// A deterministic mutation fuzzer of the input readers: the INI reader
// (config::ParseIni), the noise-file reader (ReadNoiseFile), the fit data
// reader (fit::ReadDataFile), the option
// parser (cli::ParseArgs + Invocation::Load + Params::Validate, as every
// command runs them, with a study's [requirements] and --requirements.NAME)
// and the requirement reader (requirements::ParseRequirement).
// Inputs are the files of tests/fuzz/corpus/ mutated by a fixed-seed
// generator for a fixed number of rounds; each input must be taken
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
#include "fit/data.hpp"
#include "io/noise_file.hpp"
#include "model/options.hpp"
#include "model/params.hpp"
#include "requirements/stl.hpp"
#include "io/study_requirements.hpp"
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

// Pieces of formulas, for the requirement reader.
const std::vector<std::string> kFormulaTokens = {
    "(", ")", "[", "]", ",", "[0,]", "[2,1]", "[-1,2]", "abs(", "<", "<=", ">", ">=", " and ", " or ", " implies ",
    " until[0,1] ", "not ", "always[0,1] ", "eventually[0.5,] ", "phi", "e_deg", "phii", "-", ".5", "1e999", "1e-9",
    "nan", " ", "\t", std::string(300, '('), std::string(1, '\0'), "\xff", "not (", " and u > 1", " or (s < 2)",
    " implies eventually[0,0.5] phi < 0", " until[0.5,] abs(f_r) <= 3", "always[0,] not ", "0", "1"};

// One random change of `text`: a byte flipped, inserted or removed, a token
// inserted, a piece duplicated or cut.
void Mutate(std::string& text, std::mt19937_64& rng, const std::vector<std::string>& tokens = kTokens) {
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
    case 3: text.insert(at, tokens[pick(tokens.size())]); break;
    case 4: {
      const size_t from = pick(text.size() + 1);
      text.insert(at, text.substr(from, pick(64)));
      break;
    }
    default: text.resize(at); break;
  }
}

std::string Mutant(const std::string& seed, std::mt19937_64& rng, const std::vector<std::string>& tokens = kTokens,
                   int max_changes = 8) {
  std::string text = seed;
  const int changes = 1 + static_cast<int>(rng() % static_cast<unsigned>(max_changes));
  for (int i = 0; i < changes; ++i) Mutate(text, rng, tokens);
  return text;
}

// The options a command parses, as `tra simulate` declares them.
void ParseLikeSimulate(const std::vector<std::string>& args) {
  namespace po = boost::program_options;
  po::options_description flags("simulate options");
  flags.add_options()("help,h", "print this help")("out,o", po::value<std::string>(), "output folder");
  Params params;
  config::TableGroup<Params> model(ModelOptions(), params);
  requirements::RequirementsGroup section;
  cli::Invocation inv = cli::ParseArgs(args, flags, {&model, &section});
  inv.Load({&model, &section});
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

TEST(Fuzz, FitDataReaderTakesOrRefusesEveryMutant) {
  std::mt19937_64 rng(kSeed + 4);
  const std::vector<std::string> seeds = {ReadCorpus("fit_data.csv")};
  const fs::path file = fs::temp_directory_path() / ("tra_fuzz_fit_data_" + std::to_string(::getpid()) + ".csv");
  int taken = 0;
  testing::WithinSeconds(kLimitS, "the fit data reader", [&] {
    for (int round = 0; round < kFileRounds; ++round) {
      const std::string text = Mutant(seeds[static_cast<size_t>(round) % seeds.size()], rng);
      std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
      try {
        fit::ReadDataFile(file.string());
        ++taken;
      } catch (const UsageError&) {  // its documented refusal: PATH:LINE: RULE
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

// A formula read is one the printer writes back to a text that reads to the
// same canonical text, and that evaluates over a few rows.
TEST(Fuzz, RequirementReaderTakesOrRefusesEveryMutant) {
  std::mt19937_64 rng(kSeed + 3);
  std::vector<std::string> seeds;
  std::istringstream lines(ReadCorpus("requirements.txt"));
  for (std::string line; std::getline(lines, line);) seeds.push_back(line);
  ASSERT_FALSE(seeds.empty());
  requirements::Signals signals({0, 0.5, 1, 2, 3.5});
  for (const std::string& column : requirements::SignalNames())
    if (column != "e" && column.find("_deg") == std::string::npos) signals.Set(column, {1, -2, 0.5, 3, -0.25});
  int taken = 0;
  testing::WithinSeconds(kLimitS, "the requirement reader", [&] {
    for (int round = 0; round < kRounds; ++round) {
      // Every other round joins two seeds into a larger formula, and one in four
      // keeps that join unchanged (so that many formulas are read, printed and
      // evaluated); the others make one or two changes: a formula is short, and
      // most changes break it.
      std::string text = seeds[static_cast<size_t>(round) % seeds.size()];
      if (round % 2 == 1) {
        const char* joins[] = {" and ", " or ", " implies ", " until[0,1] "};
        text = "(" + text + ")" + joins[rng() % 4] + "(" + seeds[rng() % seeds.size()] + ")";
      }
      if (round % 4 != 1) text = Mutant(text, rng, kFormulaTokens, 2);
      std::string canonical;
      try {
        const requirements::Formula formula = requirements::ParseRequirement("fuzz", text);
        canonical = requirements::CanonicalText(formula);
        requirements::Robustness(formula, signals);
        ++taken;
      } catch (const std::invalid_argument&) {
        continue;
      }
      std::string again;
      EXPECT_NO_THROW(again = requirements::CanonicalText(requirements::ParseRequirement("fuzz", canonical))) << text;
      EXPECT_EQ(again, canonical) << text;
    }
    return 0;
  });
  EXPECT_GT(taken, kRounds / 4);  // the unchanged joins (a quarter of the rounds) and some mutants
}

}  // namespace
}  // namespace tra
