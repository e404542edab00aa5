// SPDX-License-Identifier: MIT
#include "grainflow/compare/synthetic_flow.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"

namespace grainflow::compare {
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

Frame draw_balls(const std::vector<double>& x_px, const std::vector<double>& y_px, const std::vector<double>& radius_px,
                 int width_px, int height_px, const BallLook& look, std::uint64_t seed) {
  GF_ASSERT(x_px.size() == y_px.size() && x_px.size() == radius_px.size());
  Frame frame{width_px, height_px, std::vector<float>(std::size_t(width_px) * std::size_t(height_px), 0.0f)};
  cv::Mat_<float> img(height_px, width_px, frame.pixels.data());
  img.setTo(float(look.background));
  double lx = look.light.size() == 3 ? look.light[0] : 0.0, ly = look.light.size() == 3 ? look.light[1] : 0.0,
         lz = look.light.size() == 3 ? look.light[2] : 1.0;
  const double ln = std::hypot(lx, ly, lz);
  lx /= ln, ly /= ln, lz /= ln;
  // Blinn half vector between the light and the camera (0, 0, 1).
  double hx = lx, hy = ly, hz = lz + 1.0;
  const double hn = std::hypot(hx, hy, hz);
  hx /= hn, hy /= hn, hz /= hn;
  constexpr int kSub = 4;  // 4×4 supersampling so that the drawn centre is exact to well below 0.05 px
  for (std::size_t b = 0; b < x_px.size(); ++b) {
    const double cx = x_px[b], cy = y_px[b], r = radius_px[b];
    const int i0 = std::max(0, int(std::floor(cx - r))), i1 = std::min(width_px - 1, int(std::ceil(cx + r)));
    const int j0 = std::max(0, int(std::floor(cy - r))), j1 = std::min(height_px - 1, int(std::ceil(cy + r)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        double sum = 0.0;
        int covered = 0;
        for (int sj = 0; sj < kSub; ++sj) {
          for (int si = 0; si < kSub; ++si) {
            const double dx = (i - 0.5 + (si + 0.5) / kSub - cx) / r, dy = (j - 0.5 + (sj + 0.5) / kSub - cy) / r;
            const double rr = dx * dx + dy * dy;
            if (rr >= 1.0) continue;
            const double nz = std::sqrt(1.0 - rr);
            const double diffuse = std::max(0.0, dx * lx + dy * ly + nz * lz);
            const double spec = std::pow(std::max(0.0, dx * hx + dy * hy + nz * hz), look.shininess);
            sum += look.ball_intensity * diffuse + look.highlight * spec;
            ++covered;
          }
        }
        if (covered == 0) continue;
        const double a = double(covered) / (kSub * kSub);
        float& p = img(j, i);
        p = float((1.0 - a) * p + sum / (kSub * kSub));
      }
    }
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, look.noise > 0.0 ? look.noise : 1.0);
  const double half_diag2 = 0.25 * (double(width_px) * width_px + double(height_px) * height_px);
  for (int j = 0; j < height_px; ++j) {
    for (int i = 0; i < width_px; ++i) {
      const double dx = i - 0.5 * (width_px - 1), dy = j - 0.5 * (height_px - 1);
      double p = img(j, i) * (1.0 - look.vignetting * (dx * dx + dy * dy) / half_diag2);
      if (look.noise > 0.0) p += noise(rng);
      img(j, i) = float(std::clamp(p, 0.0, 1.0));
    }
  }
  return frame;
}

SyntheticRun synthesize_run(const SyntheticRunParams& p, bool with_frames, const RunOptions& options) {
  if (p.frames < 1 || p.width_px < 8 || p.height_px < 8 || p.pixel_size_mm <= 0.0 || p.fps <= 0.0)
    throw InputError("synthetic run: frames, image size, pixel_size_mm and fps must be positive");
  const double dt_s = 1.0 / p.fps;
  const double d = p.ball_diameter_mm;
  // Hexagonal packing at the requested area fraction, jittered inside the free space between balls.
  const double a = d * std::sqrt(M_PI / (2.0 * std::sqrt(3.0) * p.area_fraction));
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> jitter(-0.5 * (a - d), 0.5 * (a - d));
  double xmin, ymax, xmax, ymin;
  image_to_mm(p.view, p.pixel_size_mm, -d, -d, xmin, ymax);
  image_to_mm(p.view, p.pixel_size_mm, p.width_px + d, p.height_px + d, xmax, ymin);
  // Material streams upwards: seed below the view by as far as the fastest ball travels in the run.
  ymin -= 3.0 * p.flow.punch_speed_mm_s * p.frames * dt_s;
  std::vector<double> bx, by;
  const double row = a * std::sqrt(3.0) / 2.0;
  for (int r = 0; ymin + r * row <= ymax; ++r) {
    for (int c = 0; xmin + c * a <= xmax; ++c) {
      const double x = xmin + c * a + (r % 2 ? 0.5 * a : 0.0) + jitter(rng), y = ymin + r * row + jitter(rng);
      if (inside_punch(p.flow, x, y + 0.5 * d) || inside_punch(p.flow, x - 0.5 * d, y) ||
          inside_punch(p.flow, x + 0.5 * d, y))
        continue;
      bx.push_back(x);
      by.push_back(y);
    }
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
    std::vector<double> fx, fy, fr;
    for (std::size_t b = 0; b < bx.size(); ++b) {
      const double x_px = p.view.origin_x_px + px[k][b] / p.pixel_size_mm;
      const double y_px = p.view.origin_y_px - py[k][b] / p.pixel_size_mm;
      if (x_px < -r_px || y_px < -r_px || x_px > p.width_px - 1 + r_px || y_px > p.height_px - 1 + r_px) continue;
      fx.push_back(x_px);
      fy.push_back(y_px);
      fr.push_back(r_px);
      if (x_px < 0 || y_px < 0 || x_px > p.width_px - 1 || y_px > p.height_px - 1) continue;
      t.push_back(f, (long long)b, x_px, y_px);
      // Centred displacement over ±frame_span frames, as the tracker measures it (px/frame).
      const int kp = k + p.frame_span, km = k - p.frame_span;
      t.u.back() = (px[kp][b] - px[km][b]) / p.pixel_size_mm / (2.0 * p.frame_span);
      t.v.back() = -(py[kp][b] - py[km][b]) / p.pixel_size_mm / (2.0 * p.frame_span);
    }
    if (with_frames)
      run.frames.push_back(draw_balls(fx, fy, fr, p.width_px, p.height_px, p.look, p.seed * 1000003ULL + f));
    bar.tick();
  }
  bar.finish();
  t.sort();
  return run;
}

void write_run_directory(const SyntheticRun& run, const SyntheticRunParams& p, const std::string& label,
                         const std::filesystem::path& dir) {
  AtomicOutput out(dir);
  std::filesystem::create_directories(out.temp_path() / "frames");
  for (std::size_t f = 0; f < run.frames.size(); ++f) {
    const Frame& fr = run.frames[f];
    cv::Mat_<float> img(fr.height, fr.width, const_cast<float*>(fr.pixels.data()));
    cv::Mat out8;
    img.convertTo(out8, CV_8U, 255.0);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu.png", f);
    if (!cv::imwrite((out.temp_path() / "frames" / name).string(), out8))
      throw InputError("cannot write frame '" + (dir / "frames" / name).string() + "'");
  }
  if (run.tracks.rows() > 0) write_tracks_h5(run.tracks, out.temp_path() / "tracks.h5");
  std::ofstream yaml(out.temp_path() / "run.yaml");
  yaml << "# Written by grainflow: where the punch is in these punch-frame images (see docs/compare.md).\n"
       << "run:\n"
       << "  label: \"" << label << "\"\n"
       << "  origin_x_px: " << p.view.origin_x_px << "\n"
       << "  origin_y_px: " << p.view.origin_y_px << "\n"
       << "  start_penetration_mm: " << p.view.start_penetration_mm << "\n"
       << "  pixel_size_mm: " << p.pixel_size_mm << "\n"
       << "  fps: " << p.fps << "\n"
       << "  punch_speed_mm_s: " << p.flow.punch_speed_mm_s << "\n"
       << "  punch_width_mm: " << p.flow.punch_width_mm << "\n"
       << "  friction: " << std::tan(p.flow.wedge_angle_deg * M_PI / 180.0) << "\n";
  yaml.close();
  if (!yaml) throw InputError("cannot write '" + (dir / "run.yaml").string() + "'");
  out.commit();
}

}  // namespace grainflow::compare
