// SPDX-License-Identifier: MIT
#pragma once
// Velocities of tracked particles from their positions (paper Sec. 2.2): a pure function on TrackTable, in core so
// that stages that must not link OpenCV (kinematics) can use it for tracks without velocities (trackpy CSV).
#include "grainflow/core/tracks.hpp"

namespace grainflow {

/// Fill `table.u`, `table.v` (px/frame) for every row: u(f) = (x(b) − x(a)) / (b − a) over the window
/// [a, b] = [f − ⌊s/2⌋, f + ⌈s/2⌉] of s = frame_span frames (≥ 1). Near the ends of a track the window slides to
/// stay inside it; at memory gaps the nearest frame of the track inside the window is used and the elapsed
/// frames counted exactly. NaN for unlinked rows (particle −1) and tracks spanning fewer than frame_span frames.
/// Rows may be in any order; the table is not reordered.
void compute_track_velocities(TrackTable& table, int frame_span);

}  // namespace grainflow
