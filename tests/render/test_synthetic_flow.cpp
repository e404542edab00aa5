// SPDX-License-Identifier: MIT
// The analytic punch flow (render/synthetic_flow.hpp): the ground truth of the comparison's and θ's tests.
#include <catch2/catch.hpp>

#include <cmath>

#include "grainflow/render/synthetic_flow.hpp"

using namespace grainflow;
using namespace grainflow::render;

TEST_CASE("the analytic punch flow is at rest in the wedge, divergence-free and uniform far away", "[render]") {
  PunchFlowParams flow;
  flow.punch_speed_mm_s = 0.5;
  double u, v;
  punch_flow_velocity(flow, 0.0, -1.0, u, v);  // inside the wedge
  REQUIRE(u == 0.0);
  REQUIRE(v == 0.0);
  punch_flow_velocity(flow, 0.0, -40.0, u, v);  // far below
  REQUIRE(u == Approx(0.0).margin(1e-12));
  REQUIRE(v == Approx(0.5));
  // ∂u/∂x + ∂v/∂y = 0 (stream function), checked by central differences outside the dead region.
  const double h = 1e-5;
  for (double x : {-25.0, -19.0, -12.0, 5.0, 18.5, 22.0})
    for (double y : {-12.0, -6.0, -2.0, 3.0}) {
      if (std::abs(x) <= 17.5 && y > -8.0) continue;
      double up, vp, um, vm, uq, vq, un, vn;
      punch_flow_velocity(flow, x + h, y, up, vp);
      punch_flow_velocity(flow, x - h, y, um, vm);
      punch_flow_velocity(flow, x, y + h, uq, vq);
      punch_flow_velocity(flow, x, y - h, un, vn);
      REQUIRE((up - um) / (2 * h) + (vq - vn) / (2 * h) == Approx(0.0).margin(1e-5));
    }
}
