// SPDX-License-Identifier: MIT
#pragma once
// The one place where render reaches sim.h5: nscd's reader, until the reader moves to core (issue 13). When it
// does, the include and the namespace below are the only lines to change.
#include "grainflow/nscd/sim_file.hpp"

namespace grainflow::render::detail {

namespace sim = grainflow::nscd;

}  // namespace grainflow::render::detail
