// SPDX-License-Identifier: MIT
#pragma once
// Velocities of tracked particles (paper, Sec. 2.2): displacement over `frame_span` frames divided by the time.
#include <utility>

#include "grainflow/core/config.hpp"
#include "grainflow/core/params.hpp"
#include "grainflow/core/tracks.hpp"

namespace grainflow::tracking {

/// YAML block `velocity`.
struct VelocityParams {
  int frame_span = 15;  ///< frames between the two positions differenced (paper: 15); ≥ 1
};

/// Read block `velocity`; rejects frame_span < 1.
VelocityParams read_velocity_params(const ConfigDocument& doc);

/// Fill `table.u`, `table.v` (px/frame) for every row: u(f) = (x(b) − x(a)) / (b − a), over the window
/// [a, b] = [f − ⌊s/2⌋, f + ⌈s/2⌉] of s = frame_span frames, centred on f (for odd s the window's centre is half
/// a frame after f). Near the ends of a track the window slides to stay inside it (so the first and last rows
/// of a track use one-sided windows of the same length). If the track misses a frame at a window end (memory
/// gaps), the nearest frame of the track inside the window is used and the elapsed frames counted exactly.
/// NaN where undefined: unlinked rows (particle −1) and tracks spanning fewer than frame_span frames.
/// Rows may be in any order; the table is not reordered.
void compute_velocities(TrackTable& table, const VelocityParams& params);

/// A velocity in px/frame (image axes: y downwards) to mm/s in the paper's physical axes (y upwards):
/// u_mm_s = u · pixel_size_mm · fps, v_mm_s = −v · pixel_size_mm · fps.
std::pair<double, double> to_physical_mm_s(double u_px_frame, double v_px_frame, const CameraParams& camera);

}  // namespace grainflow::tracking
