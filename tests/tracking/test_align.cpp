// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "grainflow/tracking/align.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {
// A smooth random texture (sum of a few Gaussian blobs) sampled with its origin moved by (ox, oy).
Image texture(int w, int h, double ox, double oy) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(0, w), uy(0, h);
  std::vector<std::pair<double, double>> c;
  for (int i = 0; i < 60; ++i) {
    // Two statements: the order of evaluation of function arguments differs between GCC and clang. y first,
    // as GCC evaluated emplace_back(ux(rng), uy(rng)), so that the texture the tolerances were set on stays.
    const double cy = uy(rng);
    const double cx = ux(rng);
    c.emplace_back(cx, cy);
  }
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (auto [cx, cy] : c) s += std::exp(-((x - ox - cx) * (x - ox - cx) + (y - oy - cy) * (y - oy - cy)) / 40.0);
      img.at(x, y) = float(std::min(1.0, 0.1 + 0.5 * s));
    }
  return img;
}
double interior_error(const Image& a, const Image& b, int margin) {
  double m = 0;
  for (int y = margin; y < a.height - margin; ++y)
    for (int x = margin; x < a.width - margin; ++x) m = std::max(m, double(std::abs(a.at(x, y) - b.at(x, y))));
  return m;
}
}  // namespace

TEST_CASE("align: shift moves frames up by the punch displacement (sign convention)", "[align]") {
  PunchParams punch;
  punch.speed_mm_s = 0.6;
  punch.align = PunchAlign::shift;
  CameraParams cam;
  cam.pixel_size_mm = 0.06;
  cam.fps = 4;
  // 0.6 mm/s at 0.06 mm/px and 4 fps: 2.5 px per frame, downwards (+y).
  CHECK(punch_shift_px(3.0, punch, cam) == Approx(7.5));
  const Image first = texture(96, 80, 0, 0);
  PunchAligner aligner(punch, cam, {}, Interpolation::cubic);
  for (int k : {0, 1, 3}) {
    Image frame = texture(96, 80, 0, 2.5 * k);  // the punch's pattern moved down by 2.5 k px
    aligner.align(frame, double(k));
    CHECK(aligner.last_shift_y_px() == Approx(2.5 * k));
    CHECK(interior_error(frame, first, 12) < 0.02);
  }
}

TEST_CASE("align: template finds the punch shift by cross-correlation", "[align]") {
  PunchParams punch;
  punch.align = PunchAlign::template_match;
  CameraParams cam;
  PunchAligner aligner(punch, cam, Roi{8, 8, 64, 64});
  const Image first = texture(128, 128, 0, 0);
  Image f0 = first;
  aligner.align(f0, 0);
  // Shifts grow to more than half the template window: the window follows the punch.
  for (int k = 1; k <= 6; ++k) {
    const double dy = 6.3 * k, dx = 0.4 * k;
    Image frame = texture(128, 128, dx, dy);
    aligner.align(frame, double(k));
    INFO("frame " << k);
    CHECK(aligner.last_shift_y_px() == Approx(dy).margin(0.15));
    CHECK(aligner.last_shift_x_px() == Approx(dx).margin(0.15));
  }
  PunchParams none;
  PunchAligner idle(none, cam);
  Image g = first;
  idle.align(g, 5);
  CHECK(g.pixels == first.pixels);
}
