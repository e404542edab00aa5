// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>

#include "../support/packing.hpp"
#include "grainflow/kinematics/kinematics.hpp"

using namespace grainflow;
using namespace grainflow::kinematics;

namespace {
// A jittered packing under a punch of half-width D = D_d particle diameters, in image coordinates with the
// punch's bottom-face midpoint at (cx, by).
struct Scene {
  double d = 10, D, cx, by;
  test::Packing packing;
};
}  // namespace

TEST_CASE("theta of a stationary triangle inside a uniformly moving packing", "[features][validation]") {
  const double d = 10, D = 100 * d;
  for (double theta0 : {20.0, 32.5, 45.0}) {  // base angles (flank against the punch face)
    // Material below the punch: X in [−2, 2], Y in [−2, 0] (image: x = cx + X·D, y = by − Y·D).
    const double cx = 2 * D, by = 0;
    const auto p = test::jittered_packing({4 * D, 2 * D}, d, 0.1, 21);
    const double apex_depth = D * std::tan(theta0 * M_PI / 180);  // flanks at θ0 to the face, apex below its middle
    FieldsTable t;
    for (int frame : {0, 99})
      for (std::size_t i = 0; i < p.x.size(); ++i) {
        const double X = (p.x[i] - cx) / D, depth = (p.y[i] - by);
        const bool inside = depth <= apex_depth * (1 - std::abs(X));
        const double dy = (frame == 99 && !inside) ? -3 * d : 0.0;  // material streams upwards past the zone
        t.push_back(frame, static_cast<long long>(i), p.x[i], p.y[i] + dy, 0, 0);
      }
    PunchFrame punch;
    punch.centre_x = cx, punch.bottom_y = by, punch.half_width = D, punch.y_down = true;
    StagnationParams params;
    const auto w = find_stagnation_zones(t, params, punch, d);
    REQUIRE(w.size() == 1);
    REQUIRE(w[0].valid);
    INFO("constructed " << theta0 << " area " << w[0].theta_area_deg << " corners " << w[0].theta_corners_deg);
    CHECK(std::abs(w[0].theta_area_deg - theta0) < 1.0);
    CHECK(std::abs(w[0].theta_corners_deg - theta0) < 1.0);
    CHECK(w[0].theta_deg == w[0].theta_area_deg);  // the default method
    CHECK(w[0].area_D2 == Approx(std::tan(theta0 * M_PI / 180)).epsilon(0.03));
    CHECK(w[0].start_frame == 0);
    CHECK(w[0].end_frame == 99);
    const auto avg = average_theta(w, params);
    REQUIRE(avg.size() == 1);
    CHECK(avg[0].theta_deg == Approx(w[0].theta_deg));
    params.method = "corners";
    CHECK(find_stagnation_zones(t, params, punch, d)[0].theta_deg == w[0].theta_corners_deg);
  }
}

TEST_CASE("theta by area is 0 when nothing under the punch moves with it; by corners it is undefined",
          "[features]") {
  const double d = 10, D = 20 * d, cx = 2 * D, by = 0;
  const auto p = test::jittered_packing({4 * D, 2 * D}, d, 0.1, 5);
  FieldsTable t;
  for (int frame : {0, 99})
    for (std::size_t i = 0; i < p.x.size(); ++i)
      t.push_back(frame, static_cast<long long>(i), p.x[i], p.y[i] + (frame == 99 ? -3 * d : 0.0), 0, 0);
  PunchFrame punch;
  punch.centre_x = cx, punch.bottom_y = by, punch.half_width = D, punch.y_down = true;
  StagnationParams params;
  const auto w = find_stagnation_zones(t, params, punch, d);
  REQUIRE(w.size() == 1);
  CHECK(w[0].stationary == 0);
  CHECK(w[0].candidates > 100);
  CHECK(w[0].valid);
  CHECK(w[0].theta_deg == 0.0);
  CHECK(std::isnan(w[0].theta_corners_deg));
  params.method = "corners";
  CHECK_FALSE(find_stagnation_zones(t, params, punch, d)[0].valid);
}

TEST_CASE("stagnation.method accepts area and corners only", "[features][config]") {
  CHECK(read_stagnation_params(ConfigDocument::from_string("stagnation: { method: corners }\n", "k.yaml")).method ==
        "corners");
  CHECK_THROWS_WITH(read_stagnation_params(ConfigDocument::from_string("stagnation: { method: apex }\n", "k.yaml")),
                    Catch::Matchers::Contains("method"));
}

TEST_CASE("theta is averaged over groups of windows and reported against penetration", "[features]") {
  std::vector<StagnationWindow> w(5);
  for (std::size_t i = 0; i < w.size(); ++i) w[i].valid = true, w[i].theta_deg = 80 + static_cast<double>(i), w[i].penetration_mm = static_cast<double>(i);
  w[4].valid = false;
  StagnationParams params;
  params.windows = 2;
  const auto a = average_theta(w, params);
  REQUIRE(a.size() == 2);  // the third group has no valid window
  CHECK(a[0].theta_deg == Approx(80.5));
  CHECK(a[0].theta_std_deg == Approx(std::sqrt(0.5)));
  CHECK(a[1].penetration_mm == Approx(2.5));
  PunchFrame punch;
  punch.punch_speed_mm_s = 0.2, punch.frame_interval_s = 0.02, punch.start_frame = 10;
  CHECK(punch.penetration_mm(110) == Approx(0.4));
  CHECK(punch.penetration_mm(5) == 0.0);
}

TEST_CASE("vortex centres of an analytic counter-rotating pair are found within 0.5 d", "[features][validation]") {
  const double d = 10, D = 20 * d;
  const double cx = 3 * D, by = D;  // punch bottom face 1 D below the top of the image
  const auto p = test::jittered_packing({6 * D, 3 * D, cx - D, cx + D, by}, d, 0.1, 5);
  // Vortex centres in punch-frame coordinates (X, Y), Y up: beside the bottom edges, slightly below them.
  const double XL = -1.35, XR = 1.3, Yc = -0.3, rc = 4 * d, omega0 = 0.01;
  auto image = [&](double X, double Y) { return std::pair{cx + X * D, by - Y * D}; };
  const auto [xl, yl] = image(XL, Yc);
  const auto [xr, yr] = image(XR, Yc);
  TrackTable tracks;
  for (int frame : {0, 1})
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      tracks.push_back(frame, static_cast<long long>(i), p.x[i], p.y[i]);
      double u = 0, v = 0;
      for (auto [x0, y0, s] : {std::tuple{xl, yl, 1.0}, std::tuple{xr, yr, -1.0}}) {
        const double rx = p.x[i] - x0, ry = p.y[i] - y0;
        const double a = s * omega0 * std::exp(-(rx * rx + ry * ry) / (rc * rc));
        u += a * ry, v -= a * rx;  // ω = 2A + r A′ peaks at the centre with the sign of s
      }
      tracks.u.back() = u, tracks.v.back() = v;
    }
  tracks.pixel_size_mm = 0.06, tracks.fps = 50, tracks.punch_speed_mm_s = 0.2;
  KinematicsParams params = read_kinematics_params(ConfigDocument());
  params.gradients.diameter_px = d;
  params.punch.width_mm = 2 * D * tracks.pixel_size_mm;
  params.geometry.punch_bottom_px = {cx, by};
  const auto f = compute_fields(tracks, params, RunOptions{true, 1});
  REQUIRE(f.vortices.size() == 1);
  const auto& v = f.vortices[0];
  REQUIRE(v.left_valid);
  REQUIRE(v.right_valid);
  INFO("left (" << v.left_X << ", " << v.left_Y << ") right (" << v.right_X << ", " << v.right_Y << ")");
  CHECK(std::hypot(v.left_X - XL, v.left_Y - Yc) * D < 0.5 * d);
  CHECK(std::hypot(v.right_X - XR, v.right_Y - Yc) * D < 0.5 * d);
  CHECK(v.left_vorticity > 0);  // counter-clockwise on the image: positive (docs/kinematics.md)
  CHECK(v.right_vorticity < 0);
  // Layer profiles: three layers of 2 d under the bottom face; bins under the punch are populated, and the
  // layer mean of ω follows the sign of the nearer vortex.
  REQUIRE(f.layers.layer.size() == 3 * 60);
  long long under = 0;
  for (std::size_t k = 0; k < f.layers.layer.size(); ++k)
    if (std::abs(f.layers.x_over_D[k]) < 1) under += f.layers.count[k];
  CHECK(under > 3 * 2 * 40 * 2);  // ≈ 3 layers × 2 d × 2D wide at ~1.15 particles per d², two frames
  // The rates are in 1/s: ω at a centre is 2 Ω0 (per frame) × fps; its mean over the smoothing disc of radius
  // R = 2 d is 2 Ω0 exp(−R²/rc²) for this profile.
  CHECK(v.left_vorticity == Approx(2 * omega0 * 50 * std::exp(-0.25)).epsilon(0.15));
}
