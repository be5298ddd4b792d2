// Shared by the montecarlo tests: temporary folders, running `tra` in
// process and as a child process, reading the files a study writes.
#pragma once

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "support/cli_runner.hpp"
#include "support/process.hpp"

namespace tra::montecarlo::testing {

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline void WriteText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// A fresh folder for one test, removed at the end unless the test failed.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = ::testing::TempDir() + "/tra_mc_" + info->test_suite_name() + "_" + info->name() + "_" +
            std::to_string(::getpid());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(path_);
  }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// `tra ARGS` in this process.
using Outcome = tra::testing::CliOutcome;
using tra::testing::Tra;

using tra::testing::Spawn;
using tra::testing::Wait;

/// summary.json without its "performance" part, the only part that depends
/// on the machine, the threads and the ranks.
inline std::string SummaryWithoutPerformance(const std::string& dir) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(ReadText(dir + "/summary.json"));
  j.erase("performance");
  return j.dump(1);
}

/// runs.csv as rows of fields (the message field is last and may be quoted;
/// these tests only read the fields before it).
inline std::vector<std::vector<std::string>> CsvRows(const std::string& path, std::vector<std::string>* header = nullptr) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(ReadText(path));
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        fields.push_back(field);
        field.clear();
      } else {
        field += c;
      }
    }
    fields.push_back(field);
    if (first) {
      if (header) *header = fields;
      first = false;
    } else {
      rows.push_back(fields);
    }
  }
  return rows;
}

inline size_t Column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

/// Six inputs of every kind (continuous and choices), short runs.
inline const char* kSixInputStudy =
    "[sim]\n"
    "t_end = 0.4\n"
    "\n"
    "[mc]\n"
    "runs = 30\n"
    "seed = 3\n"
    "fail_if = rmse_deg > 3.6, max_abs_phi_deg > 10.05\n"
    "\n"
    "[uncertain]\n"
    "mass.m = uniform(2, 4)\n"
    "mass.l_init = normal(-0.1, 0.08)\n"
    "mass.mu_k = truncnormal(0.06, 0.02, 0.02, 0.08)\n"
    "sensor.noise_std_deg = lognormal(-2.2, 0.3)\n"
    "mass.friction = choice(coulomb, paper)\n"
    "actuator.u_max = choice(20, 30)\n";

/// A study where some runs lose control (a heavy mass far out, a weak
/// actuator) and some parameters are refused (J_m <= 0): both are failures.
inline const char* kLossOfControlStudy =
    "[sim]\n"
    "t_end = 1.5\n"
    "\n"
    "[mc]\n"
    "runs = 40\n"
    "seed = 5\n"
    "fail_if = max_abs_phi_deg > 30, rmse_deg > 8\n"
    "\n"
    "[uncertain]\n"
    "mass.l_init = uniform(-0.5, 0.5)\n"
    "mass.m = uniform(1, 8)\n"
    "actuator.u_max = uniform(5, 40)\n"
    "mass.J_m = normal(1.25, 0.6)\n";

}  // namespace tra::montecarlo::testing
