// SPDX-License-Identifier: MIT
#pragma once
// Numeric constants every module uses, defined once.
#include <limits>

namespace grainflow {

/// Quiet NaN: "no value" in the tables and fields (a velocity where a track is too short, a grid cell without
/// material, a metric a run cannot give). Readers and metrics test it with std::isnan.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace grainflow
