// SPDX-License-Identifier: MIT
#include "grainflow/pipeline/theta_check.hpp"

#include <cmath>

#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "grainflow/render/synthetic_flow.hpp"
#include "grainflow/tracking/track.hpp"

namespace grainflow::pipeline {
namespace fs = std::filesystem;
using render::SyntheticRun;
using render::SyntheticRunParams;

namespace {
constexpr double kTravelPerFrameMm = 0.1;
constexpr double kSpeedMmS = 0.2;

SyntheticRunParams loop_run_params(const ThetaLoopParams& p) {
  SyntheticRunParams r;
  r.flow.punch_width_mm = p.punch_width_mm;
  r.flow.wedge_angle_deg = p.wedge_angle_deg;
  r.flow.transition_mm = p.transition_d;  // d = 1 mm
  r.flow.punch_speed_mm_s = kSpeedMmS;
  r.pixel_size_mm = p.pixel_size_mm;
  r.fps = kSpeedMmS / kTravelPerFrameMm;
  r.area_fraction = p.area_fraction;
  const double D = 0.5 * p.punch_width_mm;
  r.width_px = int(std::ceil(4 * D / p.pixel_size_mm));
  r.height_px = int(std::ceil((2 * D + 3.0) / p.pixel_size_mm));
  r.view.origin_x_px = 0.5 * (r.width_px - 1);
  r.view.origin_y_px = 1.0 / p.pixel_size_mm;  // 1 mm of the punch above its face is in view
  const long long per_window = std::llround(p.stagnation.window_mm / kTravelPerFrameMm);
  r.frames = int(per_window * p.windows + 1);
  r.sensor.noise_sigma = p.noise;
  r.look.vignetting = 0.15;
  r.seed = p.seed;
  return r;
}
}  // namespace

ThetaLoopResult run_theta_loop(const ThetaLoopParams& p, const fs::path& work_dir, const RunOptions& options) {
  if (p.windows < 1) throw InputError("theta loop: windows must be >= 1");
  const SyntheticRunParams r = loop_run_params(p);
  const RunOptions quiet{true, options.threads};
  SyntheticRun run = synthesize_run(r, p.camera, quiet);
  ThetaLoopResult out;
  out.balls_per_frame = double(run.tracks.rows()) / r.frames;

  kinematics::KinematicsParams kp = kinematics::read_kinematics_params(ConfigDocument());
  kp.punch.speed_mm_s = kSpeedMmS;
  kp.punch.width_mm = p.punch_width_mm;
  kp.gradients.diameter_px = 1.0 / p.pixel_size_mm;
  kp.geometry.punch_bottom_px = {r.view.origin_x_px, r.view.origin_y_px};
  kp.stagnation = p.stagnation;
  kp.velocity.frame_span = 2;
  TrackTable tracks = run.tracks;
  if (p.camera) {
    fs::remove_all(work_dir);
    write_run_directory(run, r, "theta loop", work_dir);
    const std::string yaml =
        "camera: { pixel_size_mm: " + std::to_string(r.pixel_size_mm) + ", fps: " + std::to_string(r.fps) +
        " }\npunch: { speed_mm_s: " + std::to_string(kSpeedMmS) + ", width_mm: " + std::to_string(p.punch_width_mm) +
        " }\nvelocity: { frame_span: 2 }\n" + p.tracking_yaml;
    const tracking::TrackConfig tc = tracking::read_track_config(ConfigDocument::from_string(yaml, "theta loop"));
    tracking::TrackSummary summary;
    tracks = tracking::track_frames(work_dir / "frames", tc, quiet, &summary);
    out.features_per_frame = summary.features_per_frame;
  }
  kinematics::Fields f = kinematics::compute_fields(tracks, kp, quiet);
  tracks.sort();
  const kinematics::PunchFrame punch = kinematics::camera_punch_frame(kp, tracks);
  for (const double fraction : p.other_fractions) {
    kinematics::StagnationParams sp = p.stagnation;
    sp.stationary_fraction = fraction;
    out.other_windows.push_back(kinematics::find_stagnation_zones(f.particles, sp, punch, kp.gradients.diameter_px));
  }
  out.windows = std::move(f.stagnation);
  out.warnings = std::move(f.warnings);
  return out;
}

}  // namespace grainflow::pipeline
