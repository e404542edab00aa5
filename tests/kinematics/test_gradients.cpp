// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <limits>

#include "../support/packing.hpp"
#include "grainflow/kinematics/gradients.hpp"

using namespace grainflow;
using namespace grainflow::kinematics;

namespace {
struct Field {
  std::function<double(double, double)> u, v, ux, uy, vx, vy;
};

FrameGradients run(const test::Packing& p, const Field& f, const GradientParams& params) {
  std::vector<double> u(p.x.size()), v(p.x.size());
  for (std::size_t i = 0; i < p.x.size(); ++i) u[i] = f.u(p.x[i], p.y[i]), v[i] = f.v(p.x[i], p.y[i]);
  return compute_gradients(p.x, p.y, u, v, params, p.diameter);
}

double gradient_error(const FrameGradients& g, const test::Packing& p, const Field& f, std::size_t i) {
  const double ex = g.dudx[i] - f.ux(p.x[i], p.y[i]), ey = g.dudy[i] - f.uy(p.x[i], p.y[i]);
  const double fx = g.dvdx[i] - f.vx(p.x[i], p.y[i]), fy = g.dvdy[i] - f.vy(p.x[i], p.y[i]);
  return std::sqrt(ex * ex + ey * ey + fx * fx + fy * fy);
}

struct ErrorSplit {
  double interior_rms = 0, boundary_rms = 0;
  std::size_t interior = 0, boundary = 0, invalid = 0;
};

// RMS gradient error relative to the RMS gradient magnitude, for particles deeper than 3 d (interior) and within
// 1.5 d of the material's boundary (boundary).
ErrorSplit split_errors(const test::Packing& p, const Field& f, const GradientParams& params) {
  const auto g = run(p, f, params);
  double si = 0, sb = 0, norm = 0;
  ErrorSplit e;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double gx = f.ux(p.x[i], p.y[i]), gy = f.uy(p.x[i], p.y[i]), hx = f.vx(p.x[i], p.y[i]),
                 hy = f.vy(p.x[i], p.y[i]);
    norm += gx * gx + gy * gy + hx * hx + hy * hy;
    if (g.flags[i] & kGradientInvalidMask) {
      ++e.invalid;
      continue;
    }
    const double err = gradient_error(g, p, f, i);
    if (p.boundary_dist[i] > 3 * p.diameter) si += err * err, ++e.interior;
    if (p.boundary_dist[i] < 1.5 * p.diameter) sb += err * err, ++e.boundary;
  }
  const double rms_norm = std::sqrt(norm / static_cast<double>(p.x.size()));
  e.interior_rms = std::sqrt(si / static_cast<double>(e.interior)) / rms_norm;
  e.boundary_rms = std::sqrt(sb / static_cast<double>(e.boundary)) / rms_norm;
  return e;
}

Field linear_field() {
  // u = 0.013 x − 0.007 y + 1.5, v = 0.004 x + 0.021 y − 3 (px/frame over px).
  return {[](double x, double y) { return 0.013 * x - 0.007 * y + 1.5; },
          [](double x, double y) { return 0.004 * x + 0.021 * y - 3.0; },
          [](double, double) { return 0.013; },
          [](double, double) { return -0.007; },
          [](double, double) { return 0.004; },
          [](double, double) { return 0.021; }};
}

Field quadratic_field(double L) {
  return {[L](double x, double y) { return (x * x - 0.5 * x * y) / L; },
          [L](double x, double y) { return (0.3 * y * y + x * y) / L; },
          [L](double x, double y) { return (2 * x - 0.5 * y) / L; },
          [L](double x, double) { return -0.5 * x / L; },
          [L](double, double y) { return y / L; },
          [L](double x, double y) { return (0.6 * y + x) / L; }};
}

Field sinusoidal_field(double wavelength) {
  const double k = 2 * M_PI / wavelength;
  return {[k](double x, double y) { return std::sin(k * x) * std::cos(0.7 * k * y); },
          [k](double x, double y) { return std::cos(0.8 * k * x + 0.3) * std::sin(k * y); },
          [k](double x, double y) { return k * std::cos(k * x) * std::cos(0.7 * k * y); },
          [k](double x, double y) { return -0.7 * k * std::sin(k * x) * std::sin(0.7 * k * y); },
          [k](double x, double y) { return -0.8 * k * std::sin(0.8 * k * x + 0.3) * std::sin(k * y); },
          [k](double x, double y) { return k * std::cos(0.8 * k * x + 0.3) * std::cos(k * y); }};
}

test::Packing notched_packing(unsigned long long seed) {
  // 60 d × 40 d of 15 px balls with a punch-like notch 20 d wide and 12 d deep cut from the top.
  const double d = 15;
  test::Region region{60 * d, 40 * d, 20 * d, 40 * d, 12 * d};
  return test::jittered_packing(region, d, 0.1, seed);
}

const char* name(GradientMethod m) { return m == GradientMethod::delaunay ? "delaunay" : "least_squares"; }
}  // namespace

TEST_CASE("linear fields give exact gradients at interior and boundary particles", "[gradients]") {
  for (const GradientMethod method : {GradientMethod::delaunay, GradientMethod::least_squares}) {
    for (int layout = 0; layout < 2; ++layout) {
      const auto p = layout == 0 ? test::random_points(900, 600, 3000, 42) : notched_packing(7);
      GradientParams params;
      params.method = method;
      if (layout == 0) params.max_edge_d = 4, params.max_circumradius_d = 3;  // Poisson points have larger gaps
      const auto f = linear_field();
      const auto g = run(p, f, params);
      std::size_t boundary = 0, interior = 0;
      double worst = 0;
      for (std::size_t i = 0; i < p.x.size(); ++i) {
        if (g.flags[i] & kGradientInvalidMask) continue;
        (g.flags[i] & kFlagBoundary) ? ++boundary : ++interior;
        const double rel =
            gradient_error(g, p, f, i) / std::sqrt(0.013 * 0.013 + 0.007 * 0.007 + 0.004 * 0.004 + 0.021 * 0.021);
        worst = std::max(worst, rel);
      }
      INFO(name(method) << " layout " << layout << ": interior " << interior << " boundary " << boundary);
      CHECK(worst < 1e-9);
      CHECK(boundary > 50);
      CHECK(interior > 1000);
      CHECK(g.triangles_kept < g.triangles);  // hull slivers (and the notch) were filtered
    }
  }
}

TEST_CASE("rigid rotation: |vorticity| = 2 Omega, counter-clockwise on the image positive, no strain rate",
          "[gradients][rates]") {
  const auto p = notched_packing(3);
  const double omega = 0.01, xc = 400, yc = 300;
  // Image coordinates (y down): a rotation counter-clockwise as seen on the screen moves a point right of the
  // centre upwards (v < 0) and a point below the centre to the right (u > 0): u = Ω (y − yc), v = −Ω (x − xc).
  Field ccw{[=](double, double y) { return omega * (y - yc); },
            [=](double x, double) { return -omega * (x - xc); },
            [](double, double) { return 0.0; },
            [=](double, double) { return omega; },
            [=](double, double) { return -omega; },
            [](double, double) { return 0.0; }};
  for (const GradientMethod method : {GradientMethod::delaunay, GradientMethod::least_squares}) {
    GradientParams params;
    params.method = method;
    const auto g = run(p, ccw, params);
    std::size_t valid = 0;
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      if (g.flags[i] & kGradientInvalidMask) continue;
      ++valid;
      const auto r = rates_from_gradient(g.dudx[i], g.dudy[i], g.dvdx[i], g.dvdy[i], true);
      REQUIRE(r.vorticity == Approx(2 * omega).epsilon(1e-9));
      REQUIRE(std::abs(r.strain_rate_invariant) < 1e-11);
      // The same motion in physical coordinates (y up) keeps the sign.
      const auto up = rates_from_gradient(g.dudx[i], -g.dudy[i], -g.dvdx[i], g.dvdy[i], false);
      REQUIRE(up.vorticity == Approx(2 * omega).epsilon(1e-9));
    }
    CHECK(valid > 0.95 * static_cast<double>(p.x.size()));
  }
}

TEST_CASE("rate measures follow the paper's formulas", "[rates]") {
  const auto r = rates_from_gradient(0.3, 0.5, -0.1, -0.2, true);
  CHECK(r.vorticity == Approx(0.6));
  CHECK(r.exx == Approx(0.3));
  CHECK(r.eyy == Approx(-0.2));
  CHECK(r.exy == Approx(0.2));
  // ε̇S = (2/3)·sqrt(½[(0.5)² + 0.09 + 0.04] + 3·0.04) = (2/3)·sqrt(0.19 + 0.12)
  CHECK(r.strain_rate_invariant == Approx(2.0 / 3.0 * std::sqrt(0.31)));
  // Pure shear u = γ y: ε̇xy = γ/2, ε̇S = (2/3)·sqrt(3/4)·γ = γ/√3.
  CHECK(rates_from_gradient(0, 1, 0, 0).strain_rate_invariant == Approx(1 / std::sqrt(3.0)));
  const auto nan = rates_from_gradient(0, std::nan(""), 0, 0);
  CHECK(std::isnan(nan.vorticity));
  CHECK(std::isnan(nan.strain_rate_invariant));
}

TEST_CASE("velocity-unit independence: scaling u scales the gradient exactly", "[gradients]") {
  const auto p = notched_packing(5);
  const auto f = sinusoidal_field(300);
  const auto g1 = run(p, f, {});
  Field scaled = f;
  scaled.u = [f](double x, double y) { return 1000 * f.u(x, y); };
  const auto g2 = run(p, scaled, {});
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    if (g1.flags[i] & kGradientInvalidMask) continue;
    REQUIRE(g2.dudx[i] == Approx(1000 * g1.dudx[i]).margin(1e-9));
    REQUIRE(g2.dvdy[i] == Approx(g1.dvdy[i]).margin(1e-12));
  }
}

TEST_CASE("accuracy on a jittered dense packing: boundary error at most 3 times the interior error",
          "[gradients][validation]") {
  const auto p = notched_packing(11);
  const double d = p.diameter;
  for (const GradientMethod method : {GradientMethod::delaunay, GradientMethod::least_squares}) {
    GradientParams params;
    params.method = method;
    for (int which = 0; which < 2; ++which) {
      const auto f = which == 0 ? quadratic_field(60 * d) : sinusoidal_field(20 * d);
      const auto e = split_errors(p, f, params);
      WARN(name(method) << (which == 0 ? " quadratic" : " sinusoidal") << ": interior " << e.interior_rms << " ("
                        << e.interior << "), boundary " << e.boundary_rms << " (" << e.boundary << "), invalid "
                        << e.invalid << ", ratio " << e.boundary_rms / e.interior_rms);
      CHECK(e.boundary_rms <= 3 * e.interior_rms);
      CHECK(e.invalid == 0);
      CHECK(e.interior_rms < (which == 0 ? 0.01 : 0.05));
    }
  }
  // Without the material-triangle filter the notch and hull slivers ruin the boundary (the filter matters).
  GradientParams unfiltered;
  unfiltered.max_edge_d = 1e9, unfiltered.max_circumradius_d = 1e9;
  const auto e = split_errors(p, sinusoidal_field(20 * d), unfiltered);
  WARN("delaunay sinusoidal without the triangle filter: interior " << e.interior_rms << ", boundary "
                                                                    << e.boundary_rms);
  CHECK(e.boundary_rms > 3 * e.interior_rms);
}

TEST_CASE("degenerate frames are flagged, never a crash", "[gradients][bad-input]") {
  GradientParams params;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SECTION("fewer than three particles") {
    std::vector<double> x{1, 20}, y{1, 5}, u{0, 1}, v{0, 1};
    const auto g = compute_gradients(x, y, u, v, params, 15);
    CHECK(g.flags == std::vector<std::uint32_t>{kFlagDegenerateFrame, kFlagDegenerateFrame});
    CHECK(std::isnan(g.dudx[0]));
  }
  SECTION("collinear particles") {
    std::vector<double> x{0, 15, 30, 45}, y{0, 15, 30, 45}, u{0, 1, 2, 3}, v{0, 0, 0, 0};
    const auto g = compute_gradients(x, y, u, v, params, 15);
    for (auto f : g.flags) CHECK(f == kFlagDegenerateFrame);
  }
  SECTION("NaN velocity and duplicate positions") {
    auto p = notched_packing(1);
    std::vector<double> u(p.x.size(), 0.0), v(p.x.size(), 0.0);
    for (std::size_t i = 0; i < p.x.size(); ++i) u[i] = 0.01 * p.x[i], v[i] = -0.02 * p.y[i];
    u[100] = nan;
    p.x.push_back(p.x[200]), p.y.push_back(p.y[200]), u.push_back(5.0), v.push_back(5.0);
    const auto g = compute_gradients(p.x, p.y, u, v, params, 15);
    CHECK(g.flags[100] == kFlagBadInput);
    CHECK(std::isnan(g.dudx[100]));
    CHECK(((g.flags[200] | g.flags.back()) & kFlagDuplicate) != 0);
    // The neighbours of the NaN particle still get exact gradients from the others.
    std::size_t checked = 0;
    for (std::size_t i = 0; i + 1 < p.x.size(); ++i) {
      if ((g.flags[i] & kGradientInvalidMask) || i == 200) continue;
      REQUIRE(g.dudx[i] == Approx(0.01).epsilon(1e-9));
      REQUIRE(g.dvdy[i] == Approx(-0.02).epsilon(1e-9));
      ++checked;
    }
    CHECK(checked > p.x.size() - 5);
  }
  SECTION("an isolated particle far from the rest has no support") {
    std::vector<double> x{0, 15, 7.5, 500}, y{0, 0, 13, 500}, u{0, 1, 2, 3}, v{0, 0, 0, 0};
    const auto g = compute_gradients(x, y, u, v, params, 15);
    CHECK(g.flags[3] == kFlagNoSupport);
    CHECK((g.flags[0] & kGradientInvalidMask) == 0);
  }
}
