// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"

namespace grainflow {

/// YAML block `camera`.
struct CameraParams {
  double pixel_size_mm = 0.06;  ///< object-space size of one pixel (paper: 60 µm/px)
  double fps = 50.0;            ///< frames per second of the recording
};

/// `punch.align`: how frames are brought into the punch's frame of reference (tracking/align.hpp).
enum class PunchAlign {
  none,           ///< `none`: the frames are in the punch frame already
  shift,          ///< `shift`: shifted by the punch's known travel (speed_mm_s)
  template_match  ///< `template`: shifted by the punch's position found by template matching
};

/// YAML block `punch`.
struct PunchParams {
  double speed_mm_s = 0.2;              ///< punch speed v_p (paper: 0.02, 0.2, 2.0 mm/s)
  double width_mm = 35.0;               ///< punch width 2D (paper: 35 mm); plots use x/D with D = width_mm / 2
  PunchAlign align = PunchAlign::none;  ///< how frames are brought into the punch frame
};

/// The blocks of the measurement chain's config file (design.md): one file serves `track` and `kinematics`,
/// so each of them accepts every block of the chain and reads the ones it needs.
const std::vector<std::string>& pipeline_config_blocks();

/// Read block `camera` (defaults for absent keys); validates ranges.
CameraParams read_camera(const ConfigDocument& doc);
/// Read block `punch` (defaults for absent keys); validates ranges.
PunchParams read_punch(const ConfigDocument& doc);

}  // namespace grainflow
