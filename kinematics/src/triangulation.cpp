// SPDX-License-Identifier: MIT
// The only translation unit that includes CGAL: 2D Delaunay triangulation with vertex and face info.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include "mesh.hpp"

namespace grainflow::kinematics::detail {
namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceBase = CGAL::Triangulation_face_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
}  // namespace

Mesh triangulate(std::span<const double> x, std::span<const double> y, std::span<const std::uint8_t> use) {
  Mesh mesh;
  const std::size_t n = x.size();
  mesh.duplicate_of.assign(n, -1);
  std::vector<std::pair<Kernel::Point_2, int>> points;
  points.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (use[i]) points.emplace_back(Kernel::Point_2(x[i], y[i]), static_cast<int>(i));
  // Insert along a Hilbert curve (the middle policy sorts faster than the median one CGAL's range insert uses),
  // each point located from the previous one's face, so that point location costs O(1).
  using SortTraits =
      CGAL::Spatial_sort_traits_adapter_2<Kernel, CGAL::First_of_pair_property_map<std::pair<Kernel::Point_2, int>>>;
  CGAL::spatial_sort(points.begin(), points.end(), SortTraits(), CGAL::Hilbert_sort_middle_policy());
  Delaunay dt;
  Delaunay::Face_handle hint;
  for (const auto& [p, i] : points) {
    const std::size_t before = dt.number_of_vertices();
    const auto v = dt.insert(p, hint);
    if (dt.number_of_vertices() == before) {
      // Coincident with an earlier-inserted point. Keep the row that comes first in the input (insertion
      // order is the Hilbert order, not the input's) and record the other as its duplicate.
      if (i < v->info()) {
        mesh.duplicate_of[static_cast<std::size_t>(v->info())] = i;
        v->info() = i;
      } else {
        mesh.duplicate_of[static_cast<std::size_t>(i)] = v->info();
      }
    } else {
      v->info() = i;
    }
    hint = v->face();
  }
  mesh.dimension = dt.dimension();
  if (dt.dimension() < 2) return mesh;

  int next = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) f->info() = next++;
  mesh.tri.resize(static_cast<std::size_t>(next));
  mesh.nbr.resize(static_cast<std::size_t>(next));
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const auto t = static_cast<std::size_t>(f->info());
    for (int k = 0; k < 3; ++k) {
      mesh.tri[t][static_cast<std::size_t>(k)] = f->vertex(k)->info();
      auto g = f->neighbor(k);
      mesh.nbr[t][static_cast<std::size_t>(k)] = dt.is_infinite(g) ? -1 : g->info();
    }
  }
  return mesh;
}

}  // namespace grainflow::kinematics::detail
