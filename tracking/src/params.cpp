// SPDX-License-Identifier: MIT
#include "grainflow/tracking/features.hpp"

#include <string>

namespace grainflow::tracking {

LocateParams read_locate_params(const ConfigDocument& doc) {
  LocateParams p;
  auto b = doc.block("tracking");
  b.get("diameter_px", p.diameter_px).get("minmass", p.minmass).get("separation_px", p.separation_px).get("invert", p.invert);
  if (p.diameter_px < 3)
    b.fail("diameter_px", std::to_string(p.diameter_px) +
                              " is too small; use an odd value >= 3 (about the ball diameter in pixels, rounded up)");
  if (p.diameter_px % 2 == 0)
    b.fail("diameter_px", std::to_string(p.diameter_px) + " is even; use an odd value such as " +
                              std::to_string(p.diameter_px + 1));
  if (p.minmass < 0) b.fail("minmass", "must be >= 0");
  if (p.separation_px < 0) b.fail("separation_px", "must be >= 0 (0 means diameter_px + 1)");
  b.finish();
  return p;
}

}  // namespace grainflow::tracking
