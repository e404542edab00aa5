// SPDX-License-Identifier: MIT
#include "grainflow/tracking/velocity.hpp"

#include "grainflow/core/velocity.hpp"


namespace grainflow::tracking {

VelocityParams read_velocity_params(const ConfigDocument& doc) {
  VelocityParams p;
  auto b = doc.block("velocity");
  b.get("frame_span", p.frame_span, 1, 1e6);
  if (p.frame_span < 1) b.fail("frame_span", "must be >= 1 (frames; the paper uses 15)");
  b.finish();
  return p;
}

void compute_velocities(TrackTable& table, const VelocityParams& params) {
  compute_track_velocities(table, params.frame_span);
}

std::pair<double, double> to_physical_mm_s(double u_px_frame, double v_px_frame, const CameraParams& camera) {
  const double scale = camera.pixel_size_mm * camera.fps;
  return {u_px_frame * scale, -v_px_frame * scale};
}

}  // namespace grainflow::tracking
