// SPDX-License-Identifier: MIT
// libFuzzer target: the fields.h5 reader (kinematics output, compare/render input) on arbitrary bytes.
#include "fuzz_h5.hpp"
#include "fuzz_input.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/kinematics/fields_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  grainflow::fuzz::prepare_hdf5_reader();
  try {
    const grainflow::kinematics::Fields f =
        grainflow::kinematics::read_fields_h5(grainflow::fuzz::input_file(data, size, "fields.h5"));
    f.particles.check_consistent();
  } catch (const grainflow::InputError&) {
  }
  return 0;
}
