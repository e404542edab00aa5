// SPDX-License-Identifier: MIT
// Grid interpolation inside the material: each node inside a kept Delaunay triangle takes the barycentric
// (linear) interpolant of the triangle's three values; nodes in no kept triangle (the punch, voids, outside the
// packing) stay NaN.
#include <algorithm>
#include <cmath>
#include <limits>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/kinematics/grid.hpp"
#include "mesh.hpp"

namespace grainflow::kinematics {

Grid grid_over(std::span<const double> x, std::span<const double> y, double spacing) {
  if (!(spacing > 0)) throw InputError("grid spacing must be > 0");
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i]))
      x0 = std::min(x0, x[i]), x1 = std::max(x1, x[i]), y0 = std::min(y0, y[i]), y1 = std::max(y1, y[i]);
  Grid g;
  g.spacing = spacing;
  if (!(x1 >= x0)) return g;
  g.x0 = x0, g.y0 = y0;
  g.nx = static_cast<std::size_t>(std::floor((x1 - x0) / spacing)) + 1;
  g.ny = static_cast<std::size_t>(std::floor((y1 - y0) / spacing)) + 1;
  g.values.assign(g.nx * g.ny, kNaN);
  return g;
}

void interpolate_to_grid(std::span<const double> x, std::span<const double> y, std::span<const double> values,
                         const GradientParams& filter, double diameter, Grid& grid) {
  const std::size_t n = x.size();
  if (y.size() != n || values.size() != n)
    throw InputError("interpolate_to_grid: x, y, values must have equal lengths");
  if (!(diameter > 0) || !(grid.spacing > 0)) throw InputError("interpolate_to_grid: diameter and spacing must be > 0");
  grid.values.assign(grid.nx * grid.ny, kNaN);
  std::vector<std::uint8_t> use(n);
  std::size_t usable = 0;
  for (std::size_t i = 0; i < n; ++i)
    usable += use[i] = std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(values[i]);
  if (usable < 3 || grid.values.empty()) return;
  const detail::Mesh mesh = detail::triangulate(x, y, use);
  if (mesh.dimension < 2) return;
  const auto kept =
      detail::material_triangles(mesh, x, y, filter.max_edge_d * diameter, filter.max_circumradius_d * diameter);
  const double h = grid.spacing;
  for (std::size_t t = 0; t < mesh.tri.size(); ++t) {
    if (!kept[t]) continue;
    const auto [a, b, c] = mesh.tri[t];
    const double xa = x[a], ya = y[a], xb = x[b], yb = y[b], xc = x[c], yc = y[c];
    const double det = (xb - xa) * (yc - ya) - (xc - xa) * (yb - ya);  // > 0 (counter-clockwise, kept)
    const double lo_x = std::min({xa, xb, xc}), hi_x = std::max({xa, xb, xc});
    const double lo_y = std::min({ya, yb, yc}), hi_y = std::max({ya, yb, yc});
    const long i0 = std::max(0L, static_cast<long>(std::ceil((lo_x - grid.x0) / h)));
    const long i1 = std::min(static_cast<long>(grid.nx) - 1, static_cast<long>(std::floor((hi_x - grid.x0) / h)));
    const long j0 = std::max(0L, static_cast<long>(std::ceil((lo_y - grid.y0) / h)));
    const long j1 = std::min(static_cast<long>(grid.ny) - 1, static_cast<long>(std::floor((hi_y - grid.y0) / h)));
    for (long j = j0; j <= j1; ++j)
      for (long i = i0; i <= i1; ++i) {
        const double px = grid.x0 + static_cast<double>(i) * h, py = grid.y0 + static_cast<double>(j) * h;
        const double wb = ((px - xa) * (yc - ya) - (xc - xa) * (py - ya)) / det;
        const double wc = ((xb - xa) * (py - ya) - (px - xa) * (yb - ya)) / det;
        const double wa = 1 - wb - wc;
        constexpr double eps = -1e-12;  // nodes on a shared edge may be taken by either triangle: same value
        if (wa < eps || wb < eps || wc < eps) continue;
        grid.values[static_cast<std::size_t>(j) * grid.nx + static_cast<std::size_t>(i)] =
            wa * values[a] + wb * values[b] + wc * values[c];
      }
  }
}

}  // namespace grainflow::kinematics
