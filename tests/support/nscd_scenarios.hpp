// SPDX-License-Identifier: MIT
#pragma once
// Scenarios small enough for unit tests, shared by the nscd tests that run the real simulator.
#include <string>

namespace grainflow::test {

/// 150 spheres in a 12 × 10 × 2 mm box, a 4 mm punch pushed 0.5 mm at 15 mm/s: about 600 steps, 12 frames,
/// under a few seconds. `seed` selects the packing.
inline std::string micro_scenario_yaml(int seed) {
  return R"(
box:       { length_mm: 12, height_mm: 10, thickness_mm: 2 }
punch:     { width_mm: 4, height_mm: 6, thickness_mm: 2, speed_mm_s: 15, travel_mm: 0.5 }
particles: { diameter_mm: 1, count: 150 }
time:      { step: 2.0e-3, settle_time: 0.1 }
solver:    { tolerance: 1.0e-3, max_iterations: 100 }
packing:   { target_fraction: 0.45 }
output:    { every_steps: 50 }
run:       { seed: )" +
         std::to_string(seed) + " }\n";
}

}  // namespace grainflow::test
