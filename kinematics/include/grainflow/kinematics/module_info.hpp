// SPDX-License-Identifier: MIT
#pragma once

namespace grainflow::kinematics {
/// The module's name, for diagnostics.
const char* module_name();
}  // namespace grainflow::kinematics
