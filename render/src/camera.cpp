// SPDX-License-Identifier: MIT
#include "grainflow/render/camera.hpp"

#include <algorithm>
#include <cmath>

#include "grainflow/core/errors.hpp"

namespace grainflow::render {

CameraModel camera_model(const CameraSpec& spec, double glass_depth_mm) {
  CameraModel c;
  c.pixel_size_mm = spec.pixel_size_mm;
  c.width_px = static_cast<int>(std::lround(spec.field_of_view_mm.at(0) / spec.pixel_size_mm));
  c.height_px = static_cast<int>(std::lround(spec.field_of_view_mm.at(1) / spec.pixel_size_mm));
  c.centre_x_mm = spec.center_mm.at(0);
  c.centre_y_mm = spec.center_mm.at(1);
  c.punch_frame = spec.frame == CameraFrame::punch;
  c.view = spec.view;
  c.glass_depth_mm = glass_depth_mm;
  c.slab_centre_mm = spec.slab_center_mm;
  c.slab_thickness_mm = spec.slab_thickness_mm;
  return c;
}

std::vector<VisibleSphere> project_visible(const CameraModel& cam, const std::vector<double>& position_mm,
                                           double punch_bottom_y_mm, const std::vector<double>& radius_mm,
                                           long long step) {
  const std::size_t n = radius_mm.size();
  if (position_mm.size() != 3 * n)
    throw InputError("camera model: the frame at step " + std::to_string(step) + " has " +
                     std::to_string(position_mm.size() / 3) + " positions but " + std::to_string(n) +
                     " radii were given");
  if (!(cam.pixel_size_mm > 0) || cam.width_px <= 0 || cam.height_px <= 0)
    throw InputError("camera model: pixel_size_mm and the image size must be > 0");
  const double cx = 0.5 * (cam.width_px - 1), cy = 0.5 * (cam.height_px - 1);
  const double y_shift = cam.punch_frame ? punch_bottom_y_mm : 0.0;
  const double half_slab = 0.5 * cam.slab_thickness_mm;
  std::vector<VisibleSphere> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = position_mm[3 * i], y = position_mm[3 * i + 1], z = position_mm[3 * i + 2];
    const bool seen =
        cam.view == CameraView::glass ? z <= cam.glass_depth_mm : std::abs(z - cam.slab_centre_mm) <= half_slab;
    if (!seen) continue;
    VisibleSphere s;
    s.id = i;
    s.x_px = cx + (x - cam.centre_x_mm) / cam.pixel_size_mm;
    s.y_px = cy - (y - y_shift - cam.centre_y_mm) / cam.pixel_size_mm;
    s.radius_px = radius_mm[i] / cam.pixel_size_mm;
    s.depth_mm = z;
    // Keep discs that overlap the image [−0.5, W − 0.5] × [−0.5, H − 0.5] (pixel edges).
    if (s.x_px + s.radius_px < -0.5 || s.x_px - s.radius_px > cam.width_px - 0.5 || s.y_px + s.radius_px < -0.5 ||
        s.y_px - s.radius_px > cam.height_px - 0.5)
      continue;
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const VisibleSphere& a, const VisibleSphere& b) {
    return a.depth_mm != b.depth_mm ? a.depth_mm > b.depth_mm : a.id < b.id;
  });
  return out;
}

}  // namespace grainflow::render
