// SPDX-License-Identifier: MIT
// The one spatial hash of grainflow: a uniform grid of cells over 2-D or 3-D points, built by a stable counting
// sort, for fixed-radius neighbour queries (tracking's linking and predictor, kinematics' strain neighbours,
// nscd's contact detection). Header-only and plain data, so the modules' inner loops inline it.
//
// Visit order, which callers that sum over neighbours rely on for bit-identical results: cells in increasing
// linear index (axis 0 fastest), and within a cell the points in increasing index. A cell coordinate is
// floor((v − lo) / side), clamped into the grid: the same rule when building and when querying, so a query
// finds exactly the points within its radius whatever the cell side.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace grainflow {

/// How the grid chooses its cell side from the one asked for. A few far-flung points must not make the grid
/// huge: while the cell count exceeds cells_per_point · (points indexed) + extra_cells, the side grows by
/// `growth`. A larger side only costs time (more points per cell), never correctness.
struct GridSizing {
  double growth = 1.5;         ///< factor (> 1) the side grows by while there are too many cells
  double cells_per_point = 4;  ///< cap on the cell count per indexed point
  double extra_cells = 64;     ///< cells allowed on top of that (small sets)
};

template <int Dim>
class UniformGrid {
  static_assert(Dim == 2 || Dim == 3, "UniformGrid: 2-D or 3-D points");

 public:
  using Point = std::array<double, Dim>;
  using Cell = std::array<std::size_t, Dim>;

  /// Index the points coord(i), i < n, for which keep(i) is true, in cells of side ≥ `cell` (same unit as the
  /// coordinates, > 0). `period[k]` > 0 makes axis k periodic with that period: coordinates there must lie in
  /// [0, period), the axis gets a whole number of cells over the period (each at least `cell` wide when the
  /// period allows), and `for_each_near` wraps around it. The grid keeps its own copy of the points.
  template <class Coord, class Keep>
  void build(std::size_t n, Coord&& coord, Keep&& keep, double cell, const GridSizing& sizing = {},
             const Point& period = {}) {
    items_.clear();
    points_.clear();
    start_.assign(1, 0);
    dims_.fill(1);
    std::size_t kept = 0;
    Point lo, hi;
    lo.fill(INFINITY);
    hi.fill(-INFINITY);
    for (std::size_t i = 0; i < n; ++i) {
      if (!keep(i)) continue;
      ++kept;
      const Point p = coord(i);
      for (int k = 0; k < Dim; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
    if (kept == 0) return;
    for (int k = 0; k < Dim; ++k) {
      periodic_[k] = period[k] > 0;
      if (periodic_[k]) lo[k] = 0, hi[k] = period[k];
    }
    double side = cell;
    const double max_cells = sizing.cells_per_point * static_cast<double>(kept) + sizing.extra_cells;
    for (;;) {
      double cells = 1;
      for (int k = 0; k < Dim; ++k) {
        dims_[k] = static_cast<std::size_t>((hi[k] - lo[k]) / side) + 1;
        cells *= static_cast<double>(dims_[k]);
      }
      if (cells <= max_cells) break;
      side *= sizing.growth;
    }
    for (int k = 0; k < Dim; ++k) {
      lo_[k] = lo[k];
      side_[k] = side;
      if (periodic_[k]) {
        dims_[k] = std::max<std::size_t>(1, static_cast<std::size_t>(period[k] / side));
        side_[k] = period[k] / static_cast<double>(dims_[k]);
      }
    }
    std::size_t cells = 1;
    for (int k = 0; k < Dim; ++k) cells *= dims_[k];
    // Stable counting sort by cell: ascending point index within each cell.
    start_.assign(cells + 1, 0);
    cell_of_.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (keep(i)) cell_of_[i] = static_cast<std::uint32_t>(linear(cell_of(coord(i)))), ++start_[cell_of_[i] + 1];
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    items_.resize(kept);
    points_.resize(kept);
    fill_.assign(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (keep(i)) {
        const std::uint32_t s = fill_[cell_of_[i]]++;
        items_[s] = static_cast<std::uint32_t>(i);
        points_[s] = coord(i);
      }
  }

  /// True when no point is indexed.
  bool empty() const { return items_.empty(); }

  /// The cell of a point (clamped into the grid).
  Cell cell_of(const Point& p) const {
    Cell c;
    for (int k = 0; k < Dim; ++k) c[k] = axis_cell(p[k], k);
    return c;
  }

  /// f(j) for every indexed point j in the 3^Dim block of cells around cell `c` (wrapped on periodic axes, each
  /// cell once), in the grid's visit order. With a cell side ≥ the interaction distance this holds every
  /// neighbour; the caller measures the distances (and applies its own periodic images).
  template <class F>
  void for_each_near(const Cell& c, F&& f) const {
    if (empty()) return;
    std::array<std::array<std::size_t, 3>, Dim> along;
    std::array<int, Dim> count;
    for (int k = 0; k < Dim; ++k) {
      count[k] = 0;
      if (periodic_[k]) {
        const std::size_t d = dims_[k];
        for (const std::size_t s : {(c[k] + d - 1) % d, c[k], (c[k] + 1) % d})
          if (std::find(along[k].begin(), along[k].begin() + count[k], s) == along[k].begin() + count[k])
            along[k][static_cast<std::size_t>(count[k]++)] = s;
        for (int u = 1; u < count[k]; ++u)  // at most three: an insertion sort keeps the visit order ascending
          for (auto v = static_cast<std::size_t>(u); v > 0 && along[k][v - 1] > along[k][v]; --v)
            std::swap(along[k][v - 1], along[k][v]);
      } else {
        for (std::size_t s = c[k] > 0 ? c[k] - 1 : 0; s <= std::min(dims_[k] - 1, c[k] + 1); ++s)
          along[k][static_cast<std::size_t>(count[k]++)] = s;
      }
    }
    std::array<int, Dim> q{};
    for (;;) {
      Cell at;
      for (int k = 0; k < Dim; ++k) at[k] = along[k][static_cast<std::size_t>(q[k])];
      const std::size_t id = linear(at);
      for (std::uint32_t s = start_[id]; s < start_[id + 1]; ++s) f(static_cast<std::size_t>(items_[s]));
      int k = 0;
      while (k < Dim && ++q[k] == count[k]) q[k] = 0, ++k;
      if (k == Dim) return;
    }
  }

  /// f(j, d²) for every indexed point j with |p_j − q|² ≤ r² (no periodic images), in the grid's visit order.
  /// d² = Σ_k (p_j,k − q_k)², summed over k in order.
  template <class F>
  void for_each_within(const Point& q, double r, F&& f) const {
    if (empty() || !(r >= 0)) return;
    Cell a, b;
    for (int k = 0; k < Dim; ++k) {
      const double first = std::floor((q[k] - r - lo_[k]) / side_[k]);
      const double last = std::floor((q[k] + r - lo_[k]) / side_[k]);
      if (!(last >= 0) || !(first < static_cast<double>(dims_[k]))) return;  // beyond the grid (or NaN)
      a[k] = first > 0 ? static_cast<std::size_t>(first) : 0;
      b[k] = last < static_cast<double>(dims_[k]) ? static_cast<std::size_t>(last) : dims_[k] - 1;
    }
    const double r2 = r * r;
    Cell at = a;
    for (;;) {
      const std::size_t id = linear(at);
      for (std::uint32_t s = start_[id]; s < start_[id + 1]; ++s) {
        const Point& p = points_[s];
        double d2 = 0;
        for (int k = 0; k < Dim; ++k) {
          const double d = p[k] - q[k];
          d2 += d * d;
        }
        if (d2 <= r2) f(static_cast<std::size_t>(items_[s]), d2);
      }
      int k = 0;
      while (k < Dim && at[k] == b[k]) at[k] = a[k], ++k;
      if (k == Dim) return;
      ++at[k];
    }
  }

  /// The side of the cells along axis k after sizing (≥ the side asked for unless a period forced it lower).
  double cell_side(int k) const { return side_[static_cast<std::size_t>(k)]; }

 private:
  std::size_t axis_cell(double v, int k) const {
    const double f = (v - lo_[k]) / side_[k];
    if (!(f > 0)) return 0;  // below the grid, or NaN
    return f < static_cast<double>(dims_[k]) ? std::min(dims_[k] - 1, static_cast<std::size_t>(f)) : dims_[k] - 1;
  }
  std::size_t linear(const Cell& c) const {
    std::size_t id = 0;
    for (int k = Dim - 1; k >= 0; --k) id = id * dims_[k] + c[k];
    return id;
  }

  Point lo_{}, side_{};
  Cell dims_{};
  std::array<bool, Dim> periodic_{};
  std::vector<std::uint32_t> start_, items_, cell_of_, fill_;
  std::vector<Point> points_;
};

}  // namespace grainflow
