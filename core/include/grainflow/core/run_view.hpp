// SPDX-License-Identifier: MIT
#pragma once
// What a run directory says about its punch-frame images (docs/compare.md): where the punch is (run.yaml, written
// by render and the synthetic sequences, read by compare) and the streak composite of its frames (made by
// render, drawn into compare's report). In core because the module that makes each and the one that reads it
// both need the one type.
#include <cstdint>
#include <vector>

namespace grainflow {

/// Where the punch is in one side's punch-frame images and when indentation started.
struct ViewGeometry {
  double origin_x_px = 0.0;           ///< image column of the midpoint of the punch's bottom face
  double origin_y_px = 0.0;           ///< image row of that point
  double start_penetration_mm = 0.0;  ///< punch penetration Y at frame 0
};

/// Physical punch-frame position (mm; x along the punch width, y upwards, origin at the midpoint of the punch's
/// bottom face) of image point (x_px, y_px) at `pixel_size_mm`.
inline void image_to_mm(const ViewGeometry& view, double pixel_size_mm, double x_px, double y_px, double& x_mm,
                        double& y_mm) {
  x_mm = (x_px - view.origin_x_px) * pixel_size_mm;
  y_mm = (view.origin_y_px - y_px) * pixel_size_mm;
}

/// The per-pixel maximum of a run's first frames (bright balls trace their pathlines: the paper's streaklines),
/// 8-bit grey, row-major. Empty (frames = 0) when the run has no readable frames.
struct StreakComposite {
  int width_px = 0, height_px = 0;
  int frames = 0;                  ///< frames stacked
  std::vector<std::uint8_t> grey;  ///< width_px · height_px values
  bool empty() const { return frames == 0; }
};

}  // namespace grainflow
