// SPDX-License-Identifier: MIT
#pragma once
// `grainflow render`: the frames a camera would have recorded of a simulation. Joins the camera model
// (camera.hpp: which spheres are seen, where they project) with tracking's synthetic-image generator (how a steel
// ball looks), so rendered frames and the tracking tests' frames come from one drawing code. The camera is the
// scenario's block `camera`, stored in sim.h5 (`sim_camera`); a render config's own `camera` block sets keys over it.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/core/params.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/tracking/image.hpp"
#include "grainflow/tracking/synthetic.hpp"

namespace grainflow::render {

/// File format of the rendered frames.
enum class FrameFormat { png, tiff };

/// What to render: the camera (the scenario's block `camera`, keys of a render config's `camera` block over it)
/// and the look of the balls (block `render`).
struct RenderParams {
  /// The recording camera. `camera.fps` 0 = one image per sim.h5 frame (the file's own rate); view glass shows
  /// the centres within one (largest) sphere diameter of the glass.
  CameraSpec camera;
  FrameFormat format = FrameFormat::png;  ///< `render.format`: png | tiff
  tracking::BallLook look;                ///< `render.look:` light [x, y], highlight, highlight_sigma, ball,
                                          ///< rim_darkening, background, vignetting
  tracking::SensorParams sensor;          ///< `render.look:` noise, bit_depth (8 | 16), blur_px
  long seed = 1;                          ///< `render.seed`: sensor noise (std::mt19937_64)
};

/// The camera of the scenario that made `sim_h5` (its block `camera`, as stored in the file; the scenario's
/// defaults where the block or the scenario is absent). Throws InputError naming the file.
CameraSpec sim_camera(const std::filesystem::path& sim_h5);

/// Read a render config: block `camera` (the scenario's keys, docs/nscd.md; each key given replaces the one of
/// `scenario_camera`, and `fps: 0` asks for sim.h5's own frame rate) and block `render` (format, seed, look).
/// Validates ranges (ConfigError naming the key).
RenderParams read_render_params(const ConfigDocument& doc, const CameraSpec& scenario_camera);

/// What `render_frames` wrote (or `render_images` drew).
struct RenderSummary {
  std::size_t frames = 0;  ///< frames of the sequence (drawn or not)
  double fps = 0.0;
  double mean_visible_spheres = 0.0;            ///< per drawn frame
  int width_px = 0, height_px = 0;              ///< image size
  double origin_x_px = 0.0, origin_y_px = 0.0;  ///< punch bottom-face midpoint in the images
  double start_penetration_mm = 0.0;
  double ball_diameter_px = 0.0;                                        ///< largest sphere's diameter in the images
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

/// Feature diameter (odd px) the tracker should use for balls of `ball_diameter_px`.
int tracking_diameter_px(double ball_diameter_px);

}  // namespace grainflow::render
