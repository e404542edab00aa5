// SPDX-License-Identifier: MIT
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grainflow/nscd/vec.hpp"

namespace grainflow::nscd {

/// What a contact joins. Body b is always a sphere; body a is a sphere, a plane or the punch.
enum class ContactKind : std::uint8_t { sphere_sphere = 0, sphere_plane = 1, sphere_punch = 2 };

/// The frictional contact problem of one time step, assembled apart from any solver (as Project Chrono's
/// ChSystemDescriptor): the "variables" are the sphere velocities, the "constraints" the contacts.
///
/// Per contact i, with local frame (n, t1, t2), n pointing from body a to body b, the local relative velocity
/// of b with respect to a at the contact point is
///     U_i = H_i u − w_i,   H_i u = [n t1 t2]ᵀ ((v_b + ω_b × (−l_b n)) − (v_a + ω_a × (l_a n))),
/// with w_i the (prescribed) velocity of an obstacle a at the contact (zero for planes, the punch velocity
/// for the punch). An impulse R_i = (r_n, r_t1, r_t2) acts on b and −R_i on a:
///     u = u_free + M⁻¹ Σ_i H_iᵀ R_i.
/// The solution satisfies at every contact (paper eq. 2.2, Signorini + Coulomb at velocity level)
///     Ũ_n = U_n + bias_i ≥ 0,  r_n ≥ 0,  Ũ_n r_n = 0,  |r_t| ≤ μ r_n,
///     |r_t| < μ r_n ⇒ U_t = 0,   |r_t| = μ r_n ⇒ U_t = −λ r_t (λ ≥ 0),
/// where bias_i = gap_closure · max(g_i, 0)/h lets an open gap g_i close through the velocity condition,
/// and an existing overlap (g_i < 0) is never pushed apart (bias 0).
/// W_ii = H_i M⁻¹ H_iᵀ is the 3×3 Delassus diagonal block in the local frame.
///
/// Units: impulses are mass × velocity (force × h); everything else in the World's units.
struct ContactProblem {
  // ---- variables: one per sphere ----
  std::vector<Vec3> velocity;          ///< on entry the free velocity u(t) + h M⁻¹ f; the solver updates it
  std::vector<Vec3> angular_velocity;  ///< likewise, world frame
  std::vector<double> inv_mass;        ///< 1/m
  std::vector<double> inv_inertia;     ///< 1/I (spheres: scalar)
  /// Spatial domain of each sphere (0..D−1) for a partitioned solve; empty: one domain.
  std::vector<std::uint16_t> body_domain;

  // ---- constraints: one per contact, sorted by (kind, body_a, body_b) ----
  std::vector<ContactKind> kind;
  std::vector<std::int32_t> body_a;             ///< sphere index (sphere_sphere) or plane index; 0 for the punch
  std::vector<std::int32_t> body_b;             ///< sphere index
  std::vector<std::array<Vec3, 3>> frame;       ///< (n, t1, t2), orthonormal, n from a to b
  std::vector<double> lever_a;                  ///< contact point = centre_a + lever_a n (0 for obstacles)
  std::vector<double> lever_b;                  ///< contact point = centre_b − lever_b n
  std::vector<Vec3> obstacle_velocity;          ///< w_i, global frame (zero for sphere pairs and planes)
  std::vector<std::array<double, 9>> delassus;  ///< W_ii, row-major, local frame
  std::vector<double> mu;                       ///< Coulomb coefficient
  std::vector<double> gap;                      ///< signed gap at the mid-point (negative = overlap)
  std::vector<double> bias;                     ///< velocity added to U_n, see above
  std::vector<Vec3> impulse;  ///< local (r_n, r_t1, r_t2); on entry the warm start, on exit the solution
  /// Rolling resistance (optional; empty = none): per contact the radius of the rolling cone, η R* (length),
  /// and the rolling angular impulse M (global frame, ⊥ n; acts on b, −M on a; on entry the warm start). With
  /// Ω_t the part ⊥ n of ω_b − ω_a: |M| ≤ η R* r_n, |M| < η R* r_n ⇒ Ω_t = 0, else Ω_t = −λ M (as Siconos'
  /// rolling friction cone; torsion about n stays free).
  std::vector<double> rolling;
  std::vector<Vec3> rolling_impulse;

  /// Order in which a sequential solver visits the contacts (a permutation of 0..n−1; empty: problem order).
  /// A partitioned solve keeps this order within each group.
  std::vector<std::uint32_t> sweep_order;

  std::size_t contact_count() const { return kind.size(); }
  std::size_t body_count() const { return velocity.size(); }
  /// Drop all contacts (bodies kept).
  void clear_contacts();
  /// Resize every per-contact array to `n` (values of new entries unspecified).
  void resize_contacts(std::size_t n);
};

/// Local relative velocity U_i = H_i u − w_i of contact `i` for the problem's current velocities.
Vec3 local_velocity(const ContactProblem& problem, std::size_t i);

/// The impulse of contact `i` in the global frame (acting on body b).
Vec3 global_impulse(const ContactProblem& problem, std::size_t i);

/// Total impulse the spheres exert ON the obstacle `index` of `kind` (sphere_plane: plane index, sphere_punch:
/// 0), global frame. Divide by h for the mean force over the step.
Vec3 obstacle_impulse(const ContactProblem& problem, ContactKind kind, std::int32_t index);

}  // namespace grainflow::nscd
