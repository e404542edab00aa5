// SPDX-License-Identifier: MIT
#pragma once
// Velocity gradients of one frame of scattered particles (paper Sec. 2.3) and the rate measures built on them.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"

namespace grainflow::kinematics {

/// Per-particle validity bits (column `flags` of fields.h5). A row whose gradient bits are set carries NaN
/// gradients and rates; values are never invented.
enum PointFlag : std::uint32_t {
  kFlagBadInput = 1u << 0,             ///< position or velocity not finite (e.g. NaN velocity at a track end)
  kFlagDuplicate = 1u << 1,            ///< same position as an earlier row of the frame (the first row is used)
  kFlagNoSupport = 1u << 2,            ///< no material triangle left around the particle after filtering
  kFlagDegenerateFrame = 1u << 3,      ///< the frame has < 3 usable particles or they are all collinear
  kFlagBoundary = 1u << 4,             ///< on the material's boundary: gradient from the boundary fit (still valid)
  kFlagSingularFit = 1u << 5,          ///< least-squares gradient system singular (neighbours collinear)
  kFlagStrainNoReference = 1u << 8,    ///< particle unlinked or absent from the reference frame
  kFlagStrainFewNeighbours = 1u << 9,  ///< fewer reference neighbours than strain.min_neighbours
  kFlagStrainSingular = 1u << 10,      ///< reference neighbours do not span the plane/space
};
/// Bits that make the gradient (and rate) values of a row invalid.
inline constexpr std::uint32_t kGradientInvalidMask =
    kFlagBadInput | kFlagDuplicate | kFlagNoSupport | kFlagDegenerateFrame | kFlagSingularFit;
/// Bits that make the accumulated-strain values of a row invalid (the strain needs positions only, so a NaN
/// velocity does not invalidate it; a non-finite position sets kFlagStrainNoReference too).
inline constexpr std::uint32_t kStrainInvalidMask =
    kFlagStrainNoReference | kFlagStrainFewNeighbours | kFlagStrainSingular;

/// `gradients.method`.
enum class GradientMethod {
  delaunay,      ///< the paper's heightfield normals (area-weighted, see docs/kinematics.md)
  least_squares  ///< linear least-squares fit over the Delaunay neighbours
};

/// YAML block `gradients`.
struct GradientParams {
  GradientMethod method = GradientMethod::delaunay;  ///< `gradients.method`
  /// Particle diameter d of camera data in px (simulation data use the simulated diameter in mm instead).
  double diameter_px = 15.0;
  /// Triangles with a longest edge above max_edge_d · d are not material (voids, across the punch, hull).
  double max_edge_d = 2.0;
  /// Triangles with a circumradius above max_circumradius_d · d are not material (slivers along the hull).
  double max_circumradius_d = 1.0;
};
/// Read block `gradients`; validates ranges (ConfigError naming the key).
GradientParams read_gradient_params(const ConfigDocument& doc);

/// Gradients of one frame. Units: velocity unit per position unit (e.g. px/frame per px = 1/frame).
struct FrameGradients {
  std::vector<double> dudx, dudy, dvdx, dvdy;  ///< NaN where flags & kGradientInvalidMask
  std::vector<std::uint32_t> flags;            ///< PointFlag bits
  std::size_t triangles = 0;                   ///< finite Delaunay triangles
  std::size_t triangles_kept = 0;              ///< of them, material triangles used
};

/// Velocity gradients at every particle of one frame.
/// @param x, y  positions (any length unit; px for camera data, mm for simulations), equal lengths
/// @param u, v  velocity components (any unit); non-finite values flag the particle kFlagBadInput and it is
///              left out of the triangulation
/// @param params  method and triangle filter
/// @param diameter  particle diameter d in the unit of x, y (> 0): scales the triangle filter
/// Never throws on degenerate data (fewer than 3 points, collinear or duplicate points): rows are flagged.
FrameGradients compute_gradients(std::span<const double> x, std::span<const double> y, std::span<const double> u,
                                 std::span<const double> v, const GradientParams& params, double diameter);

/// Rate measures of one particle (paper Sec. 2.3), same unit as the gradients.
struct Rates {
  double vorticity;              ///< ω = ∂u/∂y − ∂v/∂x in image coordinates (y down): counter-clockwise > 0
  double exx, eyy, exy;          ///< ε̇xx = ∂u/∂x, ε̇yy = ∂v/∂y, ε̇xy = (∂u/∂y + ∂v/∂x)/2
  double strain_rate_invariant;  ///< ε̇S = (2/3)·sqrt(½[(ε̇xx−ε̇yy)² + ε̇xx² + ε̇yy²] + 3ε̇xy²)
};
/// Rates from one particle's gradient. `y_down` = true for image coordinates (the paper's formula as written);
/// false for physical coordinates with y up, where ω = ∂v/∂x − ∂u/∂y and ε̇xy = −(∂u/∂y + ∂v/∂x)/2 so that
/// both conventions give the same numbers for the same motion seen on the image (counter-clockwise ω > 0).
/// NaN in → NaN out (no comparison with NaN is made).
Rates rates_from_gradient(double dudx, double dudy, double dvdx, double dvdy, bool y_down = true);

}  // namespace grainflow::kinematics
