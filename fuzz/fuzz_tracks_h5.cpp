// SPDX-License-Identifier: MIT
// libFuzzer target: the tracks.h5 reader on arbitrary bytes (through a file, as the CLI reads it). libhdf5
// itself is not instrumented; a crash inside it still stops the run.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/h5.hpp"
#include "grainflow/core/tracks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/grainflow_fuzz_h5_" + std::to_string(getpid()) + ".h5";
  grainflow::h5::silence_errors();
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)grainflow::read_tracks_h5(path);
  } catch (const grainflow::InputError&) {
  }
  return 0;
}
