// SPDX-License-Identifier: MIT
// shape: disc (issue 11, point 3): flat uniform discs, dark on an uneven bright background, touching, with 20 %
// lighter and smaller discs among them that must be neither found nor pull the centres.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "grainflow/core/config.hpp"
#include "test_locate_support.hpp"

using namespace grainflow::tracking;
using grainflow::tracking::testing::score;

namespace {
struct DiscScene {
  int width = 900, height = 640;
  std::vector<Disc> targets, all;
  std::vector<double> greys;
  Image image;
};

// Dark discs of `d` px (grey 0.12) touching in a packing at area fraction 0.75; 20 % of the discs are lighter
// (0.45) and 2/3 the size. Background 0.75 with ±25 % uneven lighting, blur 0.8 px, 1.5 % noise, 8 bit.
DiscScene disc_scene(double d, std::uint64_t seed, bool dark = true) {
  DiscScene s;
  Packing2DParams pp = testing::packing_params(s.width, s.height, seed);
  pp.diameter_px = d;
  pp.area_fraction = 0.75;
  std::mt19937_64 rng(seed + 5);
  std::uniform_real_distribution<double> u(0, 1);
  FlatDiscLook look;
  for (Disc disc : dense_packing(pp)) {
    if (u(rng) < 0.2) {
      disc.radius_px *= 2.0 / 3.0;
      s.greys.push_back(dark ? 0.45 : 0.55);
    } else {
      s.targets.push_back(disc);
      s.greys.push_back(dark ? 0.12 : 0.9);
    }
    s.all.push_back(disc);
  }
  if (!dark) look.background_grey = 0.2;
  SensorParams sensor;
  sensor.blur_sigma_px = 0.8;
  s.image = render_flat_discs(s.all, s.greys, s.width, s.height, look, sensor, seed + 9);
  return s;
}

LocateParams disc_params(int diameter_px, bool invert) {
  LocateParams p;
  p.diameter_px = diameter_px;
  p.shape = Shape::disc;
  p.invert = invert;
  return p;
}
}  // namespace

TEST_CASE("disc: dark flat discs among lighter smaller ones, uneven light, touching", "[tracking][disc][validation]") {
  for (double d : {29.0, 16.0}) {
    const DiscScene s = disc_scene(d, 2);
    const int dpx = int(std::ceil(d)) | 1;
    const auto found = locate(s.image, disc_params(dpx, true));
    const auto sc = score(found, s.targets, s.width, s.height, dpx);
    INFO("d " << d << ": expected " << sc.expected << " found " << sc.found << " detections " << sc.detections
              << " correct " << sc.correct << " rms " << sc.rms_x << ", " << sc.rms_y);
    CHECK(sc.expected > 300);
    CHECK(sc.recall() >= 0.98);
    CHECK(sc.precision() >= 0.98);
    CHECK(sc.rms_x <= 0.3);
    CHECK(sc.rms_y <= 0.3);
    CHECK(std::abs(sc.mean_x) <= 0.05);
    CHECK(std::abs(sc.mean_y) <= 0.05);
  }
}

TEST_CASE("disc: bright flat discs without invert", "[tracking][disc]") {
  const DiscScene s = disc_scene(21.0, 3, false);
  const auto sc = score(locate(s.image, disc_params(21, false)), s.targets, s.width, s.height, 21);
  INFO("expected " << sc.expected << " found " << sc.found << " detections " << sc.detections << " rms " << sc.rms_x);
  CHECK(sc.recall() >= 0.98);
  CHECK(sc.precision() >= 0.98);
  CHECK(sc.rms_x <= 0.3);
  CHECK(sc.rms_y <= 0.3);
}

TEST_CASE("disc: the peak detector cannot centre flat discs (why shape: disc exists)", "[tracking][disc]") {
  const DiscScene s = disc_scene(29.0, 2);
  LocateParams peak;
  peak.diameter_px = 29;
  peak.invert = true;
  const auto sc = score(locate(s.image, peak), s.targets, s.width, s.height, 29);
  INFO("peak: recall " << sc.recall() << " precision " << sc.precision() << " rms " << sc.rms_x);
  CHECK((sc.recall() < 0.95 || sc.precision() < 0.95 || sc.rms_x > 0.5));
}

TEST_CASE("disc: YAML shape key", "[tracking][disc]") {
  auto read = [](const std::string& y) {
    return read_locate_params(grainflow::ConfigDocument::from_string(y, "d.yaml"));
  };
  CHECK(read("tracking: {diameter_px: 29}").shape == Shape::peak);
  CHECK(read("tracking: {diameter_px: 29, shape: disc, invert: true}").shape == Shape::disc);
  CHECK_THROWS_WITH(read("tracking: {diameter_px: 29, shape: square}"), Catch::Matchers::Contains("shape"));
  CHECK(locate(Image(200, 150, 0.5f), disc_params(29, true)).size_rows() == 0);
}

TEST_CASE("disc: no disc in noise or uneven lighting alone", "[tracking][disc]") {
  for (int d : {15, 29})
    for (bool invert : {true, false}) {
      const Image img = render_flat_discs({}, {}, 600, 400, FlatDiscLook{}, SensorParams{}, 21);
      INFO("diameter_px " << d << ", invert " << invert);
      CHECK(locate(img, disc_params(d, invert)).size_rows() == 0);
    }
}
