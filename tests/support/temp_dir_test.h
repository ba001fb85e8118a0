#pragma once
// A GoogleTest fixture with a fresh temporary folder per test, removed afterwards:
// /tmp/velopose_<prefix>_<pid>_<test name>/.
#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace velopose::testing {

class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(const std::string& prefix) : prefix_(prefix) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("velopose_" + prefix_ + "_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace velopose::testing
