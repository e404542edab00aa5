// SPDX-License-Identifier: MIT
#pragma once
// Private: the Delaunay triangulation of one frame as plain index arrays (CGAL stays in triangulation.cpp),
// the material-triangle filter and the vertex adjacency built on it.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace grainflow::kinematics::detail {

struct Mesh {
  std::vector<std::array<int, 3>> tri;  ///< counter-clockwise (in x–y) vertex indices into the input arrays
  std::vector<std::array<int, 3>> nbr;  ///< triangle across the edge opposite tri[t][k]; −1 on the convex hull
  std::vector<int> duplicate_of;        ///< per input point: −1, or the input point it coincides with
  int dimension = -1;                   ///< CGAL's: −1 empty, 0 one point, 1 all collinear, 2 proper
};

/// Delaunay triangulation (CGAL, exact predicates) of the points with use[i] != 0.
Mesh triangulate(std::span<const double> x, std::span<const double> y, std::span<const std::uint8_t> use);

/// Material triangles: longest edge ≤ max_edge and circumradius ≤ max_circumradius (data units).
std::vector<std::uint8_t> material_triangles(const Mesh& mesh, std::span<const double> x, std::span<const double> y,
                                             double max_edge, double max_circumradius);

/// Vertex neighbours over the kept triangles, compressed rows: neighbours of i are
/// index[offset[i] .. offset[i+1]), sorted, unique.
struct Adjacency {
  std::vector<int> offset, index;
  std::span<const int> of(int i) const {
    return {index.data() + offset[static_cast<std::size_t>(i)],
            static_cast<std::size_t>(offset[static_cast<std::size_t>(i) + 1] - offset[static_cast<std::size_t>(i)])};
  }
};
Adjacency adjacency(const Mesh& mesh, std::span<const std::uint8_t> kept, std::size_t point_count);

}  // namespace grainflow::kinematics::detail
