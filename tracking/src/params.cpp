// SPDX-License-Identifier: MIT
#include "grainflow/tracking/features.hpp"

#include <string>

namespace grainflow::tracking {

LocateParams read_locate_params(const ConfigDocument& doc) {
  LocateParams p;
  auto b = doc.block("tracking");
  b.get("diameter_px", p.diameter_px, 3, 1001)
      .get("minmass", p.minmass, 0, 1e12)
      .get("separation_px", p.separation_px, 0, 1000)
      .get("invert", p.invert);
  b.get_enum("shape", p.shape, {{"peak", Shape::peak}, {"disc", Shape::disc}})
      .get_enum("refine", p.refine,
                {{"radial_symmetry", Refinement::radial_symmetry}, {"centroid", Refinement::centroid}})
      .get("refine_radius_px", p.refine_radius_px, 0, 500)
      .get("noise_size_px", p.noise_size_px, 1e-3, 100)
      .get("min_snr", p.min_snr, 0, 1000)
      .get("max_rim_ratio", p.max_rim_ratio, 0, 100);
  if (p.refine_radius_px < 0) b.fail("refine_radius_px", "must be >= 0 (0 means 0.3 x diameter_px)");
  if (!(p.noise_size_px > 0)) b.fail("noise_size_px", "must be > 0 (about 1 px)");
  if (p.diameter_px < 3)
    b.fail("diameter_px", std::to_string(p.diameter_px) +
                              " is too small; use an odd value >= 3 (about the ball diameter in pixels, rounded up)");
  if (p.diameter_px % 2 == 0)
    b.fail("diameter_px",
           std::to_string(p.diameter_px) + " is even; use an odd value such as " + std::to_string(p.diameter_px + 1));
  if (p.minmass < 0) b.fail("minmass", "must be >= 0");
  if (!(p.min_snr >= 0)) b.fail("min_snr", "must be >= 0 (0 turns the noise-based acceptance off; default 3)");
  if (!(p.max_rim_ratio >= 0)) b.fail("max_rim_ratio", "must be >= 0 (0 turns the rim test off; default 0.5)");
  if (p.separation_px < 0) b.fail("separation_px", "must be >= 0 (0 means 0.7 x diameter_px)");
  b.finish();
  return p;
}

}  // namespace grainflow::tracking
