// SPDX-License-Identifier: MIT
#include "grainflow/render/synthetic_flow.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "run_files.hpp"

namespace grainflow::render {
namespace {

// Distance from (x, y) to the convex region punch ∪ wedge, and the unit gradient of that distance.
void distance_to_dead_region(const PunchFlowParams& flow, double x, double y, double& d, double& gx, double& gy) {
  const double D = 0.5 * flow.punch_width_mm;
  const double depth = D * std::tan(flow.wedge_angle_deg * M_PI / 180.0);
  const double ax = std::abs(x);
  // Work on the right half (x ≥ 0) and mirror the gradient.
  // Inside the region?
  const bool in_punch = ax <= D && y >= 0.0;
  const bool in_wedge = ax <= D && y < 0.0 && y >= -depth * (1.0 - ax / D);
  if (in_punch || in_wedge) {
    d = 0.0;
    gx = gy = 0.0;
    return;
  }
  double best = std::numeric_limits<double>::infinity(), bx = 0.0, by = 0.0;
  auto consider = [&](double px, double py) {
    const double dd = std::hypot(ax - px, y - py);
    if (dd < best) {
      best = dd;
      bx = px;
      by = py;
    }
  };
  // Side wall x = D, y ≥ 0.
  consider(D, std::max(0.0, y));
  // Flank from (D, 0) to (0, −depth).
  const double ex = -D, ey = -depth, len2 = ex * ex + ey * ey;
  const double t = std::clamp(((ax - D) * ex + y * ey) / len2, 0.0, 1.0);
  consider(D + t * ex, t * ey);
  d = best;
  gx = (ax - bx) / best * (x < 0.0 ? -1.0 : 1.0);
  gy = (y - by) / best;
}

}  // namespace

bool inside_punch(const PunchFlowParams& flow, double x_mm, double y_mm) {
  return std::abs(x_mm) <= 0.5 * flow.punch_width_mm && y_mm >= 0.0;
}

void punch_flow_velocity(const PunchFlowParams& flow, double x, double y, double& u, double& v) {
  double d, gx, gy;
  distance_to_dead_region(flow, x, y, d, gx, gy);
  const double l = flow.transition_mm, t = std::min(d / l, 1.0);
  const double s = t * t * (3.0 - 2.0 * t);
  const double ds = d < l ? 6.0 * t * (1.0 - t) / l : 0.0;  // ds/dd
  // ψ = −v_p·x·s: u = ∂ψ/∂y, v = −∂ψ/∂x (incompressible by construction).
  u = -flow.punch_speed_mm_s * x * ds * gy;
  v = flow.punch_speed_mm_s * (s + x * ds * gx);
}

SyntheticRun synthesize_run(const SyntheticRunParams& p, bool with_frames, const RunOptions& options) {
  if (p.frames < 1 || p.width_px < 8 || p.height_px < 8 || p.pixel_size_mm <= 0.0 || p.fps <= 0.0)
    throw InputError("synthetic run: frames, image size, pixel_size_mm and fps must be positive");
  const double dt_s = 1.0 / p.fps;
  const double d = p.ball_diameter_mm;
  double xmin, ymax, xmax, ymin;
  image_to_mm(p.view, p.pixel_size_mm, -d, -d, xmin, ymax);
  image_to_mm(p.view, p.pixel_size_mm, p.width_px + d, p.height_px + d, xmax, ymin);
  // Material streams upwards: seed below the view by as far as the fastest ball travels in the run.
  ymin -= 3.0 * p.flow.punch_speed_mm_s * (p.frames + 2 * p.frame_span) * dt_s;
  // tracking's dense disordered packing, laid out on a 0.1 d lattice of "pixels" over the seeded region.
  const double unit_mm = 0.1 * d;
  tracking::Packing2DParams pack;
  pack.width_px = int(std::ceil((xmax - xmin) / unit_mm));
  pack.height_px = int(std::ceil((ymax - ymin) / unit_mm));
  pack.diameter_px = d / unit_mm;
  pack.area_fraction = p.area_fraction;
  pack.seed = p.seed;
  std::vector<double> bx, by;
  for (const tracking::Disc& disc : tracking::dense_packing(pack)) {
    const double x = xmin + disc.x_px * unit_mm, y = ymin + disc.y_px * unit_mm;
    if (inside_punch(p.flow, x, y + 0.5 * d) || inside_punch(p.flow, x - 0.5 * d, y) ||
        inside_punch(p.flow, x + 0.5 * d, y))
      continue;
    bx.push_back(x);
    by.push_back(y);
  }
  // Positions at every frame, RK4 in the punch frame (the flow is steady there).
  const int n_frames = p.frames + 2 * p.frame_span;  // extra frames so every kept frame has a centred velocity
  std::vector<std::vector<double>> px(n_frames), py(n_frames);
  const int substeps = 4;
  const double h = dt_s / substeps;
  for (int f = 0; f < n_frames; ++f) {
    px[f] = bx;
    py[f] = by;
    for (int s = 0; s < substeps; ++s) {
      for (std::size_t b = 0; b < bx.size(); ++b) {
        double u1, v1, u2, v2, u3, v3, u4, v4;
        punch_flow_velocity(p.flow, bx[b], by[b], u1, v1);
        punch_flow_velocity(p.flow, bx[b] + 0.5 * h * u1, by[b] + 0.5 * h * v1, u2, v2);
        punch_flow_velocity(p.flow, bx[b] + 0.5 * h * u2, by[b] + 0.5 * h * v2, u3, v3);
        punch_flow_velocity(p.flow, bx[b] + h * u3, by[b] + h * v3, u4, v4);
        bx[b] += h / 6.0 * (u1 + 2 * u2 + 2 * u3 + u4);
        by[b] += h / 6.0 * (v1 + 2 * v2 + 2 * v3 + v4);
      }
    }
  }
  SyntheticRun run;
  TrackTable& t = run.tracks;
  t.pixel_size_mm = p.pixel_size_mm;
  t.fps = p.fps;
  t.punch_speed_mm_s = p.flow.punch_speed_mm_s;
  t.config = "synthetic: analytic punch flow, wedge_angle_deg " + std::to_string(p.flow.wedge_angle_deg);
  const double r_px = 0.5 * d / p.pixel_size_mm;
  ProgressBar bar("synthetic frames", std::size_t(p.frames), !options.quiet);
  for (int f = 0; f < p.frames; ++f) {
    check_interrupted();
    const int k = f + p.frame_span;
    std::vector<tracking::Disc> discs;
    for (std::size_t b = 0; b < bx.size(); ++b) {
      const double x_px = p.view.origin_x_px + px[k][b] / p.pixel_size_mm;
      const double y_px = p.view.origin_y_px - py[k][b] / p.pixel_size_mm;
      if (x_px < -r_px || y_px < -r_px || x_px > p.width_px - 1 + r_px || y_px > p.height_px - 1 + r_px) continue;
      discs.push_back({x_px, y_px, r_px});
      if (x_px < 0 || y_px < 0 || x_px > p.width_px - 1 || y_px > p.height_px - 1) continue;
      t.push_back(f, (long long)b, x_px, y_px);
      // Centred displacement over ±frame_span frames, as the tracker measures it (px/frame).
      const int kp = k + p.frame_span, km = k - p.frame_span;
      t.u.back() = (px[kp][b] - px[km][b]) / p.pixel_size_mm / (2.0 * p.frame_span);
      t.v.back() = -(py[kp][b] - py[km][b]) / p.pixel_size_mm / (2.0 * p.frame_span);
    }
    if (with_frames)
      run.frames.push_back(
          tracking::render_balls(discs, p.width_px, p.height_px, p.look, p.sensor, p.seed * 1000003ULL + f));
    bar.tick();
  }
  bar.finish();
  t.sort();
  return run;
}

void write_run_directory(const SyntheticRun& run, const SyntheticRunParams& p, const std::string& label,
                         const std::filesystem::path& dir) {
  AtomicOutput out(dir, "sample");
  std::filesystem::create_directories(out.temp_path() / "frames");
  for (std::size_t f = 0; f < run.frames.size(); ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu.png", f);
    tracking::write_image(run.frames[f], out.temp_path() / "frames" / name, p.sensor.bit_depth == 16 ? 16 : 8);
  }
  if (run.tracks.rows() > 0) write_tracks_h5(run.tracks, out.temp_path() / "tracks.h5");
  detail::RunFileInfo files;
  files.comment = "Written by grainflow: an analytic punch flow (docs/compare.md), not a recording.";
  files.label = label;
  files.origin_x_px = p.view.origin_x_px;
  files.origin_y_px = p.view.origin_y_px;
  files.start_penetration_mm = p.view.start_penetration_mm;
  files.pixel_size_mm = p.pixel_size_mm;
  files.fps = p.fps;
  files.punch_speed_mm_s = p.flow.punch_speed_mm_s;
  files.punch_width_mm = p.flow.punch_width_mm;
  // The μ whose friction angle tan⁻¹ μ the analytic wedge has, for the θ plot's dashed line.
  files.friction = std::tan(p.flow.wedge_angle_deg * M_PI / 180.0);
  files.ball_diameter_px = p.ball_diameter_mm / p.pixel_size_mm;
  detail::write_run_files(out.temp_path(), files);
  out.commit();
}

}  // namespace grainflow::render
