// SPDX-License-Identifier: MIT
// A settling bed for tests and benchmarks: spheres on a jittered loose grid in an open box (floor y = 0, walls
// x = 0, x = Lx, z = 0, z = Lz), dropped under gravity. Not the scenario's packing generator: just a
// reproducible loose start that settles into a dense bed.
#pragma once
#include <cmath>
#include <cstddef>
#include <random>

#include "grainflow/nscd/world.hpp"

namespace grainflow::nscd::testing {

struct BedSpec {
  std::size_t count = 500;
  double box_x = 8, box_z = 8;  ///< inner sizes
  double diameter = 1, density = 1, mu = 0.4, g = 10;
  double spacing = 1.1;  ///< grid pitch in diameters
  std::uint64_t seed = 1;
};

inline World make_loose_bed(const BedSpec& spec) {
  World w;
  w.gravity = {0, -spec.g, 0};
  w.set_friction(0, 0, spec.mu);
  w.add_plane({0, 0, 0}, {0, 1, 0});
  w.add_plane({0, 0, 0}, {1, 0, 0});
  w.add_plane({spec.box_x, 0, 0}, {-1, 0, 0});
  w.add_plane({0, 0, 0}, {0, 0, 1});
  w.add_plane({0, 0, spec.box_z}, {0, 0, -1});
  const double r = 0.5 * spec.diameter, pitch = spec.spacing * spec.diameter;
  const auto nx = static_cast<std::size_t>((spec.box_x - spec.diameter) / pitch) + 1;
  const auto nz = static_cast<std::size_t>((spec.box_z - spec.diameter) / pitch) + 1;
  std::mt19937_64 rng(spec.seed);
  // Jitter within the grid's free space so that no two spheres start in contact.
  const double jitter = 0.45 * (pitch - spec.diameter);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (std::size_t i = 0; i < spec.count; ++i) {
    const std::size_t layer = i / (nx * nz), k = i % (nx * nz);
    const Vec3 c{r + jitter + static_cast<double>(k % nx) * pitch, r + jitter + static_cast<double>(layer) * pitch,
                 r + jitter + static_cast<double>(k / nx) * pitch};
    w.add_sphere({c.x + u(rng), c.y + u(rng), c.z + u(rng)}, r, spec.density);
  }
  return w;
}

}  // namespace grainflow::nscd::testing
