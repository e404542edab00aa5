// SPDX-License-Identifier: MIT
#pragma once
// `grainflow render`: the frames a camera would have recorded of a simulation. Joins nscd's camera model (which
// spheres are seen, where they project) with tracking's synthetic-image generator (how a steel ball looks), so
// rendered frames and the tracking tests' frames come from one drawing code.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/tracking/synthetic.hpp"
#include "grainflow/tracking/track.hpp"

namespace grainflow::compare {

/// YAML block `render` (with the sub-block `look`).
struct RenderParams {
  std::string view = "front";         ///< front: spheres within one diameter of the glass | midplane: a slab
  double slab_thickness_mm = 1.0;     ///< view midplane: slab thickness around z = T/2
  double pixel_size_mm = 0.06;        ///< object-space pixel size (paper: 60 µm/px)
  std::vector<double> field_of_view_mm = {120.0, 50.0};  ///< width (x), height (y) of the image
  std::vector<double> center_mm = {0.0, -20.0};          ///< (x, y') at the image centre, punch frame if set
  double fps = 0.0;                   ///< frames per second; 0 = one frame per sim.h5 frame (its own rate)
  bool punch_frame = true;            ///< the punch stands still in the images, as in the processed experiment
  std::string format = "png";         ///< png | tiff
  tracking::BallLook look;            ///< `look:` light [x, y], highlight, highlight_sigma, ball, rim_darkening,
                                      ///< background, vignetting
  tracking::SensorParams sensor;      ///< `look:` noise, bit_depth (8 | 16), blur_px
  long seed = 1;                      ///< sensor noise (std::mt19937_64)
};

/// Read block `render`; validates ranges (ConfigError naming the key).
RenderParams read_render_params(const ConfigDocument& doc);

/// What `render_frames` wrote (or `render_images` drew).
struct RenderSummary {
  std::size_t frames = 0;                       ///< frames of the sequence (drawn or not)
  double fps = 0.0;
  double mean_visible_spheres = 0.0;            ///< per drawn frame
  int width_px = 0, height_px = 0;              ///< image size
  double origin_x_px = 0.0, origin_y_px = 0.0;  ///< punch bottom-face midpoint in the images
  double start_penetration_mm = 0.0;
  double ball_diameter_px = 0.0;                ///< largest sphere's diameter in the images
  double punch_speed_mm_s = 0.0, punch_width_mm = 0.0, friction = 0.0;  ///< of the simulation
};

/// Where `render_images` hands its frames: `wanted(i)` (if set) says whether frame i of the sequence is drawn
/// at all; `take(i, time_s, image)` receives each drawn frame, in order.
struct RenderSink {
  std::function<bool(std::size_t index)> wanted;
  std::function<void(std::size_t index, double time_s, const tracking::Image& image)> take;
};

/// The frames `render_frames` writes, drawn in memory and handed to `sink` (intensities in [0, 1] before the
/// files' quantisation to look.bit_depth). Throws InputError on bad input.
RenderSummary render_images(const std::filesystem::path& sim_h5, const RenderParams& params, const RenderSink& sink,
                            const RunOptions& options);

/// Render sim.h5's indentation frames (from the last frame where the punch is still at y = 0) into the run
/// directory `out_dir`, atomically: frames/frame_NNNN.{png,tif}, run.yaml (view geometry for `compare`) and
/// track.yaml (a tracking config with the matching camera, punch and feature size:
/// `grainflow track DIR/frames -c DIR/track.yaml -o DIR/tracks.h5`). Positions are interpolated linearly in time
/// when `fps` asks for other times than the file's frames. Throws InputError on bad input.
RenderSummary render_frames(const std::filesystem::path& sim_h5, const RenderParams& params,
                            const std::filesystem::path& out_dir, const RunOptions& options);

/// Track `frames` with the tracking config `track_yaml` (e.g. a run directory's frames/ and track.yaml, as
/// `render_frames` writes them) into `tracks_h5`, atomically. The velocity span is the config's (paper: 15
/// frames) but at most a third of `frame_count`, so that a short run keeps velocities in its middle.
tracking::TrackSummary track_frames_into(const std::filesystem::path& frames, const std::filesystem::path& track_yaml,
                                         const std::filesystem::path& tracks_h5, std::size_t frame_count,
                                         const RunOptions& options);

/// Feature diameter (odd px) the tracker should use for balls of `ball_diameter_px`.
int tracking_diameter_px(double ball_diameter_px);

}  // namespace grainflow::compare
