// SPDX-License-Identifier: MIT
// Not a test: `test_tracking "[.report]"` prints the accuracy table of docs/tracking.md (Detection).
#include <cstdio>

#include <catch2/catch.hpp>

#include "test_locate_support.hpp"

using namespace grainflow::tracking;

TEST_CASE("report: detection accuracy by refinement, noise and bit depth", "[.report]") {
  const auto discs = dense_packing(Packing2DParams{});
  std::printf("| refine | diameter_px | noise | bits | recall | precision | RMS x, y (px) | mean x, y (px) | "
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
                      ref == Refinement::centroid ? "centroid" : "radial_symmetry", d, noise * 100, bits,
                      s.recall(), s.precision(), s.rms_x, s.rms_y, s.mean_x, s.mean_y,
                      testing::chi2_uniform(s.frac_x, 20), testing::chi2_uniform(s.frac_y, 20), ep);
        }
    }
}
