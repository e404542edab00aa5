// SPDX-License-Identifier: MIT
#pragma once
// What every HDF5 reader's fuzz target does before each input.
#include "grainflow/core/internal/h5.hpp"

namespace grainflow::fuzz {

/// libhdf5 prints nothing, and a probe may use 50 ms of CPU, against about 5 ms for these inputs (64 kB at
/// most) when libhdf5 does not loop: the loops that ran to the CLI's 0.27 s bound were 85 % of an input's time
/// (docs/BENCHMARKS.md, "Fuzzing"). The recheck of a success from a worker that has been through libhdf5's
/// error paths stays on: without it, a dirty worker accepted a file on which a fresh libhdf5 crashes, and the
/// harness reported that crash, which the CLI never meets (it rejects the file with exit 2).
inline void prepare_hdf5_reader() {
  h5::silence_errors();
  h5::set_validation_policy({.probe_cpu_s = 0.05});
}

}  // namespace grainflow::fuzz
