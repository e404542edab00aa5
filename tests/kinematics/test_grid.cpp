// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>

#include "../support/packing.hpp"
#include "grainflow/kinematics/kinematics.hpp"

using namespace grainflow;
using namespace grainflow::kinematics;

TEST_CASE("grid interpolation is exact for linear data inside the material and NaN in the punch", "[grid]") {
  const double d = 15;
  const test::Region region{60 * d, 40 * d, 20 * d, 40 * d, 12 * d};
  const auto p = test::jittered_packing(region, d, 0.1, 2);
  std::vector<double> val;
  for (std::size_t i = 0; i < p.x.size(); ++i) val.push_back(3 + 0.01 * p.x[i] - 0.02 * p.y[i]);
  Grid g = grid_over(p.x, p.y, 0.5 * d);
  interpolate_to_grid(p.x, p.y, val, GradientParams{}, d, g);
  std::size_t inside = 0, notch = 0;
  for (std::size_t j = 0; j < g.ny; ++j)
    for (std::size_t i = 0; i < g.nx; ++i) {
      const double x = g.x0 + static_cast<double>(i) * g.spacing, y = g.y0 + static_cast<double>(j) * g.spacing;
      const double v = g.at(i, j);
      if (std::isnan(v)) {
        continue;
      }
      REQUIRE(v == Approx(3 + 0.01 * x - 0.02 * y).epsilon(1e-12));
      ++inside;
      // No value in the punch's notch (beyond a particle radius from its walls).
      if (x > 20.5 * d && x < 39.5 * d && y < 11.5 * d) ++notch;
    }
  CHECK(notch == 0);
  CHECK(inside > 0.8 * (60 * 40 - 20 * 12) * 4);  // most of the material area at 4 nodes per d²
  // NaN data are left out, not spread.
  val[10] = std::nan("");
  interpolate_to_grid(p.x, p.y, val, GradientParams{}, d, g);
  for (double v : g.values)
    if (!std::isnan(v)) REQUIRE(std::isfinite(v));
}

TEST_CASE("strain against a lagged reference frame", "[strain]") {
  const auto p = test::jittered_packing({30 * 15.0, 20 * 15.0}, 15, 0.1, 4);
  TrackTable t;
  for (int frame = 0; frame < 4; ++frame)
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      t.push_back(frame, static_cast<long long>(i), p.x[i] + 0.01 * p.y[i] * frame, p.y[i]);
      t.u.back() = 0.01 * p.y[i], t.v.back() = 0;
    }
  auto params = read_kinematics_params(ConfigDocument::from_string("strain: {reference: lag, lag_frames: 2}\n", "t"));
  const auto f = compute_fields(t, params, {true, 1});
  std::size_t checked = 0;
  // A lag of 2 frames is a simple shear γ = 0.02 from any frame; frames 0 and 1 have no reference.
  const double g = 0.02;
  for (std::size_t i = 0; i < f.particles.rows(); ++i) {
    if (f.particles.frame[i] < 2) {
      REQUIRE((f.particles.flags[i] & kFlagStrainNoReference) != 0);
      continue;
    }
    if (f.particles.flags[i] & kStrainInvalidMask) continue;
    // E for simple shear: E_xy = γ/2, E_yy = γ²/2.
    REQUIRE(f.particles.eta[i] == Approx(std::sqrt(g * g / 4 + g * g * g * g / 12)).epsilon(1e-9));
    ++checked;
  }
  CHECK(checked > 2 * p.x.size() - 10);
}
