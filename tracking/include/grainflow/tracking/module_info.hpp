// SPDX-License-Identifier: MIT
#pragma once

namespace grainflow::tracking {
/// The module's name, for diagnostics.
const char* module_name();
}  // namespace grainflow::tracking
