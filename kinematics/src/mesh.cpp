// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "mesh.hpp"

namespace grainflow::kinematics::detail {

std::vector<std::uint8_t> material_triangles(const Mesh& mesh, std::span<const double> x, std::span<const double> y,
                                             double max_edge, double max_circumradius) {
  std::vector<std::uint8_t> kept(mesh.tri.size(), 0);
  const double max_edge2 = max_edge * max_edge;
  for (std::size_t t = 0; t < mesh.tri.size(); ++t) {
    const auto [a, b, c] = mesh.tri[t];
    const double abx = x[b] - x[a], aby = y[b] - y[a], acx = x[c] - x[a], acy = y[c] - y[a];
    const double bcx = x[c] - x[b], bcy = y[c] - y[b];
    const double ab2 = abx * abx + aby * aby, ac2 = acx * acx + acy * acy, bc2 = bcx * bcx + bcy * bcy;
    const double cross = abx * acy - aby * acx;  // 2 × area, > 0 for CGAL's counter-clockwise faces
    if (!(cross > 0) || std::max({ab2, ac2, bc2}) > max_edge2) continue;
    // Circumradius R = |ab||ac||bc| / (4 A) = |ab||ac||bc| / (2 cross); compare squares to avoid the roots.
    const double r2 = ab2 * ac2 * bc2 / (4 * cross * cross);
    kept[t] = r2 <= max_circumradius * max_circumradius;
  }
  return kept;
}

Adjacency adjacency(const Mesh& mesh, std::span<const std::uint8_t> kept, std::size_t point_count) {
  Adjacency adj;
  adj.offset.assign(point_count + 1, 0);
  for (std::size_t t = 0; t < mesh.tri.size(); ++t)
    if (kept[t])
      for (int v : mesh.tri[t]) adj.offset[static_cast<std::size_t>(v) + 1] += 2;
  for (std::size_t i = 0; i < point_count; ++i) adj.offset[i + 1] += adj.offset[i];
  adj.index.resize(static_cast<std::size_t>(adj.offset[point_count]));
  std::vector<int> fill(adj.offset.begin(), adj.offset.end() - 1);
  for (std::size_t t = 0; t < mesh.tri.size(); ++t) {
    if (!kept[t]) continue;
    const auto& tr = mesh.tri[t];
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<std::size_t>(tr[static_cast<std::size_t>(k)]);
      adj.index[static_cast<std::size_t>(fill[v]++)] = tr[static_cast<std::size_t>((k + 1) % 3)];
      adj.index[static_cast<std::size_t>(fill[v]++)] = tr[static_cast<std::size_t>((k + 2) % 3)];
    }
  }
  // Each interior edge was entered twice: sort and compact every row.
  int write = 0;
  for (std::size_t i = 0; i < point_count; ++i) {
    auto first = adj.index.begin() + adj.offset[i], last = adj.index.begin() + adj.offset[i + 1];
    std::sort(first, last);
    auto end = std::unique(first, last);
    const int start = write;
    for (auto it = first; it != end; ++it) adj.index[static_cast<std::size_t>(write++)] = *it;
    adj.offset[i] = start;
  }
  adj.offset[point_count] = write;
  adj.index.resize(static_cast<std::size_t>(write));
  return adj;
}

}  // namespace grainflow::kinematics::detail
