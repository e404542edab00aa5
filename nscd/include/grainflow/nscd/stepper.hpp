// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "grainflow/core/progress.hpp"
#include "grainflow/nscd/contact_problem.hpp"
#include "grainflow/nscd/solver.hpp"
#include "grainflow/nscd/world.hpp"

namespace grainflow::nscd {

/// Order in which the solver sweeps the contacts.
enum class SweepOrder : std::uint8_t {
  key,     ///< by body pair (kind, a, b): spheres first, then planes, then the punch
  height,  ///< by the height of the contact point (along −gravity), top down, in layers of one radius;
           ///< within a layer by body pair. Follows the force path of a bed under gravity.
};

/// Parameters of one Moreau–Jean step. Units are the World's.
struct StepParams {
  double dt = 1e-3;           ///< time step h (> 0)
  double tolerance = 1e-4;    ///< solver: relative impulse change at which it stops
  int max_iterations = 1000;  ///< solver: sweep cap
  /// A pair becomes a contact when its mid-point gap is below this margin. < 0: automatic, the distance two
  /// spheres can close in one step (2.2 h max|u_free|), at least 1 % of the smallest radius.
  double contact_margin = -1;
  /// With the automatic margin, judge each contact by the faster of its own spheres, 2.2 h max(|u_a|, |u_b|)
  /// (at least 1 % of the smallest radius), not by the fastest sphere of the bed: in a resting bed one
  /// rattler then does not turn every near neighbour pair into a contact.
  bool local_margin = true;
  /// Open gaps close through U_n + gap_closure · g⁺/h ≥ 0; overlaps are never pushed apart.
  /// 1 (default): the gap seen at this mid-point closes exactly at the next mid-point, where the next
  /// detection looks, so a landing contact ends with zero overlap. 2 (the brief's u_n + 2g⁺/h): it closes
  /// at the end of this step, but the next half step carries the sphere on by h/2·u_n and that overlap
  /// then stays (measured on a settling bed at h = 1e-3: 2.1e-3 d with 2, 5.7e-6 d with 1).
  double gap_closure = 1.0;
  /// Fraction of an existing overlap removed per step (U_n ≥ overlap_recovery·|g|/h for g < 0). 0: overlaps
  /// are never pushed apart, so the small sinking an unconverged solve allows accumulates over long runs;
  /// a small fraction holds overlaps at a bound set by the tolerance without a stiff correction.
  double overlap_recovery = 0.0;
  bool warm_start = true;                ///< start the solver from the previous step's impulses of persistent contacts
  SolverKind solver = SolverKind::nsgs;  ///< see make_solver()
  /// Solve with several threads: the spheres are cut into `solver_domains` slabs of equal count along the
  /// bed's longest axis; contacts inside a slab are swept concurrently, those between slabs by one thread.
  /// Results are identical for any thread count (but differ from the unpartitioned sweep order).
  bool parallel_solver = false;
  int solver_domains = 4;
  bool symmetric_sweeps = false;             ///< alternate forward and backward solver sweeps (SolverParams::symmetric)
  SweepOrder sweep_order = SweepOrder::key;  ///< see SweepOrder
  double relaxation = 1.0;                   ///< over-relaxation of the normal impulses (SolverParams::relaxation)
  /// Largest sinking per step the solver may leave at a contact, as a length (0: off): the solve also runs
  /// until no contact closes faster than sink_tolerance / h beyond its gap (SolverParams::approach_tolerance).
  double sink_tolerance = 0;
};

/// What one step did.
struct StepStats {
  int iterations = 0;   ///< solver sweeps
  double residual = 0;  ///< solver's final relative impulse change
  bool converged = false;
  std::size_t contacts = 0;                                       ///< contacts in the problem (gap below the margin)
  std::size_t active_contacts = 0;                                ///< contacts with r_n > 0
  double max_overlap = 0;                                         ///< largest overlap (−gap) at the mid-point, ≥ 0
  double normal_impulse_sum = 0;                                  ///< Σ r_n
  double detect_s = 0, assemble_s = 0, solve_s = 0, total_s = 0;  ///< wall-clock seconds
};

/// Warm-start memory: the global impulse of every contact of the last step, keyed by body pair
/// (kind << 62 | a << 31 | b), sorted by key. Plain data, so a restart file can store it.
struct ContactCache {
  std::vector<std::uint64_t> key;
  std::vector<Vec3> impulse;
  std::vector<Vec3> rolling;  ///< rolling angular impulses (global), as `key`; empty when nothing resists rolling
};

/// Advances a World by Moreau–Jean mid-point steps (paper eqs. 2.1–2.3):
///   q(t+h/2) = q(t) + h/2 u(t); contacts detected at t+h/2 (uniform cell grid, O(N));
///   Signorini + Coulomb solved at velocity level for the impulses Λ;
///   u(t+h) = u(t) + M⁻¹(h f + Hᵀ Λ);  q(t+h) = q(t+h/2) + h/2 u(t+h)  (orientations likewise, exactly).
/// Holds the persistent contact cache and reusable buffers; one Stepper per World (or per sub-domain).
class Stepper {
 public:
  Stepper();
  ~Stepper();
  Stepper(Stepper&&) noexcept;
  Stepper& operator=(Stepper&&) noexcept;

  /// One step of `params.dt`. Threads from `run.threads` serve detection and assembly (and the solver if
  /// `params.parallel_solver`). Throws InputError for dt ≤ 0 or a NaN state (naming the sphere).
  StepStats step(World& world, const StepParams& params, const RunOptions& run = {});

  /// The contact problem of the last step, with its solution (for wall and punch forces).
  const ContactProblem& problem() const;
  const ContactCache& cache() const;
  void set_cache(ContactCache cache);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grainflow::nscd
