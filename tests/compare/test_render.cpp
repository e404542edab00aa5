// SPDX-License-Identifier: MIT
// Render: sim.h5 (written through nscd's writer from a prescribed analytic motion) → frames → tracking gives back
// the projected positions and velocities.
#include <catch2/catch.hpp>

#include <cmath>

#include "../support/cli_run.hpp"
#include "scratch.hpp"
#include "grainflow/compare/render.hpp"
#include "grainflow/compare/synthetic_flow.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/camera.hpp"
#include "grainflow/nscd/sim_file.hpp"
#include "grainflow/tracking/track.hpp"

using namespace grainflow;
using namespace grainflow::compare;
namespace fs = std::filesystem;

namespace {

using test::scratch;

constexpr double kSpeed = 20.0;    // mm/s, as data_samples/scenarios/small_slice.yaml
constexpr double kDt = 0.003;      // s between frames: 0.06 mm = 1 px of punch travel per frame at 60 µm/px
constexpr int kFrames = 40;

// A sim.h5 whose spheres follow the analytic punch flow (punch frame) in the first layer at the glass, with a
// second layer behind it that the front view must not show.
fs::path analytic_sim(const PunchFlowParams& flow) {
  const fs::path path = scratch("analytic_sim.h5");
  std::vector<double> x0, y0, z0;
  tracking::Packing2DParams pack;
  pack.width_px = 440, pack.height_px = 260, pack.diameter_px = 10.0, pack.area_fraction = 0.78, pack.seed = 7;
  for (int layer = 0; layer < 2; ++layer) {
    pack.seed = 7 + layer;
    for (const tracking::Disc& d : tracking::dense_packing(pack)) {
      const double x = -22.0 + 0.1 * d.x_px, y = -19.0 + 0.1 * d.y_px;
      if (inside_punch(flow, x, y + 0.5) || inside_punch(flow, x - 0.5, y) || inside_punch(flow, x + 0.5, y))
        continue;
      x0.push_back(x), y0.push_back(y), z0.push_back(0.5 + layer);
    }
  }
  const std::size_t n = x0.size();
  nscd::SimInfo info;
  info.particle_count = n;
  info.radius_mm.assign(n, 0.5);
  info.box_length_mm = 60, info.box_height_mm = 30, info.box_thickness_mm = 3;
  info.punch_width_mm = flow.punch_width_mm, info.punch_height_mm = 20, info.punch_thickness_mm = 3;
  info.punch_speed_mm_s = kSpeed;
  info.friction = 0.4;
  info.scenario_yaml = "# analytic motion for the render round-trip test\n";
  nscd::SimWriter writer = nscd::SimWriter::create(path, info, nscd::SimParameters{});
  std::vector<double> x = x0, y = y0;
  const double force[3] = {0, 0, 0};
  for (int k = 0; k < kFrames; ++k) {
    nscd::SimFrame f;
    f.step = k;
    f.time_s = k * kDt;
    f.punch_bottom_y_mm = -kSpeed * f.time_s;
    f.position_mm.resize(3 * n);
    f.velocity_mm_s.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      double u, v;
      punch_flow_velocity(flow, x[i], y[i], u, v);
      // Lab frame: the punch-frame position shifted by y_p, the velocity by the punch's −v_p.
      f.position_mm[3 * i] = x[i], f.position_mm[3 * i + 1] = y[i] + f.punch_bottom_y_mm, f.position_mm[3 * i + 2] = z0[i];
      f.velocity_mm_s[3 * i] = u, f.velocity_mm_s[3 * i + 1] = v - kSpeed, f.velocity_mm_s[3 * i + 2] = 0;
    }
    nscd::RestartState restart;
    restart.step = k, restart.time = f.time_s;
    restart.position = f.position_mm, restart.velocity = f.velocity_mm_s;
    restart.angular_velocity.assign(3 * n, 0.0), restart.orientation.assign(4 * n, 0.0);
    restart.punch_centre = {0, 0, 0}, restart.punch_velocity = {0, -kSpeed, 0};
    writer.write_frame(f, force, restart);
    // Advance the punch-frame positions to the next frame (RK4, 4 substeps).
    const double h = kDt / 4;
    for (int s = 0; s < 4; ++s)
      for (std::size_t i = 0; i < n; ++i) {
        double u1, v1, u2, v2, u3, v3, u4, v4;
        punch_flow_velocity(flow, x[i], y[i], u1, v1);
        punch_flow_velocity(flow, x[i] + 0.5 * h * u1, y[i] + 0.5 * h * v1, u2, v2);
        punch_flow_velocity(flow, x[i] + 0.5 * h * u2, y[i] + 0.5 * h * v2, u3, v3);
        punch_flow_velocity(flow, x[i] + h * u3, y[i] + h * v3, u4, v4);
        x[i] += h / 6 * (u1 + 2 * u2 + 2 * u3 + u4);
        y[i] += h / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
      }
  }
  writer.flush();
  return path;
}

}  // namespace

TEST_CASE("render → track gives back the projected positions and velocities", "[compare][render][validation][slow_under_asan]") {
  PunchFlowParams flow;
  flow.punch_width_mm = 15.0;
  flow.transition_mm = 5.0;
  flow.punch_speed_mm_s = kSpeed;
  const fs::path sim = analytic_sim(flow);
  RenderParams rp = read_render_params(ConfigDocument::from_string(
      "render: { pixel_size_mm: 0.06, field_of_view_mm: [36, 18], center_mm: [0, -6], punch_frame: true,\n"
      "          look: { noise: 0.01, vignetting: 0.1 } }\n",
      "render.yaml"));
  const fs::path run = scratch("rendered");
  RenderSummary summary = render_frames(sim, rp, run, RunOptions{true, 1});
  REQUIRE(summary.frames == std::size_t(kFrames));
  REQUIRE(summary.fps == Approx(1.0 / kDt));
  REQUIRE(fs::exists(run / "run.yaml"));
  // The front view shows the first layer only: about the one layer's balls in the field of view.
  REQUIRE(summary.mean_visible_spheres > 400);
  REQUIRE(summary.mean_visible_spheres < 1000);

  tracking::TrackConfig tc = tracking::read_track_config(ConfigDocument::load_file(run / "track.yaml"));
  REQUIRE(tc.locate.diameter_px == 15);
  tc.velocity.frame_span = 15;  // the paper's span
  TrackTable tracks = tracking::track_frames(run / "frames", tc, RunOptions{true, 1});
  REQUIRE(tracks.rows() > 0);

  nscd::SimReader reader(sim);
  nscd::CameraModel cam;
  cam.pixel_size_mm = 0.06, cam.width_px = 600, cam.height_px = 300, cam.centre_x_mm = 0, cam.centre_y_mm = -6;
  cam.punch_frame = true, cam.view = nscd::CameraView::glass, cam.glass_depth_mm = 1.0;
  double sq_pos = 0, sq_vel = 0, mean_dx = 0, mean_dy = 0;
  std::size_t big = 0;
  std::size_t n_pos = 0, n_vel = 0, truth_total = 0;
  const double vp_px = kSpeed * kDt / 0.06;  // punch speed in px/frame
  // Projected positions of every sphere in every frame (all spheres, not only the visible ones).
  const std::size_t n = reader.info().particle_count;
  std::vector<std::vector<double>> px(kFrames), py(kFrames);
  for (int k = 0; k < kFrames; ++k) {
    const nscd::SimFrame f = reader.frame(std::size_t(k));
    for (std::size_t i = 0; i < n; ++i) {
      px[k].push_back(0.5 * (cam.width_px - 1) + f.position_mm[3 * i] / 0.06);
      py[k].push_back(0.5 * (cam.height_px - 1) - (f.position_mm[3 * i + 1] - f.punch_bottom_y_mm + 6.0) / 0.06);
    }
  }
  const int span = tc.velocity.frame_span, back = span / 2, ahead = span - span / 2;
  for (int k = 0; k < kFrames; ++k) {
    const nscd::SimFrame f = reader.frame(std::size_t(k));
    std::vector<nscd::VisibleSphere> truth = nscd::project_visible(cam, f, reader.info().radius_mm);
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < tracks.rows(); ++r)
      if (tracks.frame[r] == k) rows.push_back(r);
    for (const nscd::VisibleSphere& s : truth) {
      // Balls cut by the image border have a biased centroid in any tracker: judge the whole ones.
      if (s.x_px < 10 || s.y_px < 10 || s.x_px > 589 || s.y_px > 289) continue;
      // The prescribed motion is not a contact dynamics: where its shear has pushed two balls into each other,
      // their images merge. Real spheres never overlap, so judge the balls that touch no other.
      bool overlaps = false;
      for (const nscd::VisibleSphere& o : truth)
        if (o.id != s.id && std::hypot(o.x_px - s.x_px, o.y_px - s.y_px) < 2.0 * s.radius_px) overlaps = true;
      if (overlaps) continue;
      ++truth_total;
      double best = 1e9;
      std::size_t best_r = 0;
      for (std::size_t r : rows) {
        const double d = std::hypot(tracks.x[r] - s.x_px, tracks.y[r] - s.y_px);
        if (d < best) best = d, best_r = r;
      }
      if (best > 3.0) continue;
      sq_pos += best * best;
      mean_dx += tracks.x[best_r] - s.x_px, mean_dy += tracks.y[best_r] - s.y_px;
      if (best > 0.15) ++big;
      ++n_pos;
      if (std::isnan(tracks.u[best_r])) continue;
      // Truth: the projected displacement over the tracker's window [k − ⌊s/2⌋, k + ⌈s/2⌉] (velocity.hpp) per
      // frame, in the punch frame.
      if (k - back < 0 || k + ahead >= kFrames) continue;
      REQUIRE(px[k][s.id] == Approx(s.x_px).margin(1e-9));
      const double u = (px[k + ahead][s.id] - px[k - back][s.id]) / span;
      const double v = (py[k + ahead][s.id] - py[k - back][s.id]) / span;
      const double du = tracks.u[best_r] - u, dv = tracks.v[best_r] - v;
      sq_vel += du * du + dv * dv;
      ++n_vel;
    }
  }
  const double rms_pos = std::sqrt(sq_pos / double(n_pos)), rms_vel = std::sqrt(sq_vel / double(n_vel)) / vp_px;
  INFO("mean offset " << mean_dx / n_pos << ", " << mean_dy / n_pos << "; errors > 0.15 px: " << big);
  INFO("matched " << n_pos << " of " << truth_total << "; RMS position error " << rms_pos
                  << " px; RMS velocity error " << rms_vel << " v_p over " << n_vel);
  REQUIRE(double(n_pos) > 0.95 * double(truth_total));
  REQUIRE(n_vel > truth_total / 3);
  REQUIRE(rms_pos < 0.05);
  REQUIRE(rms_vel < 0.02);
  WARN("render round trip: RMS position error " << rms_pos << " px, velocity " << rms_vel << " v_p");
}

TEST_CASE("render rejects bad config and bad files", "[compare][render]") {
  REQUIRE_THROWS_WITH(read_render_params(ConfigDocument::from_string("render: { look: { bit_depth: 12 } }\n", "r.yaml")),
                      Catch::Contains("bit_depth") && Catch::Contains("8 or 16"));
  REQUIRE_THROWS_WITH(read_render_params(ConfigDocument::from_string("render: { view: side }\n", "r.yaml")),
                      Catch::Contains("view"));
  REQUIRE_THROWS_WITH(read_render_params(ConfigDocument::from_string("render: { fps: 50, colour: red }\n", "r.yaml")),
                      Catch::Contains("colour"));
  auto r = test::run_cli("render --quiet /nonexistent/sim.h5 -o '" + scratch("never").string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 2);
  REQUIRE(r.output.find("/nonexistent/sim.h5") != std::string::npos);
  REQUIRE_FALSE(fs::exists(scratch("never")));
}
