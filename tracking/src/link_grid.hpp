// SPDX-License-Identifier: MIT
#pragma once
// Private: linking's view of core's UniformGrid (fixed-radius queries on 2-D points given as x and y arrays,
// callbacks with int indices, as link.cpp's tables use).
#include <array>
#include <cstddef>

#include "grainflow/core/uniform_grid.hpp"

namespace grainflow::tracking::detail {

class GridHash {
 public:
  /// Index points (x[i], y[i]), i < n, in square cells of side ≥ `cell_px` (> 0); doubling the side past
  /// 4 cells per point + 16 keeps scattered points from exhausting memory.
  void build(const double* x, const double* y, std::size_t n, double cell_px) {
    grid_.build(
        n,
        [&](std::size_t i) {
          return std::array<double, 2>{x[i], y[i]};
        },
        [](std::size_t) { return true; }, cell_px, GridSizing{2.0, 4, 16});
  }

  /// Call f(i, squared distance) for every point within `r` of (qx, qy), in increasing index order per cell.
  template <class F>
  void for_each_within(double qx, double qy, double r, F&& f) const {
    grid_.for_each_within({qx, qy}, r, [&](std::size_t i, double d2) { f(static_cast<int>(i), d2); });
  }

 private:
  UniformGrid<2> grid_;
};

}  // namespace grainflow::tracking::detail
