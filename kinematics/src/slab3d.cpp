// SPDX-License-Identifier: MIT
// 3D analyses of simulated particles (paper Sec. 4): mid-plane slab, |v_z| profile, followed layers, tilted plane.
#include <cmath>

#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/slab3d.hpp"

namespace grainflow::kinematics {
namespace {
FollowedParticles follow(const Frame3d& first, const Frame3d& last, const std::vector<std::size_t>& chosen) {
  FollowedParticles f;
  for (std::size_t i : chosen) {
    f.particle.push_back(static_cast<long long>(i));
    for (int k = 0; k < 3; ++k) {
      f.first_position_mm.push_back(first.position_mm[3 * i + static_cast<std::size_t>(k)]);
      f.last_position_mm.push_back(last.position_mm[3 * i + static_cast<std::size_t>(k)]);
    }
  }
  return f;
}
void check_same(const Frame3d& a, const Frame3d& b) {
  if (a.count() != b.count()) throw InputError("the first and last simulation frames have different particle counts");
}
}  // namespace

std::vector<std::size_t> slab_particles(const Frame3d& frame, double z_centre_mm, double width_mm) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < frame.count(); ++i)
    if (std::abs(frame.position_mm[3 * i + 2] - z_centre_mm) <= 0.5 * width_mm) out.push_back(i);
  return out;
}

VzProfile vz_profile(const Frame3d& frame, double thickness_mm, double bin_mm, double punch_speed_mm_s) {
  if (!(bin_mm > 0) || !(thickness_mm > 0)) throw InputError("vz_profile: thickness and bin width must be > 0");
  if (!(punch_speed_mm_s > 0)) throw InputError("vz_profile: the punch speed must be > 0 to normalise |v_z| by it");
  const auto bins = static_cast<std::size_t>(std::ceil(thickness_mm / bin_mm));
  VzProfile p;
  std::vector<double> sum(bins, 0.0);
  p.count.assign(bins, 0);
  for (std::size_t i = 0; i < frame.count(); ++i) {
    const double z = frame.position_mm[3 * i + 2], vz = frame.velocity_mm_s[3 * i + 2];
    if (!std::isfinite(z) || !std::isfinite(vz) || z < 0 || z >= thickness_mm) continue;
    const auto b = std::min(bins - 1, static_cast<std::size_t>(z / bin_mm));
    sum[b] += std::abs(vz), ++p.count[b];
  }
  for (std::size_t b = 0; b < bins; ++b) {
    p.z_mm.push_back((static_cast<double>(b) + 0.5) * bin_mm);
    p.mean_abs_vz_over_vp.push_back(p.count[b] ? sum[b] / static_cast<double>(p.count[b]) / punch_speed_mm_s
                                               : std::nan(""));
  }
  return p;
}

FollowedParticles free_surface_layer(const Frame3d& first, const Frame3d& last, double depth_mm) {
  check_same(first, last);
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < first.count(); ++i)
    if (first.position_mm[3 * i + 1] > -depth_mm) chosen.push_back(i);
  return follow(first, last, chosen);
}

FollowedParticles punch_column(const Frame3d& first, const Frame3d& last, std::span<const std::size_t> slab,
                               double half_width_mm) {
  check_same(first, last);
  std::vector<std::size_t> chosen;
  for (std::size_t i : slab)
    if (std::abs(first.position_mm[3 * i]) < half_width_mm) chosen.push_back(i);
  return follow(first, last, chosen);
}

TiltedPlane tilted_plane(const Frame3d& frame, double px_mm, double py_mm, double phi_rad, double half_width_mm) {
  const double c = std::cos(phi_rad), s = std::sin(phi_rad);
  TiltedPlane t;
  for (std::size_t i = 0; i < frame.count(); ++i) {
    const double dx = frame.position_mm[3 * i] - px_mm, dy = frame.position_mm[3 * i + 1] - py_mm;
    // Distance from the vertical plane spanned by (cos φ, sin φ, 0) and z: its normal is (−sin φ, cos φ, 0).
    if (std::abs(-s * dx + c * dy) > half_width_mm) continue;
    t.particle.push_back(static_cast<long long>(i));
    t.s_mm.push_back(c * dx + s * dy);
    t.z_mm.push_back(frame.position_mm[3 * i + 2]);
    t.v_parallel_mm_s.push_back(c * frame.velocity_mm_s[3 * i] + s * frame.velocity_mm_s[3 * i + 1]);
  }
  return t;
}

}  // namespace grainflow::kinematics
