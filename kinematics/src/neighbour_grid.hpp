// SPDX-License-Identifier: MIT
#pragma once
// Private: uniform-grid fixed-radius neighbour search in 2D or 3D (cell = search radius, so a query visits
// 3^dim cells). Points with non-finite coordinates are left out.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace grainflow::kinematics::detail {

template <int Dim>
class NeighbourGrid {
 public:
  /// `positions`: Dim interleaved coordinates per point.
  NeighbourGrid(std::span<const double> positions, double radius) : pos_(positions), radius_(radius) {
    const std::size_t n = positions.size() / Dim;
    lo_.fill(INFINITY);
    std::array<double, Dim> hi;
    hi.fill(-INFINITY);
    std::size_t finite = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!ok(i)) continue;
      ++finite;
      for (int k = 0; k < Dim; ++k) lo_[k] = std::min(lo_[k], pos_[i * Dim + k]), hi[k] = std::max(hi[k], pos_[i * Dim + k]);
    }
    if (finite == 0) return;
    cell_ = radius;
    // Keep the cell count within a few per point even if stray points stretch the bounding box.
    for (;;) {
      std::size_t cells = 1;
      for (int k = 0; k < Dim; ++k) {
        dims_[k] = static_cast<long long>((hi[k] - lo_[k]) / cell_) + 1;
        cells *= static_cast<std::size_t>(dims_[k]);
      }
      if (cells <= 4 * finite + 64) break;
      cell_ *= 1.5;
    }
    std::size_t cells = 1;
    for (int k = 0; k < Dim; ++k) cells *= static_cast<std::size_t>(dims_[k]);
    start_.assign(cells + 1, 0);
    std::vector<std::uint32_t> cell_of(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (ok(i)) cell_of[i] = static_cast<std::uint32_t>(cell_index(i)), ++start_[cell_of[i] + 1];
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    items_.resize(start_[cells]);
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (ok(i)) items_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  bool ok(std::size_t i) const {
    for (int k = 0; k < Dim; ++k)
      if (!std::isfinite(pos_[i * Dim + k])) return false;
    return true;
  }

  /// Calls f(j, separation) for every point j ≠ i within the radius of point i (i must be finite).
  template <class F>
  void for_each_neighbour(std::size_t i, F&& f) const {
    if (items_.empty()) return;
    std::array<long long, Dim> c;
    for (int k = 0; k < Dim; ++k) c[k] = coord(pos_[i * Dim + k], k);
    const double r2 = radius_ * radius_;
    std::array<long long, Dim> lo, hi;
    for (int k = 0; k < Dim; ++k) lo[k] = std::max(0LL, c[k] - 1), hi[k] = std::min(dims_[k] - 1, c[k] + 1);
    std::array<long long, Dim> q = lo;
    for (;;) {
      std::size_t cell = 0;
      for (int k = Dim - 1; k >= 0; --k) cell = cell * static_cast<std::size_t>(dims_[k]) + static_cast<std::size_t>(q[k]);
      for (std::uint32_t s = start_[cell]; s < start_[cell + 1]; ++s) {
        const std::size_t j = items_[s];
        if (j == i) continue;
        std::array<double, Dim> sep;
        double d2 = 0;
        for (int k = 0; k < Dim; ++k) sep[k] = pos_[j * Dim + k] - pos_[i * Dim + k], d2 += sep[k] * sep[k];
        if (d2 <= r2) f(j, sep);
      }
      int k = 0;
      while (k < Dim && q[k] == hi[k]) q[k] = lo[k], ++k;
      if (k == Dim) break;
      ++q[k];
    }
  }

 private:
  long long coord(double v, int k) const {
    return std::clamp(static_cast<long long>((v - lo_[k]) / cell_), 0LL, dims_[k] - 1);
  }
  std::size_t cell_index(std::size_t i) const {
    std::size_t cell = 0;
    for (int k = Dim - 1; k >= 0; --k)
      cell = cell * static_cast<std::size_t>(dims_[k]) + static_cast<std::size_t>(coord(pos_[i * Dim + k], k));
    return cell;
  }
  std::span<const double> pos_;
  double radius_;
  double cell_ = 1;
  std::array<double, Dim> lo_{};
  std::array<long long, Dim> dims_{};
  std::vector<std::uint32_t> start_, items_;
};

}  // namespace grainflow::kinematics::detail
