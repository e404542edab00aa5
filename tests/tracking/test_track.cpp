// SPDX-License-Identifier: MIT
// End to end: rendered frames of a dense sheared packing → track_frames → right links and velocities.
#include <catch2/catch.hpp>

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
      "linking: {search_range_px: " + std::to_string(search_range_px) + ", memory: 2}\n"
      "velocity: {frame_span: 4}\n",
      "e2e.yaml");
  return read_track_config(doc);
}
}  // namespace

TEST_CASE("track_frames on rendered frames of a sheared, swirling dense packing", "[track][validation]") {
  test::ScratchDir dir("track-e2e");
  const double d = 15.0;
  FlowField flow;
  flow.y0_px = 150;
  flow.shear_per_frame = 0.012;  // ±1.8 px/frame at the top and bottom
  flow.swirl_amplitude_px = 2.0;
  flow.swirl_wavelength_px = 300;
  const int n_frames = 8;
  const auto truth = test::write_ball_frames(dir.path(), n_frames, 420, 300, d, flow, 11);
  const TrackConfig cfg = config_for(0.5 * d);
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
  double vel_err2 = 0;
  std::size_t vel_n = 0;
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
    if (!std::isnan(t.u[r])) {
      double u, v;
      flow.velocity(t.x[r], t.y[r], u, v);
      vel_err2 += (t.u[r] - u) * (t.u[r] - u) + (t.v[r] - v) * (t.v[r] - v);
      ++vel_n;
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
  REQUIRE(vel_n > 1000);
  // Velocities over 4 frames of a curved flow: the chord differs from the local velocity by a little.
  INFO("velocity RMS error " << std::sqrt(vel_err2 / double(vel_n)) << " px/frame");
  CHECK(std::sqrt(vel_err2 / double(vel_n)) < 0.1);

  // Deterministic: one thread gives exactly the same table.
  const TrackTable t1 = track_frames(dir.path(), cfg, RunOptions{true, 1});
  CHECK(t1.x == t.x);
  CHECK(t1.particle == t.particle);
}
