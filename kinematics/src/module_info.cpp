// SPDX-License-Identifier: MIT
#include "grainflow/kinematics/module_info.hpp"

namespace grainflow::kinematics {
const char* module_name() { return "kinematics"; }
}  // namespace grainflow::kinematics
