// SPDX-License-Identifier: MIT
#pragma once

namespace grainflow::compare {
/// The module's name, for diagnostics.
const char* module_name();
}  // namespace grainflow::compare
