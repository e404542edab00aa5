// SPDX-License-Identifier: MIT
#pragma once
#include "grainflow/core/paper.hpp"
// The camera model: which simulated spheres a camera sees and where they project in its image. Pure geometry;
// `grainflow render` draws the result with tracking's synthetic-image generator.
//
// The camera looks along +z through the glass (z = 0) and is far away compared with the field of view, so the
// projection is orthographic (a telecentric view): a sphere of radius r at (x, y) appears as a disc of radius
// r / pixel_size at
//     x_px = (W − 1)/2 + (x − centre_x) / pixel_size,   y_px = (H − 1)/2 − (y' − centre_y) / pixel_size,
// with W × H the image size in pixels, image coordinates as trackpy (x = column, y = row downwards, origin at
// the centre of pixel (0,0)), and y' = y in the lab frame or y' = y − y_p(t) in the punch frame (the punch then
// stands still in the image, its bottom face y' = 0 on row (H − 1)/2 + centre_y / pixel_size).
#include <cstddef>
#include <string>
#include <vector>

#include "grainflow/core/params.hpp"

namespace grainflow::render {

using grainflow::CameraView;  // which spheres are visible (core/params.hpp); glass: centre z ≤ glass_depth_mm

struct CameraModel {
  double pixel_size_mm = paper::kPixelSizeMm;  ///< object-space size of one pixel (paper: 60 µm/px)
  int width_px = 2000;                         ///< image width (paper: 120 mm / 0.06 = 2000)
  int height_px = 833;                         ///< image height (paper: 50 mm / 0.06 ≈ 833)
  double centre_x_mm = 0;                      ///< physical x at the image centre
  double centre_y_mm = -20;                    ///< physical y' (lab or punch frame) at the image centre
  bool punch_frame = false;                    ///< true: y' = y − y_p(t), the punch stationary in the image
  CameraView view = CameraView::glass;
  double glass_depth_mm = 1.0;     ///< view glass: largest centre depth still visible
  double slab_centre_mm = 12.5;    ///< view slab
  double slab_thickness_mm = 1.0;  ///< view slab
};

/// The camera of a scenario's `camera` block; the image size is the field of view over the pixel size
/// (rounded to whole pixels). `glass_depth_mm`: the deepest visible centre of view glass, mm (one diameter, the
/// largest sphere's for a polydisperse bed, so that the whole first layer shows).
CameraModel camera_model(const CameraSpec& spec, double glass_depth_mm);

/// One sphere as the camera sees it.
struct VisibleSphere {
  std::size_t id = 0;    ///< particle index in sim.h5
  double x_px = 0;       ///< image column of the centre
  double y_px = 0;       ///< image row of the centre (downwards)
  double radius_px = 0;  ///< r / pixel_size
  double depth_mm = 0;   ///< centre's distance behind the glass, z
};

/// Spheres of one frame the camera sees whose disc overlaps the image, sorted by decreasing depth (draw in this
/// order so that nearer spheres cover farther ones), ties by id. `position_mm`: 3N centres, xyz interleaved
/// (sim.h5's coordinates); `punch_bottom_y_mm`: y_p of the frame (used in the punch frame); `radius_mm`: one
/// entry per particle. Throws InputError naming `step` if the positions and radii disagree in size.
std::vector<VisibleSphere> project_visible(const CameraModel& camera, const std::vector<double>& position_mm,
                                           double punch_bottom_y_mm, const std::vector<double>& radius_mm,
                                           long long step = 0);

}  // namespace grainflow::render
