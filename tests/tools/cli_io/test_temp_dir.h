// SPDX-License-Identifier: BSD-3-Clause
// test_temp_dir.h - for the tests that run the quad-* tools as processes: a directory of this
// test process's own (ctest runs the cases of one binary in parallel processes), removed when
// the tests end.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace test_tools {

struct RemoveTempDir : ::testing::Environment {
  explicit RemoveTempDir(std::string d) : dir(std::move(d)) {}
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string dir;
};

// "<gtest temp>/<prefix><pid>/"; the first call's prefix names it.
inline const std::string& temp_dir(const char* prefix) {
  static const std::string dir = [prefix] {
    std::string d = std::string(::testing::TempDir()) + prefix + std::to_string(getpid()) + "/";
    std::filesystem::create_directories(d);
    ::testing::AddGlobalTestEnvironment(new RemoveTempDir(d));
    return d;
  }();
  return dir;
}

}  // namespace test_tools
