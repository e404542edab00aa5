// SPDX-License-Identifier: MIT
// The synthetic-image generator: packing geometry, exact sub-pixel rendering, sensor model, test flow.
#include <cmath>
#include <numbers>

#include <catch2/catch.hpp>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/synthetic.hpp"

using namespace grainflow::tracking;

TEST_CASE("dense_packing: non-overlapping, inside, at the asked area fraction, deterministic",
          "[tracking][synthetic]") {
  Packing2DParams p;
  p.width_px = 420;
  p.height_px = 270;
  p.seed = 3;
  const auto discs = dense_packing(p);
  const double r = 0.5 * p.diameter_px;
  const auto n_expected = std::llround(p.area_fraction * p.width_px * p.height_px / (std::numbers::pi * r * r));
  REQUIRE(discs.size() == std::size_t(n_expected));
  double min_dist = 1e9;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    REQUIRE(discs[i].x_px >= 0.0);
    REQUIRE(discs[i].y_px >= 0.0);
    REQUIRE(discs[i].x_px <= p.width_px - 1.0);
    REQUIRE(discs[i].y_px <= p.height_px - 1.0);
    REQUIRE(discs[i].radius_px == r);
    for (std::size_t j = i + 1; j < discs.size(); ++j)
      min_dist = std::min(min_dist, std::hypot(discs[i].x_px - discs[j].x_px, discs[i].y_px - discs[j].y_px));
  }
  CHECK(min_dist >= p.diameter_px);
  CHECK(min_dist < p.diameter_px * 1.001);  // dense: some pairs touch

  const auto again = dense_packing(p);
  REQUIRE(again.size() == discs.size());
  for (std::size_t i = 0; i < discs.size(); ++i) REQUIRE(again[i].x_px == discs[i].x_px);
  p.seed = 4;
  CHECK(dense_packing(p).front().x_px != discs.front().x_px);
}

TEST_CASE("dense_packing: bad parameters", "[tracking][synthetic]") {
  Packing2DParams p;
  p.area_fraction = 0.9;
  CHECK_THROWS_AS(dense_packing(p), grainflow::InputError);
  p.area_fraction = 0.8;
  p.diameter_px = 0.0;
  CHECK_THROWS_AS(dense_packing(p), grainflow::InputError);
}

TEST_CASE("render_balls: a ball's rendered centre and integral are exact", "[tracking][synthetic][validation]") {
  BallLook look;
  SensorParams clean;
  clean.noise_sigma = 0.0;
  clean.bit_depth = 0;
  const double r = 8.35;
  for (double fx : {0.0, 0.13, 0.37, 0.5, 0.81}) {
    const Disc d{30.0 + fx, 31.0 + 0.6 * fx, r};
    const Image img = render_balls({d}, 64, 60, look, clean, 1);
    double s = 0, sx = 0, sy = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const double v = img.at(x, y) - look.background_grey;
        s += v;
        sx += v * x;
        sy += v * y;
      }
    CHECK(sx / s == Approx(d.x_px).margin(0.002));
    CHECK(sy / s == Approx(d.y_px).margin(0.002));
    // ∫disc [(base − bg) − base·rim·ρ²] dA + hs ∫disc exp(−r²/2σ²) dA, σ = highlight_sigma · r.
    const double sig = look.highlight_sigma * r;
    const double analytic =
        std::numbers::pi * r * r * (look.base_grey - look.background_grey) -
        look.base_grey * look.rim_darkening * std::numbers::pi * r * r / 2.0 +
        look.highlight_strength * 2.0 * std::numbers::pi * sig * sig * (1.0 - std::exp(-r * r / (2.0 * sig * sig)));
    CHECK(s == Approx(analytic).epsilon(2e-3));
  }
}

TEST_CASE("render_balls: sensor quantisation, noise, inversion, vignetting", "[tracking][synthetic]") {
  BallLook flat;
  flat.background_grey = 0.5;
  SensorParams sensor;
  sensor.noise_sigma = 0.015;
  sensor.bit_depth = 0;
  const Image noisy = render_balls({}, 300, 200, flat, sensor, 42);
  double s = 0, s2 = 0;
  for (float v : noisy.pixels) {
    s += v;
    s2 += double(v) * v;
  }
  const double n = double(noisy.pixels.size());
  const double sd = std::sqrt(s2 / n - (s / n) * (s / n));
  CHECK(sd == Approx(0.015).epsilon(0.02));
  CHECK(s / n == Approx(0.5).margin(1e-3));
  CHECK(render_balls({}, 300, 200, flat, sensor, 42).pixels == noisy.pixels);  // seeded
  CHECK(render_balls({}, 300, 200, flat, sensor, 43).pixels != noisy.pixels);

  const std::vector<Disc> discs{{20.3, 18.7, 8.35}, {37.1, 20.2, 8.35}};
  for (int bits : {8, 16}) {
    sensor.bit_depth = bits;
    const double levels = std::pow(2.0, bits) - 1.0;
    const Image q = render_balls(discs, 60, 40, BallLook{}, sensor, 1);
    // float holds k / 65535 to about 0.004 of a level
    for (float v : q.pixels) REQUIRE(std::abs(double(v) * levels - std::round(double(v) * levels)) < 0.01);
  }

  SensorParams clean;
  clean.noise_sigma = 0.0;
  clean.bit_depth = 0;
  BallLook dark;
  dark.dark_on_bright = true;
  const Image bright = render_balls(discs, 60, 40, BallLook{}, clean, 1);
  const Image inverted = render_balls(discs, 60, 40, dark, clean, 1);
  for (std::size_t k = 0; k < bright.pixels.size(); ++k)
    REQUIRE(inverted.pixels[k] == Approx(1.0 - bright.pixels[k]).margin(1e-6));

  BallLook vig = flat;
  vig.vignetting = 0.2;
  const Image v = render_balls({}, 101, 51, vig, clean, 1);
  CHECK(v.at(50, 25) == Approx(0.5));
  CHECK(v.at(0, 0) == Approx(0.4));
  CHECK(v.at(100, 50) == Approx(0.4));

  sensor.bit_depth = 12;
  CHECK_THROWS_AS(render_balls(discs, 60, 40, BallLook{}, sensor, 1), grainflow::InputError);
  CHECK_THROWS_AS(render_balls(discs, 0, 40, BallLook{}, clean, 1), grainflow::InputError);
}

TEST_CASE("FlowField: analytic velocities and exact advection", "[tracking][synthetic][validation]") {
  FlowField uniform;
  uniform.u_px = 1.5;
  uniform.v_px = -0.25;
  const Disc moved = uniform.advect(Disc{10, 20, 8}, 4.0);
  CHECK(moved.x_px == Approx(16.0));
  CHECK(moved.y_px == Approx(19.0));
  CHECK(moved.radius_px == 8.0);

  FlowField shear;
  shear.shear_per_frame = 0.01;
  shear.y0_px = 100;
  const Disc sh = shear.advect(Disc{50, 300, 8}, 10.0);
  CHECK(sh.x_px == Approx(50 + 0.01 * 200 * 10));
  CHECK(sh.y_px == Approx(300));

  FlowField swirl;
  swirl.swirl_amplitude_px = 2.0;
  swirl.swirl_wavelength_px = 400;
  const double k = 2 * std::numbers::pi / 400;
  auto psi = [&](double x, double y) { return std::sin(k * x) * std::sin(k * y); };
  // Divergence-free: central differences of u and v cancel.
  for (double x : {13.0, 170.0, 333.0})
    for (double y : {21.0, 250.0}) {
      const double h = 1e-3;
      double u1, v1, u2, v2, u3, v3, u4, v4;
      swirl.velocity(x + h, y, u1, v1);
      swirl.velocity(x - h, y, u2, v2);
      swirl.velocity(x, y + h, u3, v3);
      swirl.velocity(x, y - h, u4, v4);
      CHECK((u1 - u2) / (2 * h) + (v3 - v4) / (2 * h) == Approx(0.0).margin(1e-8));
    }
  // A steady 2D flow moves points along its streamlines: ψ is conserved over 50 frames.
  const Disc start{130.0, 70.0, 8};
  const Disc end = swirl.advect(start, 50.0);
  CHECK(std::hypot(end.x_px - start.x_px, end.y_px - start.y_px) > 20.0);
  CHECK(psi(end.x_px, end.y_px) == Approx(psi(start.x_px, start.y_px)).margin(1e-6));
  const auto all = advect({start, start}, swirl, 50.0);
  REQUIRE(all.size() == 2);
  CHECK(all[1].x_px == end.x_px);
}
