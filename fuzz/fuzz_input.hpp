// SPDX-License-Identifier: MIT
#pragma once
// The readers take paths, as the CLI does: each fuzz input is written to one file per process, reused.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace grainflow::fuzz {

/// Writes `data` to `<tmp>/grainflow_fuzz_<pid>/<name>` and returns that path.
inline std::filesystem::path input_file(const std::uint8_t* data, std::size_t size, const std::string& name) {
  // Removed when the run ends (libFuzzer exits through exit()), so that long runs leave no folder per run.
  struct Folder {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("grainflow_fuzz_" + std::to_string(getpid()));
    Folder() { std::filesystem::create_directories(path); }
    ~Folder() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Folder folder;
  const std::filesystem::path& dir = folder.path;
  const std::filesystem::path path = dir / name;
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace grainflow::fuzz
