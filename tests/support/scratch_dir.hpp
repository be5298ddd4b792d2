// A test fixture with a folder of its own: a fresh, uniquely named folder
// under the system's temporary directory for each test, removed afterwards.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <system_error>

namespace tra::testing {

class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (int attempt = 0;; ++attempt) {
      dir_ = std::filesystem::temp_directory_path() /
             ("tra-test-" + name + "-" + std::to_string(rd()) + std::to_string(rd()));
      if (std::filesystem::create_directory(dir_)) break;
      ASSERT_LT(attempt, 100) << "cannot create a temporary folder";
    }
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  /// Writes `text` byte for byte to DIR/name and returns the path.
  std::string Write(const std::string& name, const std::string& text) const {
    const std::filesystem::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary);
    out << text;
    return path.string();
  }

  /// The bytes of the file at `path` ("" when it cannot be read).
  static std::string Read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
  }

  std::filesystem::path dir_;
};

}  // namespace tra::testing
