// SPDX-License-Identifier: MIT
// Render: sim.h5 (written through nscd's writer from a prescribed analytic motion) → frames → tracking gives back
// the projected positions and velocities.
#include <catch2/catch.hpp>

#include <cmath>

#include "../support/cli_run.hpp"
#include "../support/scratch.hpp"
#include "../support/sim_files.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/sim_file.hpp"  // the input sim.h5, written through nscd's real writer
#include "grainflow/render/camera.hpp"
#include "grainflow/render/render.hpp"
#include "grainflow/render/synthetic_flow.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "grainflow/tracking/track.hpp"

using namespace grainflow;
using namespace grainflow::render;
namespace fs = std::filesystem;

namespace {

using test::scratch;

constexpr double kSpeed = 20.0;  // mm/s, as data_samples/scenarios/small_slice.yaml
constexpr double kDt = 0.003;    // s between frames: 0.06 mm = 1 px of punch travel per frame at 60 µm/px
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
      if (inside_punch(flow, x, y + 0.5) || inside_punch(flow, x - 0.5, y) || inside_punch(flow, x + 0.5, y)) continue;
      x0.push_back(x), y0.push_back(y), z0.push_back(0.5 + layer);
    }
  }
  const std::size_t n = x0.size();
  nscd::SimWriter writer = nscd::SimWriter::create(path,
                                                   test::sim_info(n, {60, 30, 3, flow.punch_width_mm, 20, 3}, kSpeed,
                                                                  "# analytic motion for the render round-trip test\n"),
                                                   nscd::SimParameters{});
  std::vector<double> x = x0, y = y0;
  for (int k = 0; k < kFrames; ++k) {
    SimFrame f;
    f.step = k;
    f.time_s = k * kDt;
    f.punch_bottom_y_mm = -kSpeed * f.time_s;
    f.position_mm.resize(3 * n);
    f.velocity_mm_s.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      double u, v;
      punch_flow_velocity(flow, x[i], y[i], u, v);
      // Lab frame: the punch-frame position shifted by y_p, the velocity by the punch's −v_p.
      f.position_mm[3 * i] = x[i], f.position_mm[3 * i + 1] = y[i] + f.punch_bottom_y_mm,
                        f.position_mm[3 * i + 2] = z0[i];
      f.velocity_mm_s[3 * i] = u, f.velocity_mm_s[3 * i + 1] = v - kSpeed, f.velocity_mm_s[3 * i + 2] = 0;
    }
    test::write_frame(writer, f, kSpeed);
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

TEST_CASE("render → track gives back the projected positions and velocities", "[render][validation][slow_under_asan]") {
  PunchFlowParams flow;
  flow.punch_width_mm = 15.0;
  flow.transition_mm = 5.0;
  flow.punch_speed_mm_s = kSpeed;
  const fs::path sim = analytic_sim(flow);
  RenderParams rp = read_render_params(
      ConfigDocument::from_string("camera: { pixel_size_mm: 0.06, field_of_view_mm: [36, 18], center_mm: [0, -6], "
                                  "frame: punch, fps: 0 }\n"
                                  "render: { look: { noise: 0.01, vignetting: 0.1 } }\n",
                                  "render.yaml"),
      sim_camera(sim));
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

  SimReader reader(sim);
  CameraModel cam;
  cam.pixel_size_mm = 0.06, cam.width_px = 600, cam.height_px = 300, cam.centre_x_mm = 0, cam.centre_y_mm = -6;
  cam.punch_frame = true, cam.view = CameraView::glass, cam.glass_depth_mm = 1.0;
  double sq_pos = 0, sq_vel = 0, mean_dx = 0, mean_dy = 0;
  std::size_t big = 0;
  std::size_t n_pos = 0, n_vel = 0, truth_total = 0;
  const double vp_px = kSpeed * kDt / 0.06;  // punch speed in px/frame
  // Projected positions of every sphere in every frame (all spheres, not only the visible ones).
  const std::size_t n = reader.info().particle_count;
  std::vector<std::vector<double>> px(kFrames), py(kFrames);
  for (int k = 0; k < kFrames; ++k) {
    const SimFrame f = reader.frame(std::size_t(k));
    for (std::size_t i = 0; i < n; ++i) {
      px[k].push_back(0.5 * (cam.width_px - 1) + f.position_mm[3 * i] / 0.06);
      py[k].push_back(0.5 * (cam.height_px - 1) - (f.position_mm[3 * i + 1] - f.punch_bottom_y_mm + 6.0) / 0.06);
    }
  }
  const int span = tc.velocity.frame_span, back = span / 2, ahead = span - span / 2;
  for (int k = 0; k < kFrames; ++k) {
    const SimFrame f = reader.frame(std::size_t(k));
    std::vector<VisibleSphere> truth =
        project_visible(cam, f.position_mm, f.punch_bottom_y_mm, reader.info().radius_mm);
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < tracks.rows(); ++r)
      if (tracks.frame[r] == k) rows.push_back(r);
    for (const VisibleSphere& s : truth) {
      // Balls cut by the image border have a biased centroid in any tracker: judge the whole ones.
      if (s.x_px < 10 || s.y_px < 10 || s.x_px > 589 || s.y_px > 289) continue;
      // The prescribed motion is not a contact dynamics: where its shear has pushed two balls into each other,
      // their images merge. Real spheres never overlap, so judge the balls that touch no other.
      bool overlaps = false;
      for (const VisibleSphere& o : truth)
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
  INFO("matched " << n_pos << " of " << truth_total << "; RMS position error " << rms_pos << " px; RMS velocity error "
                  << rms_vel << " v_p over " << n_vel);
  REQUIRE(double(n_pos) > 0.95 * double(truth_total));
  REQUIRE(n_vel > truth_total / 3);
  REQUIRE(rms_pos < 0.05);
  REQUIRE(rms_vel < 0.02);
  WARN("render round trip: RMS position error " << rms_pos << " px, velocity " << rms_vel << " v_p");
}

TEST_CASE("render rejects bad config and bad files", "[render]") {
  const CameraSpec scenario;
  const auto read = [&](const char* yaml) {
    return read_render_params(ConfigDocument::from_string(yaml, "r.yaml"), scenario);
  };
  REQUIRE_THROWS_WITH(read("render: { look: { bit_depth: 12 } }\n"),
                      Catch::Contains("bit_depth") && Catch::Contains("8 or 16"));
  REQUIRE_THROWS_WITH(read("camera: { view: side }\n"), Catch::Contains("camera.view"));
  REQUIRE_THROWS_WITH(read("render: { seed: 3, colour: red }\n"), Catch::Contains("colour"));
  // The camera's keys are the scenario's `camera` block's, no longer the render block's.
  REQUIRE_THROWS_WITH(read("render: { pixel_size_mm: 0.1 }\n"), Catch::Contains("render.pixel_size_mm"));
  REQUIRE_THROWS_WITH(read("camera: { fps: -1 }\n"), Catch::Contains("camera.fps"));
  // fps 0 (sim.h5's own rate) is a render choice; a scenario describes a recording and needs a rate.
  REQUIRE(read("camera: { fps: 0 }\n").camera.fps == 0.0);
  auto r = test::run_cli("render --quiet /nonexistent/sim.h5 -o '" + scratch("never").string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 2);
  REQUIRE(r.output.find("/nonexistent/sim.h5") != std::string::npos);
  REQUIRE_FALSE(fs::exists(scratch("never")));
}

namespace {

// Four sim.h5 frames 2⁻⁷ s apart (binary-exact times: rendering at 128 or 64 fps meets the file's frames exactly,
// without interpolation) of three static spheres at the glass and one deeper sphere, with the punch moving down
// at 2 mm/s; `scenario_yaml` is the scenario stored with them, whose `camera` block is under test.
constexpr double kCamDt = 1.0 / 128.0;
constexpr double kCamSpeed = 2.0;
const std::vector<double> kCamPositions = {-2.0, -3.0, 0.5,   // 0
                                           1.5,  -4.5, 0.5,   // 1
                                           3.0,  -2.0, 0.5,   // 2
                                           0.0,  -3.5, 2.5};  // 3: behind the first layer, never seen in view glass

fs::path camera_sim(const std::string& name, const std::string& scenario_yaml) {
  const fs::path path = scratch(name);
  const std::size_t n = kCamPositions.size() / 3;
  nscd::SimWriter writer = nscd::SimWriter::create(
      path, test::sim_info(n, {20, 10, 3, 4, 5, 3}, kCamSpeed, scenario_yaml), nscd::SimParameters{});
  for (int k = 0; k < 4; ++k) {
    SimFrame f;
    f.step = k;
    f.time_s = k * kCamDt;
    f.punch_bottom_y_mm = -kCamSpeed * f.time_s;
    f.position_mm = kCamPositions;
    f.velocity_mm_s.assign(3 * n, 0.0);
    test::write_frame(writer, f, kCamSpeed);
  }
  writer.flush();
  return path;
}

// The camera a block describes, by hand (docs/nscd.md, "Camera model"), not through camera.cpp.
struct HandCamera {
  double pixel_mm, fov_x_mm, fov_y_mm, centre_x_mm, centre_y_mm;
  bool punch_frame;
  double fps;
};

// Frame i as that camera sees it: the first-layer discs at x_px = (W − 1)/2 + (x − c_x)/p,
// y_px = (H − 1)/2 − (y' − c_y)/p, drawn by tracking's generator with the render block's defaults.
tracking::Image expected_frame(const HandCamera& c, std::size_t i) {
  const int w = int(std::lround(c.fov_x_mm / c.pixel_mm)), h = int(std::lround(c.fov_y_mm / c.pixel_mm));
  const double y_punch = -kCamSpeed * double(i) / c.fps;
  std::vector<tracking::Disc> discs;
  for (std::size_t s = 0; s < 3; ++s) {  // sphere 3 lies deeper than one diameter
    const double y = kCamPositions[3 * s + 1] - (c.punch_frame ? y_punch : 0.0);
    discs.push_back({0.5 * (w - 1) + (kCamPositions[3 * s] - c.centre_x_mm) / c.pixel_mm,
                     0.5 * (h - 1) - (y - c.centre_y_mm) / c.pixel_mm, 0.5 / c.pixel_mm});
  }
  const RenderParams defaults;
  return tracking::render_balls(discs, w, h, defaults.look, defaults.sensor, 1ULL * 1000003ULL + i);
}

std::vector<tracking::Image> render_all(const fs::path& sim, const std::string& config_yaml, RenderSummary& summary) {
  const RenderParams p = read_render_params(ConfigDocument::from_string(config_yaml, "render.yaml"), sim_camera(sim));
  std::vector<tracking::Image> images;
  RenderSink sink;
  sink.take = [&](std::size_t, double, const tracking::Image& image) { images.push_back(image); };
  summary = render_images(sim, p, sink, RunOptions{true, 1});
  return images;
}

void check_frames(const std::vector<tracking::Image>& got, const HandCamera& c, std::size_t frames) {
  REQUIRE(got.size() == frames);
  for (std::size_t i = 0; i < frames; ++i) {
    const tracking::Image want = expected_frame(c, i);
    INFO("frame " << i);
    REQUIRE(got[i].width == want.width);
    REQUIRE(got[i].height == want.height);
    REQUIRE(got[i].pixels == want.pixels);  // bit for bit: the same discs through the same generator
  }
}

}  // namespace

TEST_CASE("the scenario's camera block drives the rendered frames, as computed by hand", "[render][camera]") {
  // Two runs that differ only in the camera block of the scenario stored in sim.h5.
  const fs::path lab = camera_sim("camera_lab.h5",
                                  "camera: { pixel_size_mm: 0.1, fps: 128, field_of_view_mm: [12, 8], "
                                  "center_mm: [0, -3], frame: lab, view: glass }\n");
  const fs::path punch = camera_sim("camera_punch.h5",
                                    "camera: { pixel_size_mm: 0.05, fps: 64, field_of_view_mm: [10, 6], "
                                    "center_mm: [1, -2.5], frame: punch, view: glass }\n");
  RenderSummary s;
  const std::vector<tracking::Image> a = render_all(lab, "", s);
  CHECK(s.width_px == 120);
  CHECK(s.height_px == 80);
  CHECK(s.fps == 128.0);
  CHECK(s.mean_visible_spheres == 3.0);
  check_frames(a, {0.1, 12, 8, 0, -3, false, 128}, 4);

  // Half the pixel size, another centre, the punch frame, half the rate: other frames, each as computed.
  const std::vector<tracking::Image> b = render_all(punch, "", s);
  CHECK(s.width_px == 200);
  CHECK(s.height_px == 120);
  CHECK(s.fps == 64.0);
  // The punch's face (y' = 0) on row (H − 1)/2 + c_y/p = 59.5 − 50, its axis on column 99.5 − 20.
  CHECK(s.origin_x_px == Approx(79.5).margin(1e-12));
  CHECK(s.origin_y_px == Approx(9.5).margin(1e-12));
  check_frames(b, {0.05, 10, 6, 1, -2.5, true, 64}, 2);
  REQUIRE(b[1].pixels != b[0].pixels);  // in the punch frame the static balls stream upwards

  // A render config's `camera` keys go over the scenario's; the keys it leaves out stay the scenario's.
  const std::vector<tracking::Image> c = render_all(punch, "camera: { center_mm: [0, -3], fps: 0 }\n", s);
  CHECK(s.fps == 128.0);  // fps 0: one image per sim.h5 frame
  check_frames(c, {0.05, 10, 6, 0, -3, true, 128}, 4);

  // The CLI renders with the scenario's camera when no config is given.
  const fs::path out = scratch("camera_cli");
  const auto r = test::run_cli("render --quiet '" + punch.string() + "' -o '" + out.string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(fs::exists(out / "run.yaml"));
  const tracking::Image first = tracking::read_image(out / "frames" / "frame_00000.png");
  CHECK(first.width == 200);
  CHECK(first.height == 120);
}
