// SPDX-License-Identifier: MIT
#include "grainflow/compare/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/nscd/camera.hpp"
#include "grainflow/nscd/sim_file.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "run_files.hpp"

namespace grainflow::compare {
namespace fs = std::filesystem;

RenderParams read_render_params(const ConfigDocument& doc) {
  RenderParams p;
  ConfigBlock b = doc.block("render");
  b.get_choice("view", p.view, {"front", "midplane"})
      .get("slab_thickness_mm", p.slab_thickness_mm, 1e-3, 1e5)
      .get("pixel_size_mm", p.pixel_size_mm, 1e-4, 1000)
      .get("field_of_view_mm", p.field_of_view_mm, 1e-3, 1e5)
      .get("center_mm", p.center_mm, -1e5, 1e5)
      .get("fps", p.fps, 0, 1e7)
      .get("punch_frame", p.punch_frame)
      .get_choice("format", p.format, {"png", "tiff"})
      .get("seed", p.seed, -9e18, 9e18);
  if (!(p.pixel_size_mm > 0.0)) b.fail("pixel_size_mm", "must be > 0 (paper: 0.06)");
  if (p.field_of_view_mm.size() != 2 || !(p.field_of_view_mm[0] > 0.0) || !(p.field_of_view_mm[1] > 0.0))
    b.fail("field_of_view_mm", "must be [width, height] in mm, both > 0 (paper: [120, 50])");
  if (p.center_mm.size() != 2) b.fail("center_mm", "must be [x, y] in mm");
  if (p.fps < 0.0) b.fail("fps", "must be ≥ 0 (0 = the rate of sim.h5's frames)");
  if (!(p.slab_thickness_mm > 0.0)) b.fail("slab_thickness_mm", "must be > 0");
  {
    ConfigBlock l = b.sub("look");
    std::vector<double> light = {p.look.light_dir_x, p.look.light_dir_y};
    l.get("light", light, -100, 100)
        .get("highlight", p.look.highlight_strength, 0, 10)
        .get("highlight_sigma", p.look.highlight_sigma, 1e-3, 10)
        .get("ball", p.look.base_grey, 0, 1)
        .get("rim_darkening", p.look.rim_darkening, 0, 1)
        .get("background", p.look.background_grey, 0, 1)
        .get("vignetting", p.look.vignetting, 0, 1)
        .get("noise", p.sensor.noise_sigma, 0, 1)
        .get("bit_depth", p.sensor.bit_depth, 8, 16)
        .get("blur_px", p.sensor.blur_sigma_px, 0, 100);
    if (light.size() != 2) l.fail("light", "must be [x, y], the light direction's image-plane part (0, 0 = on axis)");
    p.look.light_dir_x = light[0];
    p.look.light_dir_y = light[1];
    if (p.sensor.bit_depth != 8 && p.sensor.bit_depth != 16) l.fail("bit_depth", "must be 8 or 16");
    if (p.sensor.noise_sigma < 0.0) l.fail("noise", "must be ≥ 0 (fraction of full scale, e.g. 0.015)");
    if (p.look.vignetting < 0.0 || p.look.vignetting >= 1.0) l.fail("vignetting", "must be in [0, 1)");
    l.finish();
  }
  b.finish();
  return p;
}

int tracking_diameter_px(double ball_diameter_px) {
  // A little under the ball's diameter (as tracking's default 15 px for 16.7 px balls), odd.
  int d = int(std::lround(0.9 * ball_diameter_px));
  if (d % 2 == 0) ++d;
  return std::max(3, d);
}

namespace {

// Linear interpolation between two frames at weight w ∈ [0, 1].
nscd::SimFrame blend(const nscd::SimFrame& a, const nscd::SimFrame& b, double w) {
  nscd::SimFrame f = a;
  f.time_s = (1 - w) * a.time_s + w * b.time_s;
  f.punch_bottom_y_mm = (1 - w) * a.punch_bottom_y_mm + w * b.punch_bottom_y_mm;
  for (std::size_t i = 0; i < f.position_mm.size(); ++i) {
    f.position_mm[i] = (1 - w) * a.position_mm[i] + w * b.position_mm[i];
    f.velocity_mm_s[i] = (1 - w) * a.velocity_mm_s[i] + w * b.velocity_mm_s[i];
  }
  return f;
}

}  // namespace

namespace {

// Times of the output frames: every 1/fps from the first indentation frame, `first` (the last frame where the
// punch still stands at the free surface); fps 0 = the file's own frame interval (its last frame, written at the
// end of the run, may come sooner and is then left out).
std::vector<double> output_times(const std::vector<double>& times, std::size_t first, double& fps,
                                 const fs::path& sim_h5) {
  if (!(fps > 0.0)) {
    const double dt = times[first + 1] - times[first];
    if (!(dt > 0.0)) throw InputError("'" + sim_h5.string() + "' has frames out of time order");
    fps = 1.0 / dt;
  }
  std::vector<double> out;
  for (long i = 0;; ++i) {
    const double t = times[first] + double(i) / fps;
    if (t > times.back() + 1e-9 / fps) break;
    out.push_back(t);
  }
  return out;
}

nscd::CameraModel render_camera(const RenderParams& p, const nscd::SimInfo& info, double max_radius) {
  nscd::CameraModel cam;
  cam.pixel_size_mm = p.pixel_size_mm;
  cam.width_px = int(std::lround(p.field_of_view_mm[0] / p.pixel_size_mm));
  cam.height_px = int(std::lround(p.field_of_view_mm[1] / p.pixel_size_mm));
  cam.centre_x_mm = p.center_mm[0];
  cam.centre_y_mm = p.center_mm[1];
  cam.punch_frame = p.punch_frame;
  if (p.view == "front") {
    cam.view = nscd::CameraView::glass;
    cam.glass_depth_mm = 2.0 * max_radius;  // centres within one diameter of the glass: the first layer
  } else {
    cam.view = nscd::CameraView::slab;
    cam.slab_centre_mm = 0.5 * info.box_thickness_mm;
    cam.slab_thickness_mm = p.slab_thickness_mm;
  }
  return cam;
}

}  // namespace

RenderSummary render_images(const fs::path& sim_h5, const RenderParams& p, const RenderSink& sink,
                            const RunOptions& options) {
  nscd::SimReader reader(sim_h5);
  const nscd::SimInfo& info = reader.info();
  const std::size_t n = reader.frame_count();
  if (n < 2) throw InputError("'" + sim_h5.string() + "' has " + std::to_string(n) + " frame(s); rendering needs 2 or more");
  // Indentation starts at the last frame where the punch still stands at the free surface.
  std::size_t first = 0;
  std::vector<double> times(n), punch_y(n);
  for (std::size_t k = 0; k < n; ++k) {
    const nscd::SimFrame f = reader.frame(k);
    times[k] = f.time_s;
    punch_y[k] = f.punch_bottom_y_mm;
    if (f.punch_bottom_y_mm >= -1e-9) first = k;
  }
  if (first + 1 >= n)
    throw InputError("'" + sim_h5.string() + "' has no frame after the punch started to move; simulate further");
  double fps = p.fps;
  const std::vector<double> out_times = output_times(times, first, fps, sim_h5);
  double max_radius = 0.0;
  for (double r : info.radius_mm) max_radius = std::max(max_radius, r);
  const nscd::CameraModel cam = render_camera(p, info, max_radius);

  RenderSummary summary;
  summary.fps = fps;
  summary.width_px = cam.width_px;
  summary.height_px = cam.height_px;
  summary.origin_x_px = 0.5 * (cam.width_px - 1) - cam.centre_x_mm / cam.pixel_size_mm;
  // camera.hpp: y_px = (H − 1)/2 − (y' − centre_y)/pixel; the face is y' = 0 (punch frame) or y_p (lab frame).
  const double face_y0 = p.punch_frame ? 0.0 : punch_y[first];
  summary.origin_y_px = 0.5 * (cam.height_px - 1) - (face_y0 - cam.centre_y_mm) / cam.pixel_size_mm;
  summary.start_penetration_mm = 0.0 - punch_y[first] + 0.0;  // + 0.0: no "-0" in run.yaml
  summary.ball_diameter_px = 2.0 * max_radius / p.pixel_size_mm;
  summary.punch_speed_mm_s = info.punch_speed_mm_s;
  summary.punch_width_mm = info.punch_width_mm;
  summary.friction = info.friction;
  summary.frames = out_times.size();

  ProgressBar bar("render", out_times.size(), !options.quiet);
  std::size_t k = first;
  nscd::SimFrame a = reader.frame(k), b = reader.frame(std::min(k + 1, n - 1));
  double visible = 0.0;
  std::size_t drawn = 0;
  for (std::size_t i = 0; i < out_times.size(); ++i) {
    check_interrupted();
    const double t = out_times[i];
    while (k + 1 < n - 1 && times[k + 1] < t - 1e-12) {
      ++k;
      a = std::move(b);
      b = reader.frame(k + 1);
    }
    if (sink.wanted && !sink.wanted(i)) {
      bar.tick();
      continue;
    }
    const double span = times[k + 1] - times[k];
    const double w = span > 0.0 ? std::clamp((t - times[k]) / span, 0.0, 1.0) : 0.0;
    const nscd::SimFrame f = w <= 0.0 ? a : w >= 1.0 ? b : blend(a, b, w);
    const std::vector<nscd::VisibleSphere> spheres = nscd::project_visible(cam, f, info.radius_mm);
    std::vector<tracking::Disc> discs;
    discs.reserve(spheres.size());
    for (const nscd::VisibleSphere& s : spheres) discs.push_back({s.x_px, s.y_px, s.radius_px});
    visible += double(discs.size());
    ++drawn;
    // The noise seed follows the frame's index in the sequence, so that a frame renders the same alone.
    sink.take(i, t, tracking::render_balls(discs, cam.width_px, cam.height_px, p.look, p.sensor,
                                           std::uint64_t(p.seed) * 1000003ULL + i));
    bar.tick();
  }
  bar.finish();
  summary.mean_visible_spheres = drawn ? visible / double(drawn) : 0.0;
  return summary;
}

RenderSummary render_frames(const fs::path& sim_h5, const RenderParams& p, const fs::path& out_dir,
                            const RunOptions& options) {
  AtomicOutput out(out_dir, "render");
  fs::create_directories(out.temp_path() / "frames");
  RenderSink sink;
  sink.take = [&](std::size_t i, double, const tracking::Image& img) {
    char name[40];
    std::snprintf(name, sizeof name, "frame_%05zu.%s", i, p.format == "tiff" ? "tif" : "png");
    tracking::write_image(img, out.temp_path() / "frames" / name, p.sensor.bit_depth);
  };
  const RenderSummary summary = render_images(sim_h5, p, sink, options);

  detail::RunFileInfo files;
  files.comment = "Written by grainflow render from " + sim_h5.string() + ".";
  files.label = "simulation, mu = " + std::to_string(summary.friction).substr(0, 5);
  files.origin_x_px = summary.origin_x_px;
  files.origin_y_px = summary.origin_y_px;
  files.start_penetration_mm = summary.start_penetration_mm;
  files.pixel_size_mm = p.pixel_size_mm;
  files.fps = summary.fps;
  files.punch_speed_mm_s = summary.punch_speed_mm_s;
  files.punch_width_mm = summary.punch_width_mm;
  files.friction = summary.friction;
  files.ball_diameter_px = summary.ball_diameter_px;
  files.sim_h5 = fs::absolute(sim_h5).lexically_normal().string();  // compare's simulation-only 3D figures
  detail::write_run_files(out.temp_path(), files);
  out.commit();
  return summary;
}

tracking::TrackSummary track_frames_into(const fs::path& frames, const fs::path& track_yaml, const fs::path& tracks_h5,
                                         std::size_t frame_count, const RunOptions& options) {
  tracking::TrackConfig tc = tracking::read_track_config(ConfigDocument::load_file(track_yaml));
  // The paper's 15-frame span needs twice as many frames to leave velocities in the middle of a short run.
  tc.velocity.frame_span = int(std::clamp<std::size_t>(frame_count / 3, 1, std::size_t(tc.velocity.frame_span)));
  tracking::TrackSummary summary;
  const TrackTable tracks = tracking::track_frames(frames, tc, options, &summary);
  write_tracks_h5(tracks, tracks_h5);
  return summary;
}

}  // namespace grainflow::compare
