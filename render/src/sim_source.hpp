// SPDX-License-Identifier: MIT
#pragma once
// The one place where render reaches sim.h5: core's reader.
#include "grainflow/core/sim_file.hpp"

namespace grainflow::render::detail {

namespace sim = grainflow;

}  // namespace grainflow::render::detail
