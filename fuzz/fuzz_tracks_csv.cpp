// SPDX-License-Identifier: MIT
// libFuzzer target: the trackpy-CSV reader (through a file, as the CLI reads it).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/tracks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/grainflow_fuzz_csv_" + std::to_string(getpid()) + ".csv";
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)grainflow::read_tracks_csv(path);
  } catch (const grainflow::InputError&) {
  }
  return 0;
}
