// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <optional>
#include <vector>

#include "grainflow/nscd/vec.hpp"

namespace grainflow::nscd {

/// Units: the World is unit-agnostic. Every length, time and mass is in whatever consistent system the caller
/// chose (the scenario picks either physical mm/s or the paper's rescaled units, lengths ×10³, time ×31.645);
/// densities, g and the time step must simply agree. Names therefore carry no unit suffix here.

/// A static half-space boundary (box wall, floor, glass). Material lies on the side `normal` points to.
struct Plane {
  Vec3 point;            ///< any point on the plane
  Vec3 normal{0, 1, 0};  ///< unit normal pointing INTO the material (away from the wall)
  int material = 0;      ///< index into World's friction table
};

/// The punch: an axis-aligned cuboid of rough planar faces moving at a prescribed velocity. It is kinematic
/// (infinite mass): contacts push spheres, never the punch; its velocity is re-imposed after every step.
struct Punch {
  Vec3 centre;        ///< centre of the cuboid at the World's current time
  Vec3 half_extents;  ///< half sizes along x, y, z (> 0)
  Vec3 velocity;      ///< prescribed translational velocity
  int material = 0;   ///< index into World's friction table
};

/// The simulated system: rigid spheres (structure of arrays, index = sphere id), static planes, an optional
/// punch, gravity and the Coulomb friction coefficients per pair of materials.
///
/// Sphere arrays all have `size()` elements; keep them consistent by adding spheres only through
/// `add_sphere`. Arrays may be edited in place (positions, velocities) between steps.
/// The World has no global state, so a spatial sub-domain is simply another World.
struct World {
  // --- spheres (SoA) ---
  std::vector<Vec3> position;          ///< centre
  std::vector<Vec3> velocity;          ///< linear velocity of the centre
  std::vector<Vec3> angular_velocity;  ///< world frame, rad per time unit
  std::vector<Quat> orientation;       ///< body → world
  std::vector<double> radius;          ///< > 0
  std::vector<double> mass;            ///< > 0
  std::vector<double> inertia;         ///< scalar moment of inertia about the centre (solid sphere: 2/5 m r²)
  std::vector<int> material;           ///< index into the friction table

  // --- boundaries ---
  std::vector<Plane> planes;
  std::optional<Punch> punch;

  /// > 0: the World is periodic along z with this period (sphere centres kept in [0, period_z); contacts across
  /// the seam through the nearest image; no planes should bound z then). 0 = not periodic.
  double period_z = 0;

  Vec3 gravity{0, -10, 0};  ///< acceleration of gravity
  double time = 0;          ///< current time (advanced by Stepper::step)

  /// Number of spheres.
  std::size_t size() const { return position.size(); }

  /// Add a solid sphere of `density` (mass per volume) and radius `r` at `centre`, at rest and unrotated;
  /// mass = 4/3 π r³ ρ, inertia = 2/5 m r². Returns its index. Throws InputError for r ≤ 0 or density ≤ 0,
  /// or a material that has no friction entry.
  std::size_t add_sphere(const Vec3& centre, double r, double density, int material_id = 0);
  /// Add a static plane through `point` with (normalised here) `normal` pointing into the material.
  std::size_t add_plane(const Vec3& point, const Vec3& normal, int material_id = 0);

  /// Number of materials the friction table holds (≥ 1).
  int material_count() const { return material_count_; }
  /// Declare `count` materials; new pairs take friction `mu_default`. Existing entries are kept.
  void set_material_count(int count, double mu_default = 0.4);
  /// Set μ (≥ 0) for the pair (a, b) (symmetric). Throws InputError for μ < 0 or unknown materials.
  void set_friction(int a, int b, double mu);
  /// μ for the pair (a, b).
  double friction(int a, int b) const { return friction_[static_cast<std::size_t>(a * material_count_ + b)]; }
  /// Set the rolling-resistance coefficient η (≥ 0, dimensionless) of the pair (a, b): the contact resists the
  /// relative rolling of its bodies with a torque |M| ≤ η R* r_n (R* the contact's reduced radius, r_a r_b /
  /// (r_a + r_b) for two spheres, r for a sphere on a wall or the punch). 0 (the default) = free rolling.
  void set_rolling(int a, int b, double eta);
  /// Whether any pair resists rolling.
  bool has_rolling() const { return !rolling_.empty(); }
  /// η for the pair (a, b).
  double rolling(int a, int b) const {
    return rolling_.empty() ? 0.0 : rolling_[static_cast<std::size_t>(a * material_count_ + b)];
  }

  /// Total kinetic energy ½ Σ (m v² + I ω²).
  double kinetic_energy() const;
  /// Total gravitational potential −Σ m g·x (relative to the origin).
  double potential_energy() const;

 private:
  int material_count_ = 1;
  std::vector<double> rolling_;        // empty: no rolling resistance anywhere
  std::vector<double> friction_{0.4};  ///< material_count_² entries, row-major, symmetric
};

}  // namespace grainflow::nscd
