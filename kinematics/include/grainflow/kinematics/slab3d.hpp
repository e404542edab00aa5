// SPDX-License-Identifier: MIT
#pragma once
// Analyses of simulated 3D particles (physical coordinates in mm, y up, z = 0 at the glass; see design.md).
#include <cstddef>
#include <span>
#include <vector>

#include "grainflow/core/config.hpp"

namespace grainflow::kinematics {

/// YAML block `slab3d`.
struct Slab3dParams {
  double slab_width_d = 1.5;                    ///< mid-plane slab thickness (d) for comparison with the camera view
  double z_bin_d = 1.0;                         ///< bin width in z for the mean |v_z|/v_p profile
  double surface_layer_d = 1.5;                 ///< free-surface layer: y > −surface_layer_d·d in the first frame
  double column_half_width_d = 1.0;             ///< column under the punch: |x| < column_half_width_d·d (in the slab)
  double plane_angle_deg = 53.130102354155978;  ///< tilted plane φ (paper: arctan 4/3)
  std::vector<double> plane_point_mm = {};      ///< a point (x, y) of the tilted plane; empty = punch corner (D, 0)
  double plane_width_d = 1.5;                   ///< particles within plane_width_d/2 · d of the tilted plane
};
Slab3dParams read_slab3d_params(const ConfigDocument& doc);

/// One simulated frame, 3N interleaved (x, y, z) arrays; particles in the same order in every frame.
struct Frame3d {
  std::span<const double> position_mm;
  std::span<const double> velocity_mm_s;
  std::size_t count() const { return position_mm.size() / 3; }
};

/// Indices of particles with |z − z_centre| ≤ width/2.
std::vector<std::size_t> slab_particles(const Frame3d& frame, double z_centre_mm, double width_mm);

/// Mean |v_z| / v_p in planes parallel to the glass (bins of width bin_mm from z = 0 to thickness_mm).
struct VzProfile {
  std::vector<double> z_mm;  ///< bin centre
  std::vector<double> mean_abs_vz_over_vp;
  std::vector<long long> count;
};
VzProfile vz_profile(const Frame3d& frame, double thickness_mm, double bin_mm, double punch_speed_mm_s);

/// Particles followed from the first to the last frame: their ids and (x, y, z) at both frames.
struct FollowedParticles {
  std::vector<long long> particle;
  std::vector<double> first_position_mm, last_position_mm;  ///< 3 per particle
};
/// Free-surface layer: particles with y > −depth_mm in `first`.
FollowedParticles free_surface_layer(const Frame3d& first, const Frame3d& last, double depth_mm);
/// Column under the punch: particles of the slab with |x| < half_width_mm in `first`.
FollowedParticles punch_column(const Frame3d& first, const Frame3d& last, std::span<const std::size_t> slab,
                               double half_width_mm);

/// In-plane velocity v∥ = v_x cos φ + v_y sin φ of the particles within half_width_mm of the vertical plane
/// through (px, py) with horizontal direction (cos φ, sin φ) (it contains z). s = distance along (cos φ, sin φ).
struct TiltedPlane {
  std::vector<long long> particle;
  std::vector<double> s_mm, z_mm, v_parallel_mm_s;
};
TiltedPlane tilted_plane(const Frame3d& frame, double px_mm, double py_mm, double phi_rad, double half_width_mm);

}  // namespace grainflow::kinematics
