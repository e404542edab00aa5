// SPDX-License-Identifier: MIT
// libFuzzer target: the trackpy CSV reader on arbitrary bytes.
#include "fuzz_input.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/tracks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)grainflow::read_tracks_csv(grainflow::fuzz::input_file(data, size, "tracks.csv"));
  } catch (const grainflow::InputError&) {
  }
  return 0;
}
