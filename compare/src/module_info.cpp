// SPDX-License-Identifier: MIT
#include "grainflow/compare/module_info.hpp"

namespace grainflow::compare {
const char* module_name() { return "compare"; }
}  // namespace grainflow::compare
