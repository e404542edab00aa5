// SPDX-License-Identifier: MIT
// Nonsmooth Gauss–Seidel on the assembled ContactProblem (paper eq. 2.2: Signorini + Coulomb per contact).
#include <algorithm>
#include <atomic>
#include <barrier>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/parallel.hpp"
#include "grainflow/nscd/solver.hpp"

namespace grainflow::nscd {

namespace {

bool is_isotropic(const std::array<double, 9>& W) {
  const double scale = std::abs(W[0]) + std::abs(W[4]) + std::abs(W[8]);
  const double off =
      std::abs(W[1]) + std::abs(W[2]) + std::abs(W[3]) + std::abs(W[5]) + std::abs(W[6]) + std::abs(W[7]);
  return off <= 1e-12 * scale && std::abs(W[4] - W[8]) <= 1e-12 * scale;
}

/// Closed form for W = diag(wn, wt, wt) in the local frame: U_n = wn r_n + q_n decouples, and the sticking
/// tangential impulse is −q_t / wt (isotropic_coulomb).
Vec3 solve_isotropic(double wn, double wt, const Vec3& q, double mu) {
  const CoulombImpulse r = isotropic_coulomb(-q.x / wn, {0, -q.y / wt, -q.z / wt}, mu);
  return {r.normal, r.tangential.y, r.tangential.z};
}

/// Projection onto the Coulomb cone K = {|r_t| ≤ μ r_n}.
Vec3 project_cone(const Vec3& r, double mu) {
  const double rt = std::sqrt(r.y * r.y + r.z * r.z);
  if (rt <= mu * r.x) return r;
  if (mu * rt <= -r.x) return {};
  const double rn = (r.x + mu * rt) / (1 + mu * mu);
  const double s = mu * rn / rt;
  return {rn, r.y * s, r.z * s};
}

struct Packed {
  Vec3 n;
  Vec3 impulse;  // global
  double lever_a, lever_b;
  double inv_wn, inv_wt;  // 1 / W_ii diagonal (isotropic blocks)
  double mu, bias;
  std::int32_t a;  // −1 for an obstacle
  std::int32_t b;
  std::uint32_t index;  // into the problem
  std::uint8_t isotropic;
  std::uint8_t moving_obstacle;  // the punch: subtract its velocity
};

/// Velocities and inverse inertias of one sphere in one cache line: a contact-iteration reads and writes two
/// of these and nothing else (besides its own contact record).
struct alignas(64) Body {
  Vec3 v, w;
  double inv_mass, inv_inertia;
};

/// Rolling resistance of one packed contact: the rolling angular impulse M (global, ⊥ n), the cone's radius
/// η R* and 1 / (1/I_a + 1/I_b).
struct Roll {
  Vec3 m;
  double radius, inv_wr;
};

/// The contacts in sweep order and their groups. Plain: one group, the problem's sweep order. Partitioned:
/// the contacts inside each spatial domain form one group per domain (groups share no sphere, so they may be
/// relaxed concurrently, each in its own fixed order, with the same result as one after the other), followed
/// by the interface group of contacts joining two domains, relaxed by one thread after a barrier.
struct SweepGroups {
  std::vector<std::uint32_t> order;      ///< problem index of each sweep position
  std::vector<std::size_t> group_start;  ///< group g is [group_start[g], group_start[g + 1])
  std::size_t domains = 0;               ///< internal groups; the interface group comes after them
  bool partitioned = false;
};

SweepGroups sweep_groups(const ContactProblem& problem, const SolverParams& params) {
  const std::size_t m = problem.contact_count(), nb = problem.body_count();
  SweepGroups sg;
  std::vector<std::uint32_t>& order = sg.order;
  std::vector<std::size_t>& group_start = sg.group_start;
  std::size_t& domains = sg.domains;
  order.resize(m);
  std::vector<std::uint32_t> base(m);
  if (problem.sweep_order.size() == m) {
    base = problem.sweep_order;
  } else {
    for (std::size_t i = 0; i < m; ++i) base[i] = static_cast<std::uint32_t>(i);
  }
  sg.partitioned = params.partitioned && m > 0 && problem.body_domain.size() == nb && nb > 0;
  if (sg.partitioned) {
    for (const auto dom : problem.body_domain) domains = std::max<std::size_t>(domains, dom + 1u);
    std::vector<std::uint32_t> group(m);
    std::vector<std::size_t> count(domains + 1, 0);
    for (const std::uint32_t i : base) {
      const std::size_t db = problem.body_domain[static_cast<std::size_t>(problem.body_b[i])];
      const bool internal = problem.kind[i] != ContactKind::sphere_sphere ||
                            problem.body_domain[static_cast<std::size_t>(problem.body_a[i])] == db;
      group[i] = static_cast<std::uint32_t>(internal ? db : domains);
      ++count[group[i]];
    }
    group_start.assign(domains + 2, 0);
    for (std::size_t g = 0; g <= domains; ++g) group_start[g + 1] = group_start[g] + count[g];
    std::vector<std::size_t> fill(group_start.begin(), group_start.end() - 1);
    for (const std::uint32_t i : base) order[fill[group[i]]++] = i;
  } else {
    order = std::move(base);
    group_start = {0, m};
  }

  return sg;
}

/// The contacts stored in sweep order, so that a sweep streams through them; impulses in the global frame.
std::vector<Packed> pack_contacts(const ContactProblem& problem, const std::vector<std::uint32_t>& order) {
  const std::size_t m = order.size();
  std::vector<Packed> contacts(m);
  for (std::size_t s = 0; s < m; ++s) {
    const std::size_t i = order[s];
    const auto& f = problem.frame[i];
    const auto& W = problem.delassus[i];
    const Vec3& r = problem.impulse[i];
    const bool iso = is_isotropic(W);
    contacts[s] = {f[0],
                   r.x * f[0] + r.y * f[1] + r.z * f[2],
                   problem.lever_a[i],
                   problem.lever_b[i],
                   iso ? 1.0 / W[0] : 0.0,
                   iso ? 1.0 / W[4] : 0.0,
                   problem.mu[i],
                   problem.bias[i],
                   problem.kind[i] == ContactKind::sphere_sphere ? problem.body_a[i] : -1,
                   problem.body_b[i],
                   static_cast<std::uint32_t>(i),
                   static_cast<std::uint8_t>(iso),
                   static_cast<std::uint8_t>(problem.kind[i] == ContactKind::sphere_punch)};
  }
  return contacts;
}

/// One NSGS sweep's state and its per-contact updates: the bodies' velocities, the packed contacts and their
/// rolling parts. relax and relax_rolling add |ΔP| and |P| of their contact to the sweep's sums.
struct Relaxation {
  const ContactProblem& problem;
  double omega;  ///< over-relaxation of the normal impulses
  std::vector<Body> bodies;
  std::vector<Packed> contacts;
  std::vector<Roll> rolls;  ///< one per contact, or empty when nothing resists rolling

  // u = u_free + M⁻¹ Hᵀ ΔP, applied in place for one contact.
  void apply(const Packed& c, const Vec3& dP) {
    Body& B = bodies[static_cast<std::size_t>(c.b)];
    const Vec3 ndp = cross(c.n, dP);
    B.v += B.inv_mass * dP;
    B.w -= (B.inv_inertia * c.lever_b) * ndp;
    if (c.a >= 0) {
      Body& A = bodies[static_cast<std::size_t>(c.a)];
      A.v -= A.inv_mass * dP;
      A.w -= (A.inv_inertia * c.lever_a) * ndp;
    }
  }

  // The angular velocities that go with a rolling impulse dM (on b, −dM on a).
  void apply_rolling(const Packed& c, const Vec3& dM) {
    Body& B = bodies[static_cast<std::size_t>(c.b)];
    B.w += B.inv_inertia * dM;
    if (c.a >= 0) {
      Body& A = bodies[static_cast<std::size_t>(c.a)];
      A.w -= A.inv_inertia * dM;
    }
  }

  // Rolling part of one contact, after its normal and tangential parts (a block Gauss–Seidel split of the
  // 5-D rolling-friction cone): the sticking M that stops the relative rolling Ω_t, projected onto the disc
  // |M| ≤ η R* r_n of the current r_n. Its change enters the residual as an impulse, ΔM / r_b.
  void relax_rolling(const Packed& c, Roll& roll, double& delta_sum, double& impulse_sum) {
    if (roll.radius <= 0) return;
    const Body& B = bodies[static_cast<std::size_t>(c.b)];
    Vec3 spin = B.w;  // relative angular velocity
    if (c.a >= 0) spin -= bodies[static_cast<std::size_t>(c.a)].w;
    const Vec3 omega_t = spin - dot(spin, c.n) * c.n;
    Vec3 mr = roll.m - roll.inv_wr * omega_t;
    mr -= dot(mr, c.n) * c.n;
    const double lim = roll.radius * std::max(0.0, dot(c.impulse, c.n));
    const double m2 = norm2(mr);
    if (m2 > lim * lim) mr *= m2 > 0 ? lim / std::sqrt(m2) : 0.0;
    const Vec3 dM = mr - roll.m;
    roll.m = mr;
    apply_rolling(c, dM);
    delta_sum += norm(dM) / c.lever_b;
    impulse_sum += norm(mr) / c.lever_b;
  }

  // One contact: exact local solve given every other contact's current impulse, then over-relaxation of the
  // normal part, r_n ← max(0, r_n,old + ω (r_n,GS − r_n,old)), with the tangential part projected on the
  // resulting cone (ω = 1: plain Gauss–Seidel).
  void relax(Packed& c, double& delta_sum, double& impulse_sum, double& approach_max) {
    const Body& B = bodies[static_cast<std::size_t>(c.b)];
    Vec3 U = B.v - c.lever_b * cross(B.w, c.n);
    if (c.a >= 0) {
      const Body& A = bodies[static_cast<std::size_t>(c.a)];
      U -= A.v + c.lever_a * cross(A.w, c.n);
    } else if (c.moving_obstacle) {
      U -= problem.obstacle_velocity[c.index];
    }
    // How fast the contact closes beyond what its gap allows, before this update (0 once converged).
    approach_max = std::max(approach_max, -(dot(U, c.n) + c.bias));
    Vec3 P;
    if (c.isotropic) {
      // In the global frame, with W = diag(w_n, w_t, w_t): r_n,GS = p_n − (u_n + bias)/w_n and the sticking
      // tangential impulse p_t − u_t/w_t, projected onto the disc |r_t| ≤ μ r_n (exact for W_t ∝ I).
      const double un = dot(U, c.n), pn = dot(c.impulse, c.n);
      const CoulombImpulse r = isotropic_coulomb(pn - omega * (un + c.bias) * c.inv_wn,
                                                 (c.impulse - pn * c.n) - (U - un * c.n) * c.inv_wt, c.mu);
      P = r.normal * c.n + r.tangential;
    } else {
      const auto& f = problem.frame[c.index];
      const auto& W = problem.delassus[c.index];
      const Vec3 r0{dot(c.impulse, f[0]), dot(c.impulse, f[1]), dot(c.impulse, f[2])};
      const Vec3 q{dot(U, f[0]) - (W[0] * r0.x + W[1] * r0.y + W[2] * r0.z) + c.bias,
                   dot(U, f[1]) - (W[3] * r0.x + W[4] * r0.y + W[5] * r0.z),
                   dot(U, f[2]) - (W[6] * r0.x + W[7] * r0.y + W[8] * r0.z)};
      Vec3 r = solve_local_coulomb(W, q, c.mu);
      if (omega != 1.0) {
        // Over-relaxed normal impulse, the tangential one projected back onto its disc.
        const CoulombImpulse relaxed = isotropic_coulomb(r0.x + omega * (r.x - r0.x), {0, r.y, r.z}, c.mu);
        r = {relaxed.normal, relaxed.tangential.y, relaxed.tangential.z};
      }
      P = r.x * f[0] + r.y * f[1] + r.z * f[2];
    }
    const Vec3 dP = P - c.impulse;
    c.impulse = P;
    apply(c, dP);
    delta_sum += norm(dP);
    impulse_sum += norm(P);
  }

  // Relaxes sweep positions [begin, end), backwards for the odd sweeps of symmetric Gauss–Seidel; returns
  // the group's Σ|ΔP|, Σ|P| and largest closing velocity beyond the gap's allowance.
  std::array<double, 3> relax_group(std::size_t begin, std::size_t end, bool backward) {
    double delta = 0, total = 0, approach = 0;
    const bool rolling = !rolls.empty();
    if (backward)
      for (std::size_t s = end; s-- > begin;) {
        relax(contacts[s], delta, total, approach);
        if (rolling) relax_rolling(contacts[s], rolls[s], delta, total);
      }
    else
      for (std::size_t s = begin; s < end; ++s) {
        relax(contacts[s], delta, total, approach);
        if (rolling) relax_rolling(contacts[s], rolls[s], delta, total);
      }
    return {delta, total, approach};
  }
};

/// What the sweeps reached.
struct SweepOutcome {
  int sweeps = 0;
  double residual = 0, approach = 0;
};

/// Sweeps until the relative impulse change is ≤ tolerance (and the approach ≤ approach_tolerance) or
/// max_iterations. Partitioned: the domains' groups on `threads` workers, then the interface group on one,
/// each phase closed by a barrier; the residual is summed in group order, so it does not depend on threads.
SweepOutcome run_sweeps(Relaxation& relax, const SweepGroups& sg, const SolverParams& params) {
  const std::size_t domains = sg.domains;
  const std::vector<std::size_t>& group_start = sg.group_start;
  const std::size_t groups = domains + 1;
  std::vector<double> group_delta(groups, 0), group_impulse(groups, 0), group_approach(groups, 0);

  // Clamped as run_workers clamps, so that the barrier waits for exactly the workers that run.
  const int threads = sg.partitioned ? std::clamp(params.threads, 1, kMaxParallelThreads) : 1;
  std::atomic<std::size_t> next{0};
  int sweep = 0;
  bool interface_phase = false;
  bool done = relax.contacts.empty();
  double residual = 0, approach_ = 0;

  // Runs once per barrier phase: after the domains' phase it opens the interface phase; after that it closes
  // the sweep (residual from the per-group sums, added in group order: independent of the thread count).
  auto on_phase_end = [&]() noexcept {
    next.store(0, std::memory_order_relaxed);
    if (!interface_phase) {
      interface_phase = true;
      return;
    }
    interface_phase = false;
    ++sweep;
    double delta = 0, total = 0, approach = 0;
    for (std::size_t g = 0; g < groups; ++g) {
      delta += group_delta[g];
      total += group_impulse[g];
      approach = std::max(approach, group_approach[g]);
    }
    approach_ = approach;
    residual = total > 0 ? delta / total : (delta > 0 ? 1.0 : 0.0);
    done = (residual <= params.tolerance && approach <= params.approach_tolerance) || sweep >= params.max_iterations;
  };

  auto relax_group = [&](std::size_t g, bool backward) {
    const auto sums = relax.relax_group(group_start[g], group_start[g + 1], backward);
    group_delta[g] = sums[0];
    group_impulse[g] = sums[1];
    group_approach[g] = sums[2];
  };
  if (!done && threads == 1) {
    // One thread: the same phases without barriers.
    while (!done) {
      const bool backward = params.symmetric && sweep % 2 == 1;
      for (std::size_t g = 0; g < domains; ++g) relax_group(g, backward);
      on_phase_end();
      relax_group(domains, backward);
      on_phase_end();
    }
  } else if (!done) {
    // The relaxations do arithmetic only and do not throw, so no worker leaves the barrier early.
    std::barrier sync(threads, on_phase_end);
    run_workers(threads, [&](int worker) {
      const bool first = worker == 0;
      while (!done) {
        // Symmetric Gauss–Seidel: odd sweeps run backwards.
        const bool backward = params.symmetric && sweep % 2 == 1;
        for (;;) {
          const std::size_t g = next.fetch_add(1, std::memory_order_relaxed);
          if (g >= domains) break;
          relax_group(g, backward);
        }
        sync.arrive_and_wait();
        if (first) relax_group(domains, backward);
        sync.arrive_and_wait();
      }
    });
  }
  return {sweep, residual, approach_};
}

}  // namespace

Vec3 solve_local_coulomb(const std::array<double, 9>& W, const Vec3& q, double mu) {
  if (is_isotropic(W)) return solve_isotropic(W[0], W[4], q, mu);
  // General W: De Saxcé's fixed point R = proj_K(R − ρ (U + μ|U_t| e_n)), U = W R + q, iterated to machine
  // precision; ρ below 1/λ_max(W) keeps it contracting.
  const double rho = 1.0 / (std::abs(W[0]) + std::abs(W[4]) + std::abs(W[8]));
  Vec3 r = solve_isotropic(W[0], 0.5 * (W[4] + W[8]), q, mu);
  for (int it = 0; it < 100000; ++it) {
    const Vec3 u{W[0] * r.x + W[1] * r.y + W[2] * r.z + q.x, W[3] * r.x + W[4] * r.y + W[5] * r.z + q.y,
                 W[6] * r.x + W[7] * r.y + W[8] * r.z + q.z};
    const Vec3 ud{u.x + mu * std::sqrt(u.y * u.y + u.z * u.z), u.y, u.z};
    const Vec3 next = project_cone(r - rho * ud, mu);
    const double change = norm(next - r);
    r = next;
    if (change <= 1e-15 * (norm(r) + 1e-300)) break;
  }
  return r;
}

SolverResult NsgsSolver::solve(ContactProblem& problem, const SolverParams& params) {
  GF_ASSERT(params.max_iterations >= 1);
  if (!(params.relaxation > 0 && params.relaxation < 2))
    throw InputError("NSGS: relaxation must be in (0, 2), got " + std::to_string(params.relaxation));
  const std::size_t m = problem.contact_count();
  const std::size_t nb = problem.body_count();
  const SweepGroups sg = sweep_groups(problem, params);
  Relaxation relax{problem, params.relaxation, std::vector<Body>(nb), pack_contacts(problem, sg.order), {}};
  for (std::size_t i = 0; i < nb; ++i)
    relax.bodies[i] = {problem.velocity[i], problem.angular_velocity[i], problem.inv_mass[i], problem.inv_inertia[i]};
  const bool rolling = problem.rolling.size() == m && problem.rolling_impulse.size() == m && m > 0;
  if (rolling) {
    relax.rolls.resize(m);
    for (std::size_t s = 0; s < m; ++s) {
      const std::size_t i = sg.order[s];
      const Packed& c = relax.contacts[s];
      double w = relax.bodies[static_cast<std::size_t>(c.b)].inv_inertia;
      if (c.a >= 0) w += relax.bodies[static_cast<std::size_t>(c.a)].inv_inertia;
      relax.rolls[s] = {problem.rolling_impulse[i], problem.rolling[i], w > 0 ? 1.0 / w : 0.0};
    }
  }
  // Warm start: the velocities that go with the initial impulses (rolling first, as they were stored).
  for (std::size_t s = 0; s < relax.rolls.size(); ++s) relax.apply_rolling(relax.contacts[s], relax.rolls[s].m);
  for (const auto& c : relax.contacts) relax.apply(c, c.impulse);

  const SweepOutcome out = run_sweeps(relax, sg, params);

  for (const auto& c : relax.contacts) {
    const auto& f = problem.frame[c.index];
    problem.impulse[c.index] = {dot(c.impulse, f[0]), dot(c.impulse, f[1]), dot(c.impulse, f[2])};
  }
  for (std::size_t s = 0; s < relax.rolls.size(); ++s)
    problem.rolling_impulse[relax.contacts[s].index] = relax.rolls[s].m;
  for (std::size_t i = 0; i < nb; ++i) {
    problem.velocity[i] = relax.bodies[i].v;
    problem.angular_velocity[i] = relax.bodies[i].w;
  }
  SolverResult result;
  result.iterations = out.sweeps;
  result.residual = out.residual;
  result.converged = out.residual <= params.tolerance && out.approach <= params.approach_tolerance;
  result.approach = out.approach;
  return result;
}

std::unique_ptr<ContactSolver> make_solver(SolverKind kind) {
  switch (kind) {
    case SolverKind::nsgs:
      return std::make_unique<NsgsSolver>();
  }
  throw std::invalid_argument("make_solver: unknown SolverKind " + std::to_string(static_cast<int>(kind)));
}

}  // namespace grainflow::nscd
