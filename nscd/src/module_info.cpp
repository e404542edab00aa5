// SPDX-License-Identifier: MIT
#include "grainflow/nscd/module_info.hpp"

namespace grainflow::nscd {
const char* module_name() { return "nscd"; }
}  // namespace grainflow::nscd
