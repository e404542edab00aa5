// SPDX-License-Identifier: MIT
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "grainflow/nscd/contact_problem.hpp"

namespace grainflow::nscd {

/// Parameters every contact solver takes.
struct SolverParams {
  double tolerance = 1e-4;    ///< stop when Σ|ΔR_i| ≤ tolerance · Σ|R_i| over one sweep (relative impulse change)
  int max_iterations = 1000;  ///< sweep cap; a run hitting it is reported (SolverResult::converged = false)
  int threads = 1;            ///< worker threads (used when `partitioned`)
  /// Relax the contacts inside each spatial domain (ContactProblem::body_domain) concurrently, then the
  /// contacts between domains on one thread. The result depends on the domains, never on `threads`.
  bool partitioned = false;
  /// Alternate forward and backward sweeps (symmetric Gauss–Seidel).
  bool symmetric = false;
  /// Over-relaxation ω of the normal impulses, in (0, 2): r_n ← max(0, r_n,old + ω (r_n,GS − r_n,old)), the
  /// tangential part then projected on the cone μ r_n. 1 is plain Gauss–Seidel.
  double relaxation = 1.0;
  /// Also require, in the last sweep, that no contact closes faster than its gap allows by more than this
  /// velocity: max_i −(U_n + bias) before its update. The relative impulse change is a global measure and can
  /// stop while a few loaded contacts still sink; this bounds their sinking to approach_tolerance · h per
  /// step. Infinity (default): impulse change only.
  double approach_tolerance = std::numeric_limits<double>::infinity();
};

/// What a solve did.
struct SolverResult {
  int iterations = 0;      ///< sweeps done
  double residual = 0;     ///< relative impulse change of the last sweep
  bool converged = false;  ///< residual ≤ tolerance (and approach ≤ approach_tolerance) within max_iterations
  double approach = 0;     ///< largest closing velocity beyond the gap's allowance in the last sweep
};

/// One interface for every contact solver: it reads the assembled problem (warm-start impulses included) and
/// leaves the impulses and the updated velocities in it.
class ContactSolver {
 public:
  virtual ~ContactSolver() = default;
  virtual SolverResult solve(ContactProblem& problem, const SolverParams& params) = 0;
  virtual std::string name() const = 0;
};

/// Nonsmooth Gauss–Seidel (the solver of LMGC90 and Solfec): contact by contact, the exact solution of the
/// local Coulomb problem on W_ii (closed form when W_ii is diag(w_n, w_t, w_t), as for spheres; otherwise
/// a converged De Saxcé fixed-point projection), with the sphere velocities updated in place after each
/// contact — no global Delassus matrix is formed.
class NsgsSolver final : public ContactSolver {
 public:
  SolverResult solve(ContactProblem& problem, const SolverParams& params) override;
  std::string name() const override { return "nsgs"; }
};

/// The contact solvers a step can use (StepParams::solver).
enum class SolverKind : std::uint8_t {
  nsgs,  ///< NsgsSolver
};

/// A solver of kind `kind`.
std::unique_ptr<ContactSolver> make_solver(SolverKind kind);

/// A contact impulse split into its normal magnitude and tangential vector.
struct CoulombImpulse {
  double normal = 0;  ///< r_n ≥ 0
  Vec3 tangential;    ///< r_t, in the frame the sticking impulse was given in, |r_t| ≤ μ r_n
};

/// The isotropic Coulomb closed form, for W_ii = diag(w_n, w_t, w_t) (spheres, planes, the punch): the
/// normal part decouples, r_n = max(0, rn_trial) with rn_trial the unclamped Signorini impulse, and the
/// tangential impulse is the sticking one, rt_stick, scaled onto the disc |r_t| ≤ μ r_n. This is exact because
/// W_t is a multiple of the identity, so the sliding impulse points along the sticking one. rt_stick may be the
/// local (0, r_t1, r_t2) or a global vector ⊥ n; impulses in N·s (or any one unit), μ dimensionless.
/// Within the disc rt_stick is returned unchanged, bit for bit.
inline CoulombImpulse isotropic_coulomb(double rn_trial, Vec3 rt_stick, double mu) {
  const double rn = std::max(0.0, rn_trial);
  const double lim = mu * rn, rt2 = norm2(rt_stick);
  if (rt2 > lim * lim) rt_stick *= lim / std::sqrt(rt2);
  return {rn, rt_stick};
}

/// The exact solution of one contact's Coulomb problem: find R with U = W R + q satisfying the conditions of
/// ContactProblem (q already holds the bias in its normal component). W row-major, local frame.
Vec3 solve_local_coulomb(const std::array<double, 9>& W, const Vec3& q, double mu);

}  // namespace grainflow::nscd
