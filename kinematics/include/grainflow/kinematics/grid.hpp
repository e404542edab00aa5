// SPDX-License-Identifier: MIT
#pragma once
// Linear interpolation of a per-particle quantity onto a regular grid inside the material only.
#include <cstddef>
#include <span>
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/kinematics/gradients.hpp"

namespace grainflow::kinematics {

/// YAML block `grid`.
struct GridParams {
  double spacing_d = 1.0;  ///< node spacing in particle diameters
};
GridParams read_grid_params(const ConfigDocument& doc);

/// A regular grid; node (i, j) sits at (x0 + i·spacing, y0 + j·spacing), value index j·nx + i.
struct Grid {
  double x0 = 0, y0 = 0, spacing = 1;
  std::size_t nx = 0, ny = 0;
  std::vector<double> values;  ///< NaN outside the material (no kept triangle) or where the data are NaN
  double at(std::size_t i, std::size_t j) const { return values[j * nx + i]; }
};

/// The grid covering the bounding box of the finite (x, y) with the given spacing (> 0).
Grid grid_over(std::span<const double> x, std::span<const double> y, double spacing);

/// Interpolate `values` linearly (barycentric, within the Delaunay triangles kept by the filter of
/// `filter`, as for the gradients) onto the nodes of `grid` (its values are overwritten).
/// Particles with non-finite position or value are left out. `diameter` in the unit of x, y.
void interpolate_to_grid(std::span<const double> x, std::span<const double> y, std::span<const double> values,
                         const GradientParams& filter, double diameter, Grid& grid);

}  // namespace grainflow::kinematics
