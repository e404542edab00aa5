// SPDX-License-Identifier: MIT
// Defaults that work on a lab's frames with only diameter_px set (issue 11, points 1 and 2): no feature where
// there is no particle (empty regions of several kinds, holes in the packing), and touching balls found at any
// ball size with the default separation.
#include <algorithm>
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "grainflow/core/config.hpp"
#include "test_locate_support.hpp"

using namespace grainflow::tracking;
using grainflow::tracking::testing::score;

namespace {

using testing::empty_regions_scene;
using testing::only_diameter;
using testing::phantoms;
using testing::Scene;

int odd_above(double d) { return int(std::ceil(d)) | 1; }

}  // namespace

TEST_CASE("acceptance: no feature in empty regions, every ball found, with only diameter_px",
          "[tracking][locate][acceptance][validation][slow_under_asan]") {
  for (double ball_d : {12.5, 16.7, 30.0}) {
    const Scene s = empty_regions_scene(ball_d, 3);
    const LocateParams lp = only_diameter(odd_above(ball_d));
    const FeatureTable f = locate(s.image, lp);
    const auto sc = score(f, s.balls, s.width, s.height, lp.diameter_px);
    INFO("ball " << ball_d << " px, diameter_px " << lp.diameter_px << ": " << f.size_rows() << " features, "
                 << s.balls.size() << " balls, recall " << sc.recall() << ", noise " << f.noise_sigma
                 << ", mass threshold " << f.mass_threshold);
    CHECK(phantoms(f, s.balls) == 0);
    CHECK(sc.recall() >= 0.999);
    CHECK(sc.precision() >= 0.999);
    CHECK(sc.rms_x <= 0.05);
    CHECK(sc.rms_y <= 0.05);
    // The measured noise is the sensor's (1.5 %) within the bias of its estimator on such frames.
    CHECK(f.noise_sigma > 0.010);
    CHECK(f.noise_sigma < 0.025);
  }
}

TEST_CASE("acceptance: the rules are what removes the phantoms", "[tracking][locate][acceptance]") {
  // The same scene with the rules off has hundreds of features in the empty regions (the test above could not
  // pass by accident); the rim rule alone is what removes the punch face's edges.
  const Scene s = empty_regions_scene(16.7, 3);
  LocateParams off = only_diameter(17);
  off.min_snr = 0;
  off.max_rim_ratio = 0;
  CHECK(phantoms(locate(s.image, off), s.balls) > 300);
  LocateParams no_rim = only_diameter(17);
  no_rim.max_rim_ratio = 0;
  const std::size_t edge_phantoms = phantoms(locate(s.image, no_rim), s.balls);
  CHECK(edge_phantoms > 20);
  LocateParams no_snr = only_diameter(17);
  no_snr.min_snr = 0;
  CHECK(phantoms(locate(s.image, no_snr), s.balls) > 100);
}

TEST_CASE("acceptance: frames of pure noise give no feature", "[tracking][locate][acceptance]") {
  for (float level : {0.0f, 0.08f, 0.45f, 0.9f}) {
    Image img(900, 500, level);
    apply_sensor(img, SensorParams{}, 11);
    for (int d : {9, 17, 31}) {
      const FeatureTable f = locate(img, only_diameter(d));
      INFO("grey " << level << ", diameter_px " << d << ", noise " << f.noise_sigma);
      CHECK(f.size_rows() == 0);
      CHECK(f.rejected_mass.size() > 100);  // there were maxima: the rules dropped them
    }
  }
  // A smooth gradient (uneven lighting) with noise: nothing either.
  Image ramp(900, 500);
  for (int y = 0; y < 500; ++y)
    for (int x = 0; x < 900; ++x) ramp.at(x, y) = 0.2f + 0.5f * float(x) / 900.0f + 0.1f * float(y) / 500.0f;
  apply_sensor(ramp, SensorParams{}, 12);
  CHECK(locate(ramp, only_diameter(17)).size_rows() == 0);
}

TEST_CASE("acceptance: minmass still adds to the automatic threshold",
          "[tracking][locate][acceptance][slow_under_asan]") {
  const Scene s = empty_regions_scene(16.7, 4);
  LocateParams lp = only_diameter(17);
  const FeatureTable f = locate(s.image, lp);
  REQUIRE(f.size_rows() > 500);
  CHECK(f.mass_threshold > 0.5);
  CHECK(f.mass_threshold < 5.0);  // balls have mass ≈ 15
  lp.minmass = 1e6;
  const FeatureTable none = locate(s.image, lp);
  CHECK(none.size_rows() == 0);
  CHECK(none.mass_threshold == 1e6);
}

TEST_CASE("acceptance: touching balls of 10-30 px with the default separation",
          "[tracking][locate][acceptance][validation]") {
  // Area fraction 0.8, steel look, 1.5 % noise, 8 bit; diameter_px every odd value within ±1 px of the ball.
  for (double ball_d : {10.0, 12.5, 16.7, 20.0, 25.0, 30.0}) {
    Packing2DParams pp = testing::packing_params(900, 640, 7);
    pp.diameter_px = ball_d;
    const auto discs = dense_packing(pp);
    const Image img = render_balls(discs, pp.width_px, pp.height_px, BallLook{}, SensorParams{}, 8);
    for (int d = int(std::ceil(ball_d - 1.0)); d <= int(std::floor(ball_d + 1.0)); ++d) {
      if (d % 2 == 0) continue;
      const auto s = score(locate(img, only_diameter(d)), discs, pp.width_px, pp.height_px, d);
      INFO("ball " << ball_d << " px, diameter_px " << d << ": expected " << s.expected << ", found " << s.found
                   << ", detections " << s.detections << ", rms " << s.rms_x << ", " << s.rms_y);
      CHECK(s.expected > 300);
      CHECK(s.recall() >= 0.999);
      CHECK(s.precision() >= 0.999);
      CHECK(s.rms_x <= 0.05);
      CHECK(s.rms_y <= 0.05);
    }
  }
}

TEST_CASE("acceptance: a separation set by hand still wins", "[tracking][locate][acceptance]") {
  Packing2DParams pp = testing::packing_params(600, 400, 9);
  pp.diameter_px = 12.5;
  const auto discs = dense_packing(pp);
  const Image img = render_balls(discs, pp.width_px, pp.height_px, BallLook{}, SensorParams{}, 10);
  LocateParams lp = only_diameter(13);
  CHECK(score(locate(img, lp), discs, pp.width_px, pp.height_px, 13).recall() >= 0.999);
  lp.separation_px = 14;  // trackpy's diameter + 1: larger than the spacing of touching balls
  const auto s = score(locate(img, lp), discs, pp.width_px, pp.height_px, 13);
  CHECK(s.recall() < 0.6);
  CHECK(default_separation_px(13) == Approx(9.1));
}

TEST_CASE("acceptance: YAML keys min_snr and max_rim_ratio", "[tracking][locate][acceptance]") {
  using grainflow::ConfigDocument;
  auto read = [](const std::string& yaml) { return read_locate_params(ConfigDocument::from_string(yaml, "t.yaml")); };
  const LocateParams d = read("tracking: { diameter_px: 17 }");
  CHECK(d.min_snr == 3.0);
  CHECK(d.max_rim_ratio == 0.5);
  CHECK(d.separation_px == 0.0);
  const LocateParams off = read("tracking: { diameter_px: 17, min_snr: 0, max_rim_ratio: 0 }");
  CHECK(off.min_snr == 0.0);
  CHECK(off.max_rim_ratio == 0.0);
  CHECK_THROWS_WITH(read("tracking: { diameter_px: 17, min_snr: -1 }"), Catch::Matchers::Contains("min_snr"));
  CHECK_THROWS_WITH(read("tracking: { diameter_px: 17, max_rim_ratio: -0.1 }"),
                    Catch::Matchers::Contains("max_rim_ratio"));
}
