// SPDX-License-Identifier: MIT
#include "grainflow/render/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/render/camera.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "run_files.hpp"
#include "sim_source.hpp"

namespace grainflow::render {
namespace fs = std::filesystem;
using detail::sim::SimFrame;
using detail::sim::SimInfo;
using detail::sim::SimReader;

CameraSpec sim_camera(const fs::path& sim_h5) {
  const SimReader reader(sim_h5);
  CameraSpec camera;
  try {
    const ConfigDocument scenario =
        ConfigDocument::from_string(reader.info().scenario_yaml, sim_h5.string() + " (its scenario)");
    read_camera_spec(scenario, camera, CameraRate::recording_only);
  } catch (const ConfigError& e) {
    throw InputError(std::string(e.what()) +
                     "; the scenario stored in the file has a bad camera block: pass the "
                     "camera in the render config's `camera` block");
  }
  return camera;
}

RenderParams read_render_params(const ConfigDocument& doc, const CameraSpec& scenario_camera) {
  RenderParams p;
  p.camera = scenario_camera;
  read_camera_spec(doc, p.camera, CameraRate::file_rate_allowed);
  ConfigBlock b = doc.block("render");
  std::string format = "png";
  b.get_choice("format", format, {"png", "tiff"}).get("seed", p.seed, -9e18, 9e18);
  p.format = format == "tiff" ? FrameFormat::tiff : FrameFormat::png;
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
SimFrame blend(const SimFrame& a, const SimFrame& b, double w) {
  SimFrame f = a;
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

// The frames' times and punch positions, and `first`: the last frame where the punch still stands at the free
// surface, where indentation starts.
struct Timeline {
  std::vector<double> times, punch_y;
  std::size_t first = 0;
};

Timeline read_timeline(const SimReader& reader, const fs::path& sim_h5) {
  const std::size_t n = reader.frame_count();
  if (n < 2)
    throw InputError("'" + sim_h5.string() + "' has " + std::to_string(n) + " frame(s); rendering needs 2 or more");
  Timeline t;
  t.times.resize(n), t.punch_y.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const SimFrame f = reader.frame(k);
    t.times[k] = f.time_s;
    t.punch_y[k] = f.punch_bottom_y_mm;
    if (f.punch_bottom_y_mm >= -1e-9) t.first = k;
  }
  if (t.first + 1 >= n)
    throw InputError("'" + sim_h5.string() + "' has no frame after the punch started to move; simulate further");
  return t;
}

// Where the punch and the balls are in the images, for run.yaml and the tracker.
RenderSummary view_summary(const CameraModel& cam, const SimInfo& info, const Timeline& t, double max_radius) {
  RenderSummary summary;
  summary.width_px = cam.width_px;
  summary.height_px = cam.height_px;
  summary.origin_x_px = 0.5 * (cam.width_px - 1) - cam.centre_x_mm / cam.pixel_size_mm;
  // camera.hpp: y_px = (H − 1)/2 − (y' − centre_y)/pixel; the face is y' = 0 (punch frame) or y_p (lab frame).
  const double face_y0 = cam.punch_frame ? 0.0 : t.punch_y[t.first];
  summary.origin_y_px = 0.5 * (cam.height_px - 1) - (face_y0 - cam.centre_y_mm) / cam.pixel_size_mm;
  summary.start_penetration_mm = 0.0 - t.punch_y[t.first] + 0.0;  // + 0.0: no "-0" in run.yaml
  summary.ball_diameter_px = 2.0 * max_radius / cam.pixel_size_mm;
  summary.punch_speed_mm_s = info.punch_speed_mm_s;
  summary.punch_width_mm = info.punch_width_mm;
  summary.friction = info.friction;
  return summary;
}

// Draw the frames at `out_times` (positions interpolated between the file's frames) and hand them to `sink`;
// returns the mean number of visible spheres per drawn frame.
double draw_frames(const SimReader& reader, const Timeline& t, const std::vector<double>& out_times,
                   const CameraModel& cam, const RenderParams& p, const RenderSink& sink, const RunOptions& options) {
  const std::size_t n = reader.frame_count();
  const std::vector<double>& times = t.times;
  const std::vector<double>& radius_mm = reader.info().radius_mm;
  ProgressBar bar("render", out_times.size(), !options.quiet);
  std::size_t k = t.first;
  SimFrame a = reader.frame(k), b = reader.frame(std::min(k + 1, n - 1));
  double visible = 0.0;
  std::size_t drawn = 0;
  for (std::size_t i = 0; i < out_times.size(); ++i) {
    check_interrupted();
    const double time = out_times[i];
    while (k + 1 < n - 1 && times[k + 1] < time - 1e-12) {
      ++k;
      a = std::move(b);
      b = reader.frame(k + 1);
    }
    if (sink.wanted && !sink.wanted(i)) {
      bar.tick();
      continue;
    }
    const double span = times[k + 1] - times[k];
    const double w = span > 0.0 ? std::clamp((time - times[k]) / span, 0.0, 1.0) : 0.0;
    const SimFrame f = w <= 0.0 ? a : w >= 1.0 ? b : blend(a, b, w);
    const std::vector<VisibleSphere> spheres =
        project_visible(cam, f.position_mm, f.punch_bottom_y_mm, radius_mm, f.step);
    std::vector<tracking::Disc> discs;
    discs.reserve(spheres.size());
    for (const VisibleSphere& s : spheres) discs.push_back({s.x_px, s.y_px, s.radius_px});
    visible += double(discs.size());
    ++drawn;
    // The noise seed follows the frame's index in the sequence, so that a frame renders the same alone.
    sink.take(i, time,
              tracking::render_balls(discs, cam.width_px, cam.height_px, p.look, p.sensor,
                                     std::uint64_t(p.seed) * 1000003ULL + i));
    bar.tick();
  }
  bar.finish();
  return drawn ? visible / double(drawn) : 0.0;
}

}  // namespace

RenderSummary render_images(const fs::path& sim_h5, const RenderParams& p, const RenderSink& sink,
                            const RunOptions& options) {
  const SimReader reader(sim_h5);
  const SimInfo& info = reader.info();
  const Timeline timeline = read_timeline(reader, sim_h5);
  double fps = p.camera.fps;  // 0: the file's own rate, set by output_times
  const std::vector<double> out_times = output_times(timeline.times, timeline.first, fps, sim_h5);
  double max_radius = 0.0;
  for (double r : info.radius_mm) max_radius = std::max(max_radius, r);
  // View glass: centres within one diameter of the glass, the first layer (the largest sphere's, so that a
  // polydisperse first layer shows whole).
  const CameraModel cam = camera_model(p.camera, 2.0 * max_radius);
  RenderSummary summary = view_summary(cam, info, timeline, max_radius);
  summary.fps = fps;
  summary.frames = out_times.size();
  summary.mean_visible_spheres = draw_frames(reader, timeline, out_times, cam, p, sink, options);
  return summary;
}

RenderSummary render_frames(const fs::path& sim_h5, const RenderParams& p, const fs::path& out_dir,
                            const RunOptions& options) {
  AtomicOutput out(out_dir, "render");
  fs::create_directories(out.temp_path() / "frames");
  RenderSink sink;
  sink.take = [&](std::size_t i, double, const tracking::Image& img) {
    char name[40];
    std::snprintf(name, sizeof name, "frame_%05zu.%s", i, p.format == FrameFormat::tiff ? "tif" : "png");
    tracking::write_image(img, out.temp_path() / "frames" / name, p.sensor.bit_depth);
  };
  const RenderSummary summary = render_images(sim_h5, p, sink, options);

  detail::RunFileInfo files;
  files.comment = "Written by grainflow render from " + sim_h5.string() + ".";
  files.label = "simulation, mu = " + std::to_string(summary.friction).substr(0, 5);
  files.origin_x_px = summary.origin_x_px;
  files.origin_y_px = summary.origin_y_px;
  files.start_penetration_mm = summary.start_penetration_mm;
  files.pixel_size_mm = p.camera.pixel_size_mm;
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

}  // namespace grainflow::render
