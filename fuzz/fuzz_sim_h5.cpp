// SPDX-License-Identifier: MIT
// libFuzzer target: the sim.h5 readers (frames as render and compare read them, the restart state as
// simulate --restart reads it, the solver records as the report reads them) on arbitrary bytes.
#include "fuzz_h5.hpp"
#include "fuzz_input.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/sim_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace grainflow;
  grainflow::fuzz::prepare_hdf5_reader();
  const auto path = grainflow::fuzz::input_file(data, size, "sim.h5");
  try {
    const SimReader reader(path);
    if (reader.frame_count() > 0) {
      (void)reader.frame(0);
      (void)reader.frame(reader.frame_count() - 1);
    }
  } catch (const grainflow::InputError&) {
  }
  try {
    (void)read_restart_state(path);
  } catch (const grainflow::InputError&) {
  }
  try {
    (void)read_solver_records(path);
  } catch (const grainflow::InputError&) {
  }
  return 0;
}
