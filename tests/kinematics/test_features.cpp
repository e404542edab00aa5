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

namespace {
// Two frames of a jittered packing under a punch of half-width D in image coordinates (bottom-face midpoint at
// (cx, 0)): the particles inside a triangle of base angle theta0 stay, the others stream upwards by `travel`
// (the punch's travel in data units over the window), and `extra` particles are stationary strays.
struct Wedge {
  FieldsTable t;
  PunchFrame punch;
};
Wedge wedge_scene(double theta0, double d, double D, double travel, std::vector<std::pair<double, double>> extra = {}) {
  const double cx = 2 * D;
  const auto p = test::jittered_packing({4 * D, 2 * D}, d, 0.1, 21);
  const double apex_depth = D * std::tan(theta0 * M_PI / 180);
  Wedge w;
  for (int frame : {0, 99}) {
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      const double X = (p.x[i] - cx) / D, depth = p.y[i];
      const bool inside = depth <= apex_depth * (1 - std::abs(X));
      const double dy = (frame == 99 && !inside) ? -travel : 0.0;  // material streams upwards past the zone
      w.t.push_back(frame, static_cast<long long>(i), p.x[i], p.y[i] + dy, 0, 0);
    }
    for (std::size_t k = 0; k < extra.size(); ++k)
      w.t.push_back(frame, static_cast<long long>(p.x.size() + k), cx + extra[k].first * D, extra[k].second * D, 0, 0);
  }
  w.t.check_consistent();
  // Rows sorted by frame as the stage gives them (the strays were appended per frame).
  w.punch.centre_x = cx, w.punch.bottom_y = 0, w.punch.half_width = D, w.punch.y_down = true;
  // Defaults: 0.2 mm/s at 50 fps, so frames 0..99 are one 0.4 mm window; `travel` data units per 0.396 mm.
  w.punch.data_per_mm = travel / (99 * 0.2 * 0.02);
  return w;
}
}  // namespace

TEST_CASE("theta of a stationary triangle inside a uniformly moving packing, by each method",
          "[features][validation]") {
  const double d = 10, D = 100 * d;
  for (double theta0 : {20.0, 32.5, 45.0}) {  // base angles (flank against the punch face)
    const Wedge s = wedge_scene(theta0, d, D, 3 * d);
    StagnationParams params;
    std::vector<std::string> warnings;
    const auto w = find_stagnation_zones(s.t, params, s.punch, d, &warnings);
    REQUIRE(w.size() == 1);
    REQUIRE(w[0].valid);
    INFO("constructed " << theta0 << " flank " << w[0].theta_flank_deg << " (left " << w[0].theta_left_deg << ", right "
                        << w[0].theta_right_deg << ") area " << w[0].theta_area_deg << " corners "
                        << w[0].theta_corners_deg);
    CHECK(warnings.empty());
    CHECK(std::abs(w[0].theta_flank_deg - theta0) < 0.5);
    CHECK(std::abs(w[0].theta_left_deg - theta0) < 0.5);
    CHECK(std::abs(w[0].theta_right_deg - theta0) < 0.5);
    CHECK(std::abs(w[0].theta_area_deg - theta0) < 1.0);
    CHECK(std::abs(w[0].theta_corners_deg - theta0) < 1.0);
    CHECK(w[0].theta_deg == w[0].theta_flank_deg);  // the default method
    CHECK(w[0].theta_sd_deg < 0.5);
    CHECK(w[0].threshold == Approx(0.05 * 3 * d));
    // The outline's apex: below the face's midpoint at depth D tan θ0.
    CHECK(std::abs(w[0].apex_x - s.punch.centre_x) < 2 * d);
    CHECK(std::abs(w[0].apex_y - D * std::tan(theta0 * M_PI / 180)) < 2 * d);
    CHECK(w[0].start_frame == 0);
    CHECK(w[0].end_frame == 99);
    const auto avg = average_theta(w, params);
    REQUIRE(avg.size() == 1);
    CHECK(avg[0].theta_deg == Approx(w[0].theta_deg));
    CHECK(avg[0].theta_std_deg == Approx(w[0].theta_sd_deg));
    params.method = ThetaMethod::corners;
    CHECK(find_stagnation_zones(s.t, params, s.punch, d)[0].theta_deg == w[0].theta_corners_deg);
    params.method = ThetaMethod::area;
    CHECK(find_stagnation_zones(s.t, params, s.punch, d)[0].theta_deg == w[0].theta_area_deg);
  }
}

TEST_CASE("one stray stationary particle moves the flank fit by less than 0.5 deg, the corners by far more",
          "[features][validation]") {
  const double d = 10, D = 50 * d, theta0 = 21.8;
  // A stray at X = 0.1, 1.5 D deep: far below the 0.4 D apex.
  const Wedge clean = wedge_scene(theta0, d, D, 3 * d), stray = wedge_scene(theta0, d, D, 3 * d, {{0.1, 1.5}});
  const StagnationParams params;
  const auto a = find_stagnation_zones(clean.t, params, clean.punch, d)[0];
  const auto b = find_stagnation_zones(stray.t, params, stray.punch, d)[0];
  INFO("flank " << a.theta_flank_deg << " -> " << b.theta_flank_deg << ", corners " << a.theta_corners_deg << " -> "
                << b.theta_corners_deg);
  CHECK(std::abs(a.theta_flank_deg - theta0) < 0.5);
  CHECK(std::abs(b.theta_flank_deg - a.theta_flank_deg) < 0.5);
  CHECK(b.theta_corners_deg - a.theta_corners_deg > 15.0);
}

TEST_CASE("theta is 0 when nothing under the punch moves with it, with a warning; corners are undefined",
          "[features]") {
  const double d = 10, D = 20 * d, cx = 2 * D, by = 0;
  const auto p = test::jittered_packing({4 * D, 2 * D}, d, 0.1, 5);
  FieldsTable t;
  for (int frame : {0, 99})
    for (std::size_t i = 0; i < p.x.size(); ++i)
      t.push_back(frame, static_cast<long long>(i), p.x[i], p.y[i] + (frame == 99 ? -3 * d : 0.0), 0, 0);
  PunchFrame punch;
  punch.centre_x = cx, punch.bottom_y = by, punch.half_width = D, punch.y_down = true;
  punch.data_per_mm = 3 * d / (99 * 0.2 * 0.02);
  StagnationParams params;
  std::vector<std::string> warnings;
  const auto w = find_stagnation_zones(t, params, punch, d, &warnings);
  REQUIRE(w.size() == 1);
  CHECK(w[0].stationary == 0);
  CHECK(w[0].candidates > 100);
  CHECK(w[0].valid);
  CHECK(w[0].theta_deg == 0.0);
  CHECK(w[0].theta_area_deg == 0.0);
  CHECK(std::isnan(w[0].theta_corners_deg));
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::Matchers::Contains("no particle stayed with the punch") &&
                              Catch::Matchers::Contains("stationary_fraction"));
  params.method = ThetaMethod::corners;
  CHECK_FALSE(find_stagnation_zones(t, params, punch, d)[0].valid);
}

TEST_CASE(
    "stationarity scales with the punch travel: the same flow at another speed or frame rate gives the same theta",
    "[features][validation]") {
  const double d = 10, D = 50 * d;
  const Wedge s = wedge_scene(30.0, d, D, 3 * d);
  const StagnationParams params;
  const double a = find_stagnation_zones(s.t, params, s.punch, d)[0].theta_deg;
  // Ten times the speed and a tenth of the data units per mm: the same travel in data units per window...
  PunchFrame fast = s.punch;
  fast.punch_speed_mm_s *= 10, fast.data_per_mm /= 10;
  StagnationParams long_window = params;
  long_window.window_mm = 4.0;  // ... in windows of the same 100 frames
  const auto w = find_stagnation_zones(s.t, long_window, fast, d);
  REQUIRE(w.size() == 1);
  CHECK(w[0].theta_deg == Approx(a));
  CHECK(w[0].threshold == Approx(0.05 * 3 * d));
  CHECK(std::abs(a - 30.0) < 0.5);
}

TEST_CASE("a threshold under the position noise is a warning that names window_mm", "[features]") {
  const double d = 10, D = 20 * d;
  const auto p = test::jittered_packing({4 * D, 2 * D}, d, 0.1, 5);
  FieldsTable t;
  std::uint64_t state = 7;
  auto noise = [&] {  // uniform ±0.5 d jitter of every position in every frame
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * d;
  };
  for (int frame = 0; frame < 100; ++frame)
    for (std::size_t i = 0; i < p.x.size(); ++i)
      t.push_back(frame, static_cast<long long>(i), p.x[i] + noise(), p.y[i] + noise() - 0.01 * frame, 0, 0);
  PunchFrame punch;
  punch.centre_x = 2 * D, punch.bottom_y = 0, punch.half_width = D, punch.y_down = true;
  punch.data_per_mm = 1 / (99 * 0.2 * 0.02);  // 1 data unit of travel per window: a threshold of 0.15
  std::vector<std::string> warnings;
  find_stagnation_zones(t, StagnationParams{}, punch, d, &warnings);
  REQUIRE_FALSE(warnings.empty());
  CHECK_THAT(warnings[0], Catch::Matchers::Contains("position noise") && Catch::Matchers::Contains("window_mm >="));
}

TEST_CASE("stagnation keys: method is parsed once into an enum, ranges are enforced, old keys are unknown",
          "[features][config]") {
  auto read = [](const std::string& yaml) {
    return read_stagnation_params(ConfigDocument::from_string(yaml, "k.yaml"));
  };
  CHECK(read("stagnation: { method: corners }\n").method == ThetaMethod::corners);
  CHECK(read("stagnation: { method: area }\n").method == ThetaMethod::area);
  CHECK(read("stagnation: {}\n").method == ThetaMethod::flank);
  CHECK_THROWS_WITH(read("stagnation: { method: apex }\n"), Catch::Matchers::Contains("method"));
  CHECK_THROWS_WITH(read("stagnation: { stationary_fraction: 0.7 }\n"),
                    Catch::Matchers::Contains("stagnation.stationary_fraction") && Catch::Matchers::Contains("0.5"));
  CHECK_THROWS_WITH(read("stagnation: { stationary_fraction: .inf }\n"),
                    Catch::Matchers::Contains("stationary_fraction"));
  CHECK_THROWS_WITH(read("stagnation: { window_mm: 0 }\n"), Catch::Matchers::Contains("stagnation.window_mm"));
  CHECK_THROWS_WITH(read("stagnation: { threshold_d: 0.5 }\n"),
                    Catch::Matchers::Contains("unknown key 'stagnation.threshold_d'"));
  CHECK_THROWS_WITH(read("stagnation: { window_frames: 100 }\n"), Catch::Matchers::Contains("unknown key"));
}

TEST_CASE("theta is averaged over groups of windows and reported against penetration", "[features]") {
  std::vector<StagnationWindow> w(5);
  for (std::size_t i = 0; i < w.size(); ++i)
    w[i].valid = true, w[i].theta_deg = 80 + static_cast<double>(i), w[i].penetration_mm = static_cast<double>(i);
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
