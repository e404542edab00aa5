// SPDX-License-Identifier: MIT
// libFuzzer target: the tracks.h5 reader on arbitrary bytes (through a file, as the CLI reads it). libhdf5
// itself is not instrumented; a crash inside it still stops the run.
#include "fuzz_h5.hpp"
#include "fuzz_input.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/tracks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  grainflow::fuzz::prepare_hdf5_reader();
  try {
    (void)grainflow::read_tracks_h5(grainflow::fuzz::input_file(data, size, "tracks.h5"));
  } catch (const grainflow::InputError&) {
  }
  return 0;
}
