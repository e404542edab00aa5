// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/velocity.hpp"

using namespace grainflow;

TEST_CASE("velocity: displacement over frame_span frames, centred, sliding at track ends", "[velocity]") {
  // Particle 0: x = 2 + 0.5 f + 0.01 f² over frames 0..29 (accelerating), y = 7 − 0.25 f.
  // For a quadratic, the difference quotient over [a, b] is the velocity at the window's midpoint exactly.
  TrackTable t;
  for (long long f = 0; f < 30; ++f) t.push_back(f, 0, 2 + 0.5 * f + 0.01 * f * f, 7 - 0.25 * f);
  t.push_back(3, -1, 1.0, 1.0);                                         // unlinked row
  for (long long f = 0; f < 5; ++f) t.push_back(f, 1, double(f), 0.0);  // too short a track
  compute_track_velocities(t, 15);
  for (std::size_t r = 0; r < 30; ++r) {
    const long long f = t.frame[r];
    long long a = f - 7, b = f + 8;
    if (a < 0) a = 0, b = 15;
    if (b > 29) b = 29, a = 14;
    const double mid = 0.5 * double(a + b);
    INFO("frame " << f);
    CHECK(t.u[r] == Approx(0.5 + 0.02 * mid).epsilon(1e-12));
    CHECK(t.v[r] == Approx(-0.25).epsilon(1e-12));
  }
  CHECK(std::isnan(t.u[30]));
  for (std::size_t r = 31; r < t.rows(); ++r) CHECK(std::isnan(t.u[r]));
}

TEST_CASE("velocity: memory gaps use the nearest frames and the true elapsed time", "[velocity]") {
  TrackTable t;
  for (long long f : {0, 1, 2, 4, 5, 6, 7, 9, 10}) t.push_back(f, 5, 3.0 * double(f), 0.0);
  compute_track_velocities(t, 4);
  for (std::size_t r = 0; r < t.rows(); ++r) CHECK(t.u[r] == Approx(3.0));
}

TEST_CASE("velocity: even spans are centred; mm/s conversion flips y", "[velocity]") {
  TrackTable t;
  for (long long f = 0; f < 10; ++f) t.push_back(f, 0, 0.1 * double(f * f), 0.0);
  compute_track_velocities(t, 2);
  CHECK(t.u[5] == Approx(0.1 * (36 - 16) / 2.0));  // window [4, 6] centred on 5: 2·0.1·5
  CameraParams cam;
  cam.pixel_size_mm = 0.06;
  cam.fps = 50;
  const auto [u, v] = to_physical_mm_s(1.0, 2.0, cam);
  CHECK(u == Approx(3.0));
  CHECK(v == Approx(-6.0));  // +y rows (down the image) is −y in the paper's axes
  auto doc = ConfigDocument::from_string("velocity: {frame_span: 0}\n", "v.yaml");
  CHECK_THROWS_WITH(read_velocity_params(doc), Catch::Contains("frame_span"));
}
