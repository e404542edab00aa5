// SPDX-License-Identifier: MIT
// θ checked absolutely through the whole camera path: the analytic punch flow with a wedge of known base angle →
// synthetic frames (1.5 % noise, touching 1 mm balls at 0.08 mm/px) → grainflow's tracker with only diameter_px
// given → the kinematics stage with its default stagnation keys. docs/BENCHMARKS.md has the full study.
#include <catch2/catch.hpp>

#include <cmath>

#include "../support/scratch.hpp"
#include "grainflow/pipeline/theta_check.hpp"

using namespace grainflow;

namespace {
struct Case {
  double angle_deg, transition_d, window_mm;
  int windows;
};
}  // namespace

TEST_CASE(
    "theta through the camera path is the built wedge angle within 1.5 deg in every window (flank), 3 deg on "
    "average (corners)",
    "[compare][theta][validation][slow_under_asan]") {
  // Every built angle, transitions from 1 to 8 d and windows from 0.5 to 5 mm of travel, each at least once.
  double corners_error = 0;
  int corners_windows = 0;
  const Case cases[] = {{15.0, 8.0, 0.5, 3}, {21.8, 4.0, 1.0, 3}, {21.8, 8.0, 5.0, 2},
                        {35.0, 1.0, 2.0, 2}, {50.0, 2.0, 0.5, 3}, {50.0, 8.0, 2.0, 2}};
  for (const Case& c : cases) {
    pipeline::ThetaLoopParams p;
    p.wedge_angle_deg = c.angle_deg, p.transition_d = c.transition_d, p.windows = c.windows;
    p.stagnation.window_mm = c.window_mm;
    p.tracking_yaml = "tracking: { diameter_px: 13 }\n";  // a user's whole tracking config: the ball size
    const auto r = pipeline::run_theta_loop(p, test::scratch("theta_loop"), RunOptions{true, 0});
    INFO("built " << c.angle_deg << " deg, transition " << c.transition_d << " d, window " << c.window_mm << " mm; "
                  << r.features_per_frame << " features per frame for " << r.balls_per_frame << " balls");
    REQUIRE(r.windows.size() == std::size_t(c.windows));
    CHECK(r.warnings.empty());
    for (const auto& w : r.windows) {
      INFO("window at Y = " << w.penetration_mm << " mm: flank " << w.theta_flank_deg << " ± " << w.theta_sd_deg
                            << " (left " << w.theta_left_deg << ", right " << w.theta_right_deg << "), area "
                            << w.theta_area_deg << ", corners " << w.theta_corners_deg << "; " << w.stationary
                            << " stationary of " << w.candidates);
      REQUIRE(w.valid);
      CHECK(w.theta_deg == w.theta_flank_deg);
      CHECK(std::abs(w.theta_deg - c.angle_deg) < 1.5);
      CHECK(w.theta_sd_deg < 2.0);
      corners_error += std::abs(w.theta_corners_deg - c.angle_deg), ++corners_windows;
    }
  }
  // The paper's three-particle reading: within 3 deg on average over every window of every case.
  INFO("corners: mean |error| " << corners_error / corners_windows << " deg over " << corners_windows << " windows");
  CHECK(corners_error / corners_windows < 3.0);
}
