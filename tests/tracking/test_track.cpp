// SPDX-License-Identifier: MIT
// End to end: rendered frames of a dense sheared packing → track_frames → right links and velocities.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/track.hpp"
#include "test_track_support.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {
TrackConfig config_for(double search_range_px) {
  auto doc = ConfigDocument::from_string(
      "camera: {pixel_size_mm: 0.06, fps: 50}\n"
      "punch: {speed_mm_s: 0.2}\n"
      "tracking: {diameter_px: 17, separation_px: 11}\n"
      "linking: {search_range_px: " +
          std::to_string(search_range_px) +
          ", memory: 2}\n"
          "velocity: {frame_span: 2}\n",
      "e2e.yaml");
  return read_track_config(doc);
}
}  // namespace

namespace {
// Render 8 frames of a sheared, swirling dense packing whose fastest ball moves `max_step` diameters per frame,
// track them with search range `range` diameters, and check links and velocities against the truth.
void check_rendered(double max_step, double range) {
  test::ScratchDir dir("track-e2e");
  const double d = 15.0;
  FlowField flow;
  flow.y0_px = 150;
  flow.shear_per_frame = 0.012;  // ±1.8 px/frame at the top and bottom
  flow.swirl_amplitude_px = 2.0;
  flow.swirl_wavelength_px = 300;
  double vmax = 0;
  for (double y = 0; y <= 300; y += 5)
    for (double x = 0; x <= 420; x += 5) {
      double u, v;
      flow.velocity(x, y, u, v);
      vmax = std::max(vmax, std::hypot(u, v));
    }
  flow.shear_per_frame *= max_step * d / vmax;
  flow.swirl_amplitude_px *= max_step * d / vmax;
  const int n_frames = 8;
  const auto truth = test::write_ball_frames(dir.path(), n_frames, 420, 300, d, flow, 11);
  const TrackConfig cfg = config_for(range * d);
  TrackSummary summary;
  const TrackTable t = track_frames(dir.path(), cfg, RunOptions{true, 2}, &summary);
  CHECK(summary.frames == std::size_t(n_frames));
  CHECK(t.config.find("search_range_px") != std::string::npos);
  CHECK(t.pixel_size_mm == 0.06);
  CHECK(t.fps == 50);
  CHECK(t.punch_speed_mm_s == 0.2);

  // Match each feature to the nearest true disc (within 2 px) of its frame.
  std::map<std::pair<long long, std::size_t>, long long> id_of;  // (frame, true disc) → particle id
  std::size_t matched = 0, interior = 0;
  std::vector<double> vel_err;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const auto& discs = truth[std::size_t(t.frame[r])];
    std::size_t best = 0;
    double best_d2 = 1e30;
    for (std::size_t i = 0; i < discs.size(); ++i) {
      const double dx = discs[i].x_px - t.x[r], dy = discs[i].y_px - t.y[r], d2 = dx * dx + dy * dy;
      if (d2 < best_d2) best_d2 = d2, best = i;
    }
    if (best_d2 > 4.0) continue;
    ++matched;
    id_of[{t.frame[r], best}] = t.particle[r];
    // Velocities over frame_span 2: the window [f − 1, f + 1] inside the sequence; compare with the true chord
    // (balls clear of the border, whose tracks are not cut short).
    const long long f = t.frame[r];
    auto inside = [&](const Disc& q) {
      return q.x_px > 2 * d && q.x_px < 420 - 2 * d && q.y_px > 2 * d && q.y_px < 300 - 2 * d;
    };
    if (!std::isnan(t.u[r]) && f >= 1 && f + 1 < n_frames && inside(truth[std::size_t(f - 1)][best]) &&
        inside(truth[std::size_t(f + 1)][best])) {
      const Disc& a = truth[std::size_t(f - 1)][best];
      const Disc& b = truth[std::size_t(f + 1)][best];
      const double u = 0.5 * (b.x_px - a.x_px), v = 0.5 * (b.y_px - a.y_px);
      vel_err.push_back(std::hypot(t.u[r] - u, t.v[r] - v));
    }
  }
  // Truth discs well inside the image are all found.
  for (const auto& disc : truth[0])
    if (disc.x_px > d && disc.x_px < 420 - d && disc.y_px > d && disc.y_px < 300 - d) ++interior;
  std::size_t links = 0, right = 0;
  for (long long f = 0; f + 1 < n_frames; ++f)
    for (std::size_t i = 0; i < truth[0].size(); ++i) {
      auto a = id_of.find({f, i}), b = id_of.find({f + 1, i});
      if (a == id_of.end() || b == id_of.end()) continue;
      ++links;
      right += a->second == b->second && a->second >= 0;
    }
  INFO("matched " << matched << " of " << t.rows() << " rows; links " << links << ", right " << right);
  CHECK(double(matched) >= 0.97 * double(t.rows()));
  CHECK(double(links) >= 0.95 * double(interior) * (n_frames - 1));
  CHECK(double(right) >= 0.999 * double(links));
  REQUIRE(vel_err.size() > 1000);
  // Robust statistics: advect() does not resolve overlaps, so at 0.5 d per frame a few balls overlap in the
  // later frames and their detected centres (not the links) are off by up to a pixel.
  std::sort(vel_err.begin(), vel_err.end());
  const double median = vel_err[vel_err.size() / 2], p95 = vel_err[vel_err.size() * 95 / 100];
  INFO("velocity error: median " << median << ", 95th percentile " << p95 << " px/frame");
  CHECK(median < 0.03);
  CHECK(p95 < 0.08);

  // Deterministic: one thread gives exactly the same table.
  const TrackTable t1 = track_frames(dir.path(), cfg, RunOptions{true, 1});
  CHECK(t1.x == t.x);
  CHECK(t1.particle == t.particle);
}
}  // namespace

TEST_CASE("track_frames on rendered frames of a sheared, swirling dense packing", "[track][validation]") {
  SECTION("0.3 d per frame") { check_rendered(0.3, 0.5); }
  SECTION("0.5 d per frame") { check_rendered(0.5, 0.75); }
}

TEST_CASE("track_frames with align: shift: material at rest streams upwards at the punch speed", "[track][align]") {
  // Balls at rest in the lab; the punch moves down the image at 0.2 mm/s, i.e. 1.25 px/frame at 0.04 mm/px and
  // 4 fps. In the punch frame every ball must move up the image: v = −1.25 px/frame, u = 0.
  test::ScratchDir dir("track-align");
  FlowField rest;
  test::write_ball_frames(dir.path(), 6, 200, 160, 15.0, rest, 21);
  auto doc = ConfigDocument::from_string(
      "camera: {pixel_size_mm: 0.04, fps: 4}\n"
      "punch: {speed_mm_s: 0.2, align: shift}\n"
      "tracking: {diameter_px: 17, separation_px: 11}\n"
      "linking: {search_range_px: 5}\n"
      "velocity: {frame_span: 2}\n"
      "input: {interpolation: cubic}\n",
      "align.yaml");
  const TrackTable t = track_frames(dir.path(), read_track_config(doc), RunOptions{true, 2});
  std::size_t n = 0;
  double su = 0, sv = 0;
  for (std::size_t r = 0; r < t.rows(); ++r)
    if (!std::isnan(t.v[r]) && t.y[r] > 20 && t.y[r] < 140 && t.x[r] > 15 && t.x[r] < 185)
      su += t.u[r], sv += t.v[r], ++n;
  REQUIRE(n > 100);
  CHECK(sv / double(n) == Approx(-1.25).margin(0.02));
  CHECK(su / double(n) == Approx(0.0).margin(0.02));
}

TEST_CASE("track_frames stops at a frame boundary when interrupted, and rejects unknown blocks", "[track]") {
  test::ScratchDir dir("track-interrupt");
  FlowField rest;
  test::write_ball_frames(dir.path(), 3, 120, 100, 15.0, rest, 2);
  const TrackConfig cfg = read_track_config(ConfigDocument("<defaults>"));
  set_interrupt_requested(true);
  CHECK_THROWS_AS(track_frames(dir.path(), cfg, RunOptions{true, 2}), Interrupted);
  set_interrupt_requested(false);
  CHECK_NOTHROW(track_frames(dir.path(), cfg, RunOptions{true, 2}));
  auto doc = ConfigDocument::from_string("simulation: {steps: 3}\n", "x.yaml");
  CHECK_THROWS_WITH(read_track_config(doc), Catch::Contains("simulation") && Catch::Contains("linking"));
  auto doc2 = ConfigDocument::from_string("input: {roi: [1, 2, 3]}\n", "x.yaml");
  CHECK_THROWS_WITH(read_track_config(doc2), Catch::Contains("roi"));
}
