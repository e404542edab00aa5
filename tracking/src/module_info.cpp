// SPDX-License-Identifier: MIT
#include "grainflow/tracking/module_info.hpp"

namespace grainflow::tracking {
const char* module_name() { return "tracking"; }
}  // namespace grainflow::tracking
