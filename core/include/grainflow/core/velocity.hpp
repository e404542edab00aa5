// SPDX-License-Identifier: MIT
#pragma once
// Velocities of tracked particles from their positions (paper Sec. 2.2): a pure function on TrackTable, in core so
// that stages that must not link OpenCV (kinematics) can use it for tracks without velocities (trackpy CSV).
#include <utility>

#include "grainflow/core/config.hpp"
#include "grainflow/core/params.hpp"
#include "grainflow/core/tracks.hpp"

namespace grainflow {

/// YAML block `velocity` (the track and kinematics stages read it alike).
struct VelocityParams {
  int frame_span = 15;  ///< frames between the two positions differenced (paper: 15); ≥ 1
};

/// Read block `velocity`; rejects frame_span < 1, naming the key.
VelocityParams read_velocity_params(const ConfigDocument& doc);

/// A velocity in px/frame (image axes: y downwards) to mm/s in the paper's physical axes (y upwards):
/// u_mm_s = u · pixel_size_mm · fps, v_mm_s = −v · pixel_size_mm · fps.
std::pair<double, double> to_physical_mm_s(double u_px_frame, double v_px_frame, const CameraParams& camera);

/// Fill `table.u`, `table.v` (px/frame) for every row: u(f) = (x(b) − x(a)) / (b − a) over the window
/// [a, b] = [f − ⌊s/2⌋, f + ⌈s/2⌉] of s = frame_span frames (≥ 1). Near the ends of a track the window slides to
/// stay inside it; at memory gaps the nearest frame of the track inside the window is used and the elapsed
/// frames counted exactly. NaN for unlinked rows (particle −1) and tracks spanning fewer than frame_span frames.
/// Rows may be in any order; the table is not reordered.
void compute_track_velocities(TrackTable& table, int frame_span);

}  // namespace grainflow
