// SPDX-License-Identifier: MIT
// Crocker–Grier detection against synthetic ground truth: dense disordered monolayers of 1 mm steel balls at
// 60 µm/px (16.7 px), area fraction 0.8, specular highlights, 1.5 % noise, 8- and 16-bit quantisation.
#include <algorithm>
#include <cmath>
#include <thread>

#include <catch2/catch.hpp>

#include "grainflow/core/config.hpp"
#include "grainflow/core/errors.hpp"
#include "test_locate_support.hpp"

using namespace grainflow::tracking;
using Catch::Matchers::Contains;
using grainflow::tracking::testing::chi2_uniform;
using grainflow::tracking::testing::score;

namespace {

// χ² with 20 bins (19 degrees of freedom) exceeds 43.8 with probability 0.001 for uniform fractional parts.
constexpr double chi2_bound_19dof = 43.8;

LocateParams dense_params() {
  LocateParams p;
  p.diameter_px = 17;    // 16.7 px balls, rounded up to odd
  p.separation_px = 12;  // touching balls' maxima are 16.7 px apart
  p.minmass = 3.0;       // true balls have mass ≈ 15, maxima in the packing's voids < 0.3
  return p;
}

struct Frame {
  std::vector<Disc> discs;
  Image image;
  int width, height;
};

Frame make_frame(int width, int height, std::uint64_t seed, int bit_depth, bool dark_on_bright = false,
                 double noise = 0.015) {
  Frame f{dense_packing(grainflow::tracking::testing::packing_params(width, height, seed)), {}, width, height};
  BallLook look;
  look.dark_on_bright = dark_on_bright;
  SensorParams sensor;
  sensor.bit_depth = bit_depth;
  sensor.noise_sigma = noise;
  f.image = render_balls(f.discs, width, height, look, sensor, seed + 100);
  return f;
}

// The acceptance bounds of issue 2: recall and precision ≥ 0.999, RMS error ≤ 0.03 px per axis.
void check_acceptance(const grainflow::tracking::testing::Score& s) {
  INFO("expected " << s.expected << " found " << s.found << " detections " << s.detections << " rms " << s.rms_x << ", "
                   << s.rms_y);
  CHECK(s.recall() >= 0.999);
  CHECK(s.precision() >= 0.999);
  CHECK(s.rms_x <= 0.03);
  CHECK(s.rms_y <= 0.03);
}

// One full-size frame shared by the test cases (packing it takes seconds).
const Frame& full_frame() {
  static const Frame frame = make_frame(2000, 830, 1, 8);
  return frame;
}

}  // namespace

TEST_CASE("locate: full 2000x830 frame of dense steel balls, 8-bit, 1.5 % noise", "[tracking][locate][validation]") {
  const Frame& fr = full_frame();
  REQUIRE(fr.discs.size() > 5900);
  const LocateParams lp = dense_params();
  const auto f = locate(fr.image, lp);
  const auto s = score(f, fr.discs, fr.width, fr.height, lp.diameter_px);
  INFO("expected " << s.expected << " found " << s.found << " detections " << s.detections << " rms " << s.rms_x << ", "
                   << s.rms_y << " mean " << s.mean_x << ", " << s.mean_y);
  CHECK(s.expected > 5500);
  CHECK(s.recall() >= 0.999);
  CHECK(s.precision() >= 0.999);
  CHECK(s.rms_x <= 0.03);
  CHECK(s.rms_y <= 0.03);
  CHECK(std::abs(s.mean_x) <= 0.005);
  CHECK(std::abs(s.mean_y) <= 0.005);
  // No pixel locking: fractional parts of the positions are uniform.
  CHECK(chi2_uniform(s.frac_x, 20) < chi2_bound_19dof);
  CHECK(chi2_uniform(s.frac_y, 20) < chi2_bound_19dof);

  SECTION("the plain centroid on the same frame shows the crowding bias the refinement removes") {
    LocateParams c = lp;
    c.refine = Refinement::centroid;
    const auto sc = score(locate(fr.image, c), fr.discs, fr.width, fr.height, c.diameter_px);
    INFO("centroid rms " << sc.rms_x << ", " << sc.rms_y);
    CHECK(sc.recall() >= 0.999);
    CHECK(sc.rms_x > 0.05);
    CHECK(sc.rms_x > 2.5 * s.rms_x);
  }
}

TEST_CASE("locate: non-square frame, 16-bit quantisation", "[tracking][locate][validation]") {
  const Frame fr = make_frame(640, 410, 5, 16);
  const LocateParams lp = dense_params();
  const auto f = locate(fr.image, lp);
  const auto s = score(f, fr.discs, fr.width, fr.height, lp.diameter_px);
  check_acceptance(s);
  // Fewer features here: 10 bins (9 dof, p = 0.001 bound 27.9).
  CHECK(chi2_uniform(s.frac_x, 10) < 27.9);
  CHECK(chi2_uniform(s.frac_y, 10) < 27.9);
}

TEST_CASE("locate: without noise the error left is the method's own", "[tracking][locate][validation]") {
  const Frame fr = make_frame(410, 640, 9, 0, false, 0.0);
  const LocateParams lp = dense_params();
  const auto s = score(locate(fr.image, lp), fr.discs, fr.width, fr.height, lp.diameter_px);
  INFO("rms " << s.rms_x << ", " << s.rms_y);
  CHECK(s.recall() >= 0.999);
  CHECK(s.rms_x <= 0.015);
  CHECK(s.rms_y <= 0.015);
}

TEST_CASE("locate: the pixel-locking check detects locking when it is there", "[tracking][locate]") {
  // A centroid with a mask much smaller than the ball (diameter 9 on 16.7 px balls) locks positions to pixel
  // centres; the same χ² bound the other tests pass must reject it.
  const Frame& fr = full_frame();
  LocateParams lp = dense_params();
  lp.diameter_px = 9;
  lp.minmass = 0.5;
  lp.refine = Refinement::centroid;
  const auto s = score(locate(fr.image, lp), fr.discs, fr.width, fr.height, lp.diameter_px);
  CHECK(s.recall() >= 0.99);
  CHECK(chi2_uniform(s.frac_x, 20) > chi2_bound_19dof);
  SECTION("and the radial-symmetry refinement from the same maxima is free of it") {
    lp.refine = Refinement::radial_symmetry;
    lp.refine_radius_px = 6.0;
    const auto r = score(locate(fr.image, lp), fr.discs, fr.width, fr.height, lp.diameter_px);
    CHECK(chi2_uniform(r.frac_x, 20) < chi2_bound_19dof);
    CHECK(r.rms_x <= 0.03);
  }
}

TEST_CASE("locate: dark beads on a bright background need invert", "[tracking][locate][validation]") {
  const Frame fr = make_frame(640, 410, 11, 8, true);
  LocateParams lp = dense_params();
  lp.invert = true;
  const auto s = score(locate(fr.image, lp), fr.discs, fr.width, fr.height, lp.diameter_px);
  check_acceptance(s);
  lp.invert = false;
  const auto wrong = score(locate(fr.image, lp), fr.discs, fr.width, fr.height, lp.diameter_px);
  CHECK(wrong.recall() < 0.5);
}

TEST_CASE("locate: ep follows the noise; features carry mass, size and signal", "[tracking][locate]") {
  const Frame a = make_frame(640, 410, 3, 0, false, 0.015);
  const Frame b = make_frame(640, 410, 3, 0, false, 0.03);
  const LocateParams lp = dense_params();
  const auto fa = locate(a.image, lp);
  const auto fb = locate(b.image, lp);
  REQUIRE(fa.size_rows() > 500);
  REQUIRE(fb.size_rows() > 500);
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
  };
  // The noise estimate (robust, from raw − smoothed) sees the doubling of the noise; ep is linear in it.
  CHECK(mean(fb.ep) / mean(fa.ep) == Approx(2.0).epsilon(0.15));
  for (std::size_t k = 0; k < fa.size_rows(); ++k) {
    REQUIRE(fa.mass[k] >= lp.minmass);
    REQUIRE(fa.size[k] > 1.0);
    REQUIRE(fa.size[k] < 8.5);
    REQUIRE(fa.ecc[k] >= 0.0);
    REQUIRE(fa.ecc[k] < 1.0);
    REQUIRE(fa.signal[k] > 0.0);
    REQUIRE(fa.raw_mass[k] > fa.mass[k] * 0.0);
  }
}

TEST_CASE("locate: same input gives the same output", "[tracking][locate]") {
  const Frame fr = make_frame(300, 220, 4, 8);
  const auto f1 = locate(fr.image, dense_params());
  const auto f2 = locate(fr.image, dense_params());
  REQUIRE(f1.size_rows() > 100);
  CHECK(f1.x == f2.x);
  CHECK(f1.y == f2.y);
  CHECK(f1.mass == f2.mass);
}

TEST_CASE("locate: bitwise the same on any thread and after other frames", "[tracking][locate]") {
  // Per-thread buffers are reused from frame to frame (strips of other widths, other sizes): no result may
  // depend on what a thread located before, nor on which thread runs.
  const Frame a = make_frame(640, 410, 12, 8);
  const Frame wide = make_frame(1500, 90, 13, 16);
  const Frame small = make_frame(120, 300, 14, 8);
  for (auto refine : {Refinement::radial_symmetry, Refinement::centroid}) {
    LocateParams lp = dense_params();
    lp.refine = refine;
    FeatureTable ref;
    std::thread([&] { ref = locate(a.image, lp); }).join();  // a fresh thread: fresh buffers
    REQUIRE(ref.size_rows() > 500);
    auto same = [&](const FeatureTable& f) {
      REQUIRE(f.size_rows() == ref.size_rows());
      CHECK(f.x == ref.x);
      CHECK(f.y == ref.y);
      CHECK(f.mass == ref.mass);
      CHECK(f.size == ref.size);
      CHECK(f.ecc == ref.ecc);
      CHECK(f.signal == ref.signal);
      CHECK(f.raw_mass == ref.raw_mass);
      CHECK(f.ep == ref.ep);
    };
    (void)locate(wide.image, lp);
    same(locate(a.image, lp));
    (void)locate(small.image, lp);
    same(locate(a.image, lp));
    FeatureTable t1, t2;
    std::thread th1([&] {
      (void)locate(small.image, lp);
      t1 = locate(a.image, lp);
    });
    std::thread th2([&] {
      (void)locate(wide.image, lp);
      t2 = locate(a.image, lp);
    });
    th1.join();
    th2.join();
    same(t1);
    same(t2);
  }
}

TEST_CASE("locate: bad input", "[tracking][locate]") {
  LocateParams lp;
  lp.diameter_px = 16;
  CHECK_THROWS_AS(locate(Image(50, 40, 0.2f), lp), grainflow::InputError);
  CHECK_THROWS_WITH(locate(Image(50, 40, 0.2f), lp), Contains("odd"));
  lp.diameter_px = 15;
  CHECK_THROWS_AS(locate(Image(), lp), grainflow::InputError);
  CHECK(locate(Image(10, 10, 0.2f), lp).size_rows() == 0);  // smaller than one feature: nothing, no error
  CHECK(locate(Image(60, 60, 0.2f), lp).size_rows() == 0);  // flat: no maxima
}

TEST_CASE("read_locate_params: rejects an even or too small diameter", "[tracking][locate]") {
  using grainflow::ConfigDocument;
  using grainflow::ConfigError;
  auto read = [](const std::string& yaml) {
    return read_locate_params(ConfigDocument::from_string(yaml, "test.yaml"));
  };
  CHECK_THROWS_AS(read("tracking: { diameter_px: 16 }"), ConfigError);
  CHECK_THROWS_WITH(read("tracking: { diameter_px: 16 }"), Contains("even") && Contains("17"));
  CHECK_THROWS_WITH(read("tracking: { diameter_px: 1 }"), Contains("too small"));
  CHECK_THROWS_WITH(read("tracking: { diameter_px: 17, refine: gauss }"), Contains("refine"));
  CHECK_THROWS_WITH(read("tracking: { diameter_px: 17, colour: red }"), Contains("colour"));
  const LocateParams ok = read("tracking: { diameter_px: 17, separation_px: 12, refine: centroid, invert: true }");
  CHECK(ok.diameter_px == 17);
  CHECK(ok.separation_px == 12);
  CHECK(ok.refine == Refinement::centroid);
  CHECK(ok.invert);
  CHECK(read("tracking: { diameter_px: 17 }").refine == Refinement::radial_symmetry);
  const LocateParams tuned = read("tracking: { diameter_px: 17, refine_radius_px: 6.5, noise_size_px: 1.5 }");
  CHECK(tuned.refine_radius_px == 6.5);
  CHECK(tuned.noise_size_px == 1.5);
  CHECK_THROWS_WITH(read("tracking: { diameter_px: 17, refine_radius_px: -1 }"), Contains("refine_radius_px"));
  CHECK_THROWS_WITH(read("tracking: { diameter_px: 17, noise_size_px: 0 }"), Contains("noise_size_px"));
}

TEST_CASE("locate: robust to per-ball brightness scatter, vignetting and optical blur",
          "[tracking][locate][validation]") {
  const Packing2DParams pk = grainflow::tracking::testing::packing_params(800, 500, 21);
  const auto discs = dense_packing(pk);
  BallLook look;
  look.brightness_jitter = 0.15;
  look.vignetting = 0.3;
  SensorParams sensor;
  sensor.blur_sigma_px = 0.7;
  const Image img = render_balls(discs, pk.width_px, pk.height_px, look, sensor, 3);
  LocateParams lp = dense_params();
  lp.minmass = 1.0;  // dimmer, vignetted balls reach mass ≈ 7
  check_acceptance(score(locate(img, lp), discs, pk.width_px, pk.height_px, lp.diameter_px));
}

TEST_CASE("locate: an off-centre highlight shifts every position by one constant offset", "[tracking][locate]") {
  const Packing2DParams pk = grainflow::tracking::testing::packing_params(800, 500, 22);
  const auto discs = dense_packing(pk);
  BallLook look;
  look.light_dir_x = 0.3;  // highlight 0.3 · 0.5 · 8.35 = 1.25 px to the right of the centre
  const Image img = render_balls(discs, pk.width_px, pk.height_px, look, SensorParams{}, 3);
  const auto s = score(locate(img, dense_params()), discs, pk.width_px, pk.height_px, 17);
  CHECK(s.recall() >= 0.999);
  CHECK(s.mean_x > 0.5);
  CHECK(s.mean_x < 1.25);
  CHECK(std::abs(s.mean_y) < 0.005);
  // Scatter about the common offset stays at the centred-light level: velocities are unaffected.
  CHECK(std::sqrt(std::max(0.0, s.rms_x * s.rms_x - s.mean_x * s.mean_x)) <= 0.03);
  CHECK(s.rms_y <= 0.03);
}

TEST_CASE("locate: tiled processing gives the whole-frame result", "[tracking][locate]") {
  const Frame& fr = full_frame();
  for (auto refine : {Refinement::radial_symmetry, Refinement::centroid}) {
    LocateParams tiled = dense_params();
    tiled.refine = refine;
    LocateParams whole = tiled;
    whole.tile_width_px = 1 << 20;
    whole.tile_height_px = 1 << 20;
    LocateParams odd = tiled;  // tiles that do not divide the frame, smaller than the margin
    odd.tile_width_px = 37;
    odd.tile_height_px = 23;
    const auto a = locate(fr.image, tiled);
    const auto b = locate(fr.image, whole);
    const auto c = locate(fr.image, odd);
    REQUIRE(a.size_rows() == b.size_rows());
    REQUIRE(c.size_rows() == b.size_rows());
    auto sorted = [](const FeatureTable& f) {
      std::vector<std::size_t> idx(f.size_rows());
      for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
      std::sort(idx.begin(), idx.end(),
                [&](std::size_t i, std::size_t j) { return f.y[i] != f.y[j] ? f.y[i] < f.y[j] : f.x[i] < f.x[j]; });
      return idx;
    };
    const auto ia = sorted(a), ib = sorted(b), ic = sorted(c);
    for (std::size_t k = 0; k < ia.size(); ++k) {
      // positions are summed from tile offsets in another order: equal to rounding
      REQUIRE(a.x[ia[k]] == Approx(b.x[ib[k]]).margin(1e-9));
      REQUIRE(a.y[ia[k]] == Approx(b.y[ib[k]]).margin(1e-9));
      REQUIRE(a.mass[ia[k]] == b.mass[ib[k]]);
      REQUIRE(a.raw_mass[ia[k]] == b.raw_mass[ib[k]]);
      REQUIRE(a.ep[ia[k]] == b.ep[ib[k]]);
      REQUIRE(c.x[ic[k]] == Approx(b.x[ib[k]]).margin(1e-9));
      REQUIRE(c.y[ic[k]] == Approx(b.y[ib[k]]).margin(1e-9));
    }
  }
}
