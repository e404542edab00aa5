// SPDX-License-Identifier: MIT
// Not a test: `test_tracking "[.report]"` prints the accuracy table of docs/tracking.md (Detection).
#include <cmath>
#include <cstdio>

#include <catch2/catch.hpp>

#include "test_locate_support.hpp"

using namespace grainflow::tracking;

TEST_CASE("report: detection accuracy by refinement, noise and bit depth", "[.report]") {
  const auto discs = dense_packing(Packing2DParams{});
  std::printf(
      "| refine | diameter_px | noise | bits | recall | precision | RMS x, y (px) | mean x, y (px) | "
      "chi2 x, y (19 dof) | mean ep (px) |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (double noise : {0.0, 0.015, 0.03})
    for (int bits : {8, 16}) {
      SensorParams sensor;
      sensor.noise_sigma = noise;
      sensor.bit_depth = bits;
      const Image img = render_balls(discs, 2000, 830, BallLook{}, sensor, 7);
      for (int d : {17, 11})
        for (auto ref : {Refinement::centroid, Refinement::radial_symmetry}) {
          LocateParams lp;
          lp.diameter_px = d;
          lp.separation_px = 12;
          lp.minmass = d == 17 ? 3.0 : 1.0;
          lp.refine = ref;
          const auto f = locate(img, lp);
          const auto s = testing::score(f, discs, 2000, 830, d);
          double ep = 0;
          for (double e : f.ep) ep += e;
          ep /= double(std::max<std::size_t>(1, f.size_rows()));
          std::printf("| %s | %d | %.1f %% | %d | %.4f | %.4f | %.4f, %.4f | %+.4f, %+.4f | %.1f, %.1f | %.4f |\n",
                      ref == Refinement::centroid ? "centroid" : "radial_symmetry", d, noise * 100, bits, s.recall(),
                      s.precision(), s.rms_x, s.rms_y, s.mean_x, s.mean_y, testing::chi2_uniform(s.frac_x, 20),
                      testing::chi2_uniform(s.frac_y, 20), ep);
        }
    }
}

TEST_CASE("report: defaults with only diameter_px (empty regions, touching balls)", "[.report]") {
  std::printf(
      "\n| frame | ball (px) | diameter_px | balls expected | recall | precision | phantoms | RMS x, y (px) | "
      "noise | mass threshold |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (double ball_d : {12.5, 16.7, 30.0}) {
    const testing::Scene s = testing::empty_regions_scene(ball_d, 3);
    const int d = int(std::ceil(ball_d)) | 1;
    const auto f = locate(s.image, testing::only_diameter(d));
    const auto sc = testing::score(f, s.balls, s.width, s.height, d);
    std::printf("| empty regions 1200 x 700 | %.1f | %d | %zu | %.4f | %.4f | %zu | %.4f, %.4f | %.4f | %.2f |\n",
                ball_d, d, sc.expected, sc.recall(), sc.precision(), testing::phantoms(f, s.balls), sc.rms_x, sc.rms_y,
                f.noise_sigma, f.mass_threshold);
  }
  for (double ball_d : {10.0, 12.5, 16.7, 20.0, 25.0, 30.0}) {
    Packing2DParams pp = testing::packing_params(900, 640, 7);
    pp.diameter_px = ball_d;
    const auto discs = dense_packing(pp);
    const Image img = render_balls(discs, pp.width_px, pp.height_px, BallLook{}, SensorParams{}, 8);
    for (int d = int(std::ceil(ball_d - 1.0)); d <= int(std::floor(ball_d + 1.0)); ++d) {
      if (d % 2 == 0) continue;
      const auto f = locate(img, testing::only_diameter(d));
      const auto sc = testing::score(f, discs, pp.width_px, pp.height_px, d);
      std::printf("| touching, φ = 0.8, 900 x 640 | %.1f | %d | %zu | %.4f | %.4f | %zu | %.4f, %.4f | %.4f | %.2f |\n",
                  ball_d, d, sc.expected, sc.recall(), sc.precision(), testing::phantoms(f, discs), sc.rms_x, sc.rms_y,
                  f.noise_sigma, f.mass_threshold);
    }
  }
}
