// SPDX-License-Identifier: MIT
#pragma once
// What every HDF5 reader's fuzz target does before each input.
#include "grainflow/core/h5.hpp"

namespace grainflow::fuzz {

/// libhdf5 prints nothing, and a success from a worker that has been through libhdf5's error paths is not
/// asked again of a fresh worker: this process then reads every file any worker accepted (a superset of what
/// the CLI reads), and each input costs a fifth of the CPU (docs/BENCHMARKS.md, "Fuzzing").
inline void prepare_hdf5_reader() {
  h5::silence_errors();
  h5::set_recheck_after_errors(false);
}

}  // namespace grainflow::fuzz
