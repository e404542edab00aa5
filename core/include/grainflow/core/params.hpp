// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/core/paper.hpp"

namespace grainflow {

/// YAML block `camera`.
struct CameraParams {
  double pixel_size_mm = paper::kPixelSizeMm;  ///< object-space size of one pixel (paper: 60 µm/px)
  double fps = paper::kFps;                    ///< frames per second of the recording
};

/// `punch.align`: how frames are brought into the punch's frame of reference (tracking/align.hpp).
enum class PunchAlign {
  none,           ///< `none`: the frames are in the punch frame already
  shift,          ///< `shift`: shifted by the punch's known travel (speed_mm_s)
  template_match  ///< `template`: shifted by the punch's position found by template matching
};

/// The recording camera of a simulation: the scenario's block `camera` (docs/nscd.md, "Camera model"), stored
/// with the scenario in sim.h5, where `grainflow render` reads it (render/camera.hpp builds the model from it).
/// Paper: 60 µm/px over 120 × 50 mm. In core because nscd (the scenario) and render (the images) both read it.
/// Which frame the camera films in.
enum class CameraFrame : std::uint8_t {
  lab,    ///< the box stands still in the image
  punch,  ///< the punch stands still in the image (y' = y − y_p(t))
};

/// Which spheres a camera sees.
enum class CameraView : std::uint8_t {
  glass,  ///< spheres against the glass: centre z ≤ one diameter (the first layer)
  slab,   ///< spheres with centre in |z − slab_center_mm| ≤ slab_thickness_mm / 2 (a mid-plane cut, as in the
          ///< paper's 3D analyses)
};

struct CameraSpec {
  double pixel_size_mm = paper::kPixelSizeMm;  ///< object-space pixel size
  double fps = paper::kFps;                    ///< frames per second of the recording; render also takes
                                               ///< 0 = one image per sim.h5 frame (the file's own rate)
  /// width (x) and height (y) of the image
  std::vector<double> field_of_view_mm = {paper::kFieldWidthMm, paper::kFieldHeightMm};
  std::vector<double> center_mm = {0, -20};  ///< physical (x, y) at the image centre
  CameraFrame frame = CameraFrame::lab;      ///< YAML `frame`: lab | punch
  CameraView view = CameraView::glass;       ///< YAML `view`: glass | slab
  double slab_center_mm = 12.5;              ///< z of the slab centre (view: slab)
  double slab_thickness_mm = 1.0;            ///< slab thickness along z (view: slab)
};

/// Whether a camera block may ask for sim.h5's own frame rate (`fps: 0`): a render config may, a scenario
/// (which describes a real recording) may not.
enum class CameraRate { recording_only, file_rate_allowed };

/// Read the keys of block `camera` that `doc` sets over `spec` (absent keys keep their value in `spec`), with
/// range checks; ConfigError naming the key. The scenario reads it over the defaults, a render config over the
/// scenario's camera stored in sim.h5: one reader for the one camera.
void read_camera_spec(const ConfigDocument& doc, CameraSpec& spec, CameraRate rate);

/// YAML block `punch`.
struct PunchParams {
  double speed_mm_s = paper::kPunchSpeedMmS;  ///< punch speed v_p (paper: 0.02, 0.2, 2.0 mm/s)
  double width_mm = paper::kPunchWidthMm;     ///< punch width 2D (paper: 35 mm); plots use x/D with D = width_mm / 2
  PunchAlign align = PunchAlign::none;        ///< how frames are brought into the punch frame
};

/// The blocks of the measurement chain's config file (design.md): one file serves `track` and `kinematics`,
/// so each of them accepts every block of the chain and reads the ones it needs.
const std::vector<std::string>& pipeline_config_blocks();

/// Read block `camera` (defaults for absent keys); validates ranges.
CameraParams read_camera(const ConfigDocument& doc);
/// Read block `punch` (defaults for absent keys); validates ranges.
PunchParams read_punch(const ConfigDocument& doc);

}  // namespace grainflow
