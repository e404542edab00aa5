// SPDX-License-Identifier: MIT
#pragma once
// Private: a uniform-grid spatial hash for fixed-radius neighbour queries on 2-D points (linking, predictor).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace grainflow::tracking::detail {

class GridHash {
 public:
  /// Index points (x[i], y[i]), i < n, in square cells of side ≈ `cell_px` (> 0). The pointers must stay valid
  /// while the grid is queried.
  void build(const double* x, const double* y, std::size_t n, double cell_px) {
    x_ = x;
    y_ = y;
    n_ = n;
    if (n == 0) return;
    double xmin = x[0], xmax = x[0], ymin = y[0], ymax = y[0];
    for (std::size_t i = 1; i < n; ++i) {
      xmin = std::min(xmin, x[i]), xmax = std::max(xmax, x[i]);
      ymin = std::min(ymin, y[i]), ymax = std::max(ymax, y[i]);
    }
    // Cap the cell count at a few per point so that scattered points cannot exhaust memory.
    double cell = cell_px;
    const double max_cells = 4.0 * double(n) + 16.0;
    while (((xmax - xmin) / cell + 1.0) * ((ymax - ymin) / cell + 1.0) > max_cells) cell *= 2.0;
    x0_ = xmin;
    y0_ = ymin;
    inv_cell_ = 1.0 / cell;
    nx_ = int((xmax - xmin) * inv_cell_) + 1;
    ny_ = int((ymax - ymin) * inv_cell_) + 1;
    start_.assign(std::size_t(nx_) * std::size_t(ny_) + 1, 0);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int cx = int((x[i] - x0_) * inv_cell_), cy = int((y[i] - y0_) * inv_cell_);
      cell_of_[i] = cy * nx_ + cx;
      ++start_[std::size_t(cell_of_[i]) + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    items_.resize(n);
    fill_.assign(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items_[std::size_t(fill_[std::size_t(cell_of_[i])]++)] = int(i);
  }

  /// Call f(i, squared distance) for every point within `r` of (qx, qy), in increasing index order per cell.
  template <class F>
  void for_each_within(double qx, double qy, double r, F&& f) const {
    if (n_ == 0) return;
    const int cx0 = std::max(0, int(std::floor((qx - r - x0_) * inv_cell_)));
    const int cx1 = std::min(nx_ - 1, int(std::floor((qx + r - x0_) * inv_cell_)));
    const int cy0 = std::max(0, int(std::floor((qy - r - y0_) * inv_cell_)));
    const int cy1 = std::min(ny_ - 1, int(std::floor((qy + r - y0_) * inv_cell_)));
    const double r2 = r * r;
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) {
        const int c = cy * nx_ + cx;
        for (int k = start_[std::size_t(c)]; k < start_[std::size_t(c) + 1]; ++k) {
          const int i = items_[std::size_t(k)];
          const double dx = x_[i] - qx, dy = y_[i] - qy, d2 = dx * dx + dy * dy;
          if (d2 <= r2) f(i, d2);
        }
      }
  }

 private:
  const double* x_ = nullptr;
  const double* y_ = nullptr;
  std::size_t n_ = 0;
  double x0_ = 0, y0_ = 0, inv_cell_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<int> start_, items_, fill_, cell_of_;
};

}  // namespace grainflow::tracking::detail
