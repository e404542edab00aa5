// SPDX-License-Identifier: MIT
#pragma once
// A fresh path under /tmp for one test's files, per test process.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace grainflow::test {

inline std::filesystem::path scratch(const std::string& name) {
  std::filesystem::path p = std::filesystem::temp_directory_path() / ("gf_test_" + std::to_string(getpid())) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p.parent_path());
  return p;
}

}  // namespace grainflow::test
