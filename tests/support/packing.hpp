// SPDX-License-Identifier: MIT
#pragma once
// Synthetic particle layouts for the kinematics tests and benchmarks: a jittered triangular (dense) packing in a
// rectangle with an optional punch-like notch cut from its top edge, with the distance of every particle to the
// material's boundary known analytically.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace grainflow::test {

struct Packing {
  std::vector<double> x, y;           ///< image coordinates (y down)
  std::vector<double> boundary_dist;  ///< distance to the material region's boundary
  double diameter = 1;
};

/// Region [0, width] × [0, height] minus the notch [notch_x0, notch_x1] × [0, notch_depth] (none if depth ≤ 0).
struct Region {
  double width, height, notch_x0 = 0, notch_x1 = 0, notch_depth = 0;
  bool contains(double px, double py) const {
    if (px < 0 || px > width || py < 0 || py > height) return false;
    return !(notch_depth > 0 && px > notch_x0 && px < notch_x1 && py < notch_depth);
  }
  double boundary_distance(double px, double py) const {
    std::vector<std::array<double, 2>> poly = {{0, 0}, {width, 0}, {width, height}, {0, height}};
    if (notch_depth > 0)
      poly = {{0, 0},        {notch_x0, 0}, {notch_x0, notch_depth}, {notch_x1, notch_depth},
              {notch_x1, 0}, {width, 0},    {width, height},         {0, height}};
    double best = 1e300;
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const auto& a = poly[k];
      const auto& b = poly[(k + 1) % poly.size()];
      const double ex = b[0] - a[0], ey = b[1] - a[1];
      const double t = std::clamp(((px - a[0]) * ex + (py - a[1]) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
      best = std::min(best, std::hypot(px - a[0] - t * ex, py - a[1] - t * ey));
    }
    return best;
  }
};

/// Triangular lattice of spacing `diameter`, each point displaced uniformly by up to ±jitter·diameter per axis.
inline Packing jittered_packing(const Region& region, double diameter, double jitter, unsigned long long seed) {
  Packing p;
  p.diameter = diameter;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jit(-jitter * diameter, jitter * diameter);
  const double row = diameter * std::sqrt(3.0) / 2;
  int r = 0;
  for (double yy = 0.5 * diameter; yy <= region.height - 0.5 * diameter; yy += row, ++r) {
    for (double xx = 0.5 * diameter + (r % 2) * 0.5 * diameter; xx <= region.width - 0.5 * diameter; xx += diameter) {
      const double px = xx + jit(rng), py = yy + jit(rng);
      if (!region.contains(px, py) || region.boundary_distance(px, py) < 0.4 * diameter) continue;
      p.x.push_back(px);
      p.y.push_back(py);
      p.boundary_dist.push_back(region.boundary_distance(px, py));
    }
  }
  return p;
}

/// Uniformly random points in [0, width] × [0, height].
inline Packing random_points(double width, double height, std::size_t count, unsigned long long seed) {
  Packing p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0, width), uy(0, height);
  Region region{width, height};
  for (std::size_t i = 0; i < count; ++i) {
    p.x.push_back(ux(rng));
    p.y.push_back(uy(rng));
    p.boundary_dist.push_back(region.boundary_distance(p.x.back(), p.y.back()));
  }
  p.diameter = std::sqrt(width * height / static_cast<double>(count));
  return p;
}

}  // namespace grainflow::test
