// SPDX-License-Identifier: MIT
// Gridded fields (the rate measures are the kinematics stage's: tests/kinematics; the analytic flow is render's).
#include <catch2/catch.hpp>

#include <cmath>

#include "grainflow/compare/fields.hpp"

using namespace grainflow;
using namespace grainflow::compare;

TEST_CASE("grid_fields bins tracked velocities into the punch frame in mm/s", "[compare]") {
  TrackTable t;
  t.pixel_size_mm = 0.1;
  t.fps = 10.0;
  t.punch_speed_mm_s = 1.0;
  // Two particles in one cell, image velocity (u, v) = (0.5, −1) px/frame → (0.5, +1)·0.1·10 mm/s (y flipped).
  for (int f = 0; f < 3; ++f) {
    t.push_back(f, 0, 105.0, 195.0);
    t.push_back(f, 1, 106.0, 196.0);
  }
  for (std::size_t r = 0; r < t.rows(); ++r) t.u[r] = 0.5, t.v[r] = -1.0;
  ViewGeometry view{100.0, 200.0, 0.0};
  GridSpec grid{0.0, 0.0, 1.0, 2, 2};
  GridField g = grid_fields(t, view, grid, 0, 2, 2.0);  // 2 particles per frame: enough
  REQUIRE(g.samples[g.index(0, 0)] == 6);
  REQUIRE(g.u_mm_s[g.index(0, 0)] == Approx(0.5));
  REQUIRE(g.v_mm_s[g.index(0, 0)] == Approx(1.0));
  REQUIRE(std::isnan(g.u_mm_s[g.index(1, 1)]));
  REQUIRE(std::isnan(g.vorticity[g.index(0, 0)]));  // the rates are kinematics', filled by the report
  // Frames outside the window are ignored: one frame gives 2 samples, as many per frame as before.
  GridField one = grid_fields(t, view, grid, 1, 1, 2.0);
  REQUIRE(one.samples[one.index(0, 0)] == 2);
  REQUIRE(one.u_mm_s[one.index(0, 0)] == Approx(0.5));
  // Fewer particles per frame than the material rule asks for: no value (a sparse spurious feature).
  GridField sparse = grid_fields(t, view, grid, 0, 2, 2.5);
  REQUIRE(std::isnan(sparse.u_mm_s[sparse.index(0, 0)]));
  // Even and odd frames (the split halves of the self-consistency figures).
  REQUIRE(grid_fields(t, view, grid, 0, 2, 2.0, 0).samples[g.index(0, 0)] == 4);
  REQUIRE(grid_fields(t, view, grid, 0, 2, 2.0, 1).samples[g.index(0, 0)] == 2);
}
