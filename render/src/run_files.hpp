// SPDX-License-Identifier: MIT
#pragma once
#include "grainflow/core/paper.hpp"
// The small YAML files of a run directory (docs/compare.md): run.yaml (where the punch is in the images, for
// `compare`) and track.yaml (a tracking config matching the frames). Private to render (compare reads run.yaml:
// compare/src/inputs.cpp).
#include <filesystem>
#include <string>

namespace grainflow::render::detail {

struct RunFileInfo {
  std::string label;
  std::string comment;  ///< first line, after "# "
  double origin_x_px = 0.0, origin_y_px = 0.0;
  double start_penetration_mm = 0.0;
  double pixel_size_mm = paper::kPixelSizeMm, fps = paper::kFps;
  double punch_speed_mm_s = paper::kPunchSpeedMmS, punch_width_mm = paper::kPunchWidthMm;
  double friction = 0.0;  ///< 0 = unknown
  double ball_diameter_px = 16.7;
  std::string frames_dir;  ///< run.yaml `frames`: empty = DIR/frames
  std::string sim_h5;      ///< run.yaml `sim_h5`: the simulation rendered (absolute); empty = none
};

/// Write DIR/run.yaml and DIR/track.yaml; throws InputError if they cannot be written.
void write_run_files(const std::filesystem::path& dir, const RunFileInfo& info);

}  // namespace grainflow::render::detail
