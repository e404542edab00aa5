// SPDX-License-Identifier: MIT
// Moreau–Jean mid-point time stepping (paper eqs. 2.1–2.3).
#include "grainflow/nscd/stepper.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

#include "broadphase.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/parallel.hpp"

namespace grainflow::nscd {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// An orthonormal frame (n, t1, t2) from the unit normal n; t1 lies in the plane of n and the coordinate axis
/// least aligned with it, so the frame is a continuous function of n away from axis switches.
std::array<Vec3, 3> make_frame(const Vec3& n) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  const Vec3 e = (ax <= ay && ax <= az) ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  Vec3 t1 = cross(n, e);
  t1 *= 1.0 / norm(t1);
  return {n, t1, cross(n, t1)};
}

void check_state(const World& world) {
  for (std::size_t i = 0; i < world.size(); ++i) {
    const Vec3& p = world.position[i];
    const Vec3& v = world.velocity[i];
    const Vec3& w = world.angular_velocity[i];
    if (!std::isfinite(p.x + p.y + p.z + v.x + v.y + v.z + w.x + w.y + w.z))
      throw InputError("NSCD step: sphere " + std::to_string(i) +
                       " has a non-finite position or velocity (the time step blew up; lower dt)");
  }
}

/// Slabs of equal sphere count along the longest axis of the spheres' bounding box (by rank, so the split
/// does not depend on thread counts).
void assign_domains(const World& world, int count, std::vector<std::uint16_t>& domain) {
  const std::size_t n = world.size();
  Vec3 lo = world.position[0], hi = lo;
  for (const Vec3& p : world.position) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const Vec3 ext = hi - lo;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  auto coord = [&](std::uint32_t i) {
    const Vec3& p = world.position[i];
    return axis == 0 ? p.x : (axis == 1 ? p.y : p.z);
  };
  std::vector<std::uint32_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
  std::sort(idx.begin(), idx.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double ca = coord(a), cb = coord(b);
    return ca < cb || (ca == cb && a < b);
  });
  const auto d = static_cast<std::size_t>(std::max(1, count));
  domain.resize(n);
  for (std::size_t r = 0; r < n; ++r) domain[idx[r]] = static_cast<std::uint16_t>(r * d / n);
}

/// The contacts top down: counting sort of the contact points' heights (along −gravity) into layers one
/// radius thick, stable, so that within a layer the key order (and its memory locality) is kept.
void height_order(const World& world, const std::vector<detail::Candidate>& contacts, std::vector<std::uint32_t>& order,
                  std::vector<std::uint32_t>& layer) {
  const std::size_t m = contacts.size();
  order.resize(m);
  if (m == 0) return;
  const double g = norm(world.gravity);
  const Vec3 up = g > 0 ? world.gravity * (-1.0 / g) : Vec3{0, 1, 0};
  double r_max = 0;
  for (const double r : world.radius) r_max = std::max(r_max, r);
  std::vector<double> height(m);
  double lo = 0, hi = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const detail::Candidate& c = contacts[i];
    const Vec3 point = world.position[static_cast<std::size_t>(c.b)] - c.lever_b * c.normal;
    height[i] = dot(point, up);
    lo = i == 0 ? height[i] : std::min(lo, height[i]);
    hi = i == 0 ? height[i] : std::max(hi, height[i]);
  }
  const double cell = r_max > 0 ? r_max : 1.0;
  const auto layers = static_cast<std::size_t>(std::min((hi - lo) / cell, 1e7)) + 1;
  std::vector<std::size_t> start(layers + 1, 0);
  layer.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    // Layer 0 is the top one.
    const auto l = std::min(layers - 1, static_cast<std::size_t>((hi - height[i]) / cell));
    layer[i] = static_cast<std::uint32_t>(l);
    ++start[l + 1];
  }
  for (std::size_t l = 0; l < layers; ++l) start[l + 1] += start[l];
  for (std::size_t i = 0; i < m; ++i) order[start[layer[i]]++] = static_cast<std::uint32_t>(i);
}

/// InputError naming the first StepParams field out of range.
void check_step_params(const StepParams& params) {
  if (!(params.dt > 0)) throw InputError("NSCD step: dt must be > 0, got " + std::to_string(params.dt));
  if (!(params.tolerance > 0)) throw InputError("NSCD step: tolerance must be > 0");
  if (params.max_iterations < 1) throw InputError("NSCD step: max_iterations must be >= 1");
  if (!(params.sink_tolerance >= 0)) throw InputError("NSCD step: sink_tolerance must be >= 0");
  if (!(params.gap_closure >= 0)) throw InputError("NSCD step: gap_closure must be >= 0");
  if (!(params.overlap_recovery >= 0 && params.overlap_recovery <= 1))
    throw InputError("NSCD step: overlap_recovery must be in [0, 1]");
  if (params.solver_domains < 1 || params.solver_domains > 1024)
    throw InputError("NSCD step: solver_domains must be in 1..1024, got " + std::to_string(params.solver_domains));
}

/// The fastest free speed and the smallest radius of the bed after the first half step.
struct HalfStep {
  double v_max = 0;  ///< max_i |u_free,i| (length / s)
  double r_min = 1;  ///< min_i r_i (length)
};

/// Eq. 2.1: q(t + h/2) = q(t) + h/2 u(t) for positions, orientations and the punch; the free velocities
/// u(t) + h M⁻¹ f and the inverse masses and inertias go into P. h in s.
HalfStep first_half_step(World& world, double h, int threads, ContactProblem& P) {
  const std::size_t n = world.size();
  const double half = 0.5 * h, period_z = world.period_z;
  P.velocity.resize(n);
  P.angular_velocity.resize(n);
  P.inv_mass.resize(n);
  P.inv_inertia.resize(n);
  double v_max = 0, r_min = n ? world.radius[0] : 1.0;
  parallel_ranges(n, parts_for(n, threads), [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t i = begin; i < end; ++i) {
      world.position[i] += half * world.velocity[i];
      if (period_z > 0) world.position[i].z -= period_z * std::floor(world.position[i].z / period_z);
      world.orientation[i] =
          normalized(quat_from_rotation_vector(half * world.angular_velocity[i]) * world.orientation[i]);
      // Free velocity: u(t) + h M⁻¹ f (gravity only; spheres feel no gyroscopic torque).
      P.velocity[i] = world.velocity[i] + h * world.gravity;
      P.angular_velocity[i] = world.angular_velocity[i];
      P.inv_mass[i] = 1.0 / world.mass[i];
      P.inv_inertia[i] = 1.0 / world.inertia[i];
    }
  });
  for (std::size_t i = 0; i < n; ++i) {
    v_max = std::max(v_max, norm2(P.velocity[i]));
    r_min = std::min(r_min, world.radius[i]);
  }
  v_max = std::sqrt(v_max);
  if (world.punch) world.punch->centre += half * world.punch->velocity;
  return {v_max, r_min};
}

/// Reusable buffers of detection.
struct Detected {
  std::vector<detail::Candidate> pairs, planes, punch;
};

/// Detection at the mid-point: every contact with gap < margin (length), sorted by key (sphere pairs, then
/// planes, then the punch), into `all`; with params.local_margin each contact keeps its own 2.2 h |u| margin
/// (P holds the free velocities).
void detect_contacts(const World& world, const StepParams& params, const ContactProblem& P, const HalfStep& hs,
                     double margin, int threads, detail::CellGrid& grid, Detected& found,
                     std::vector<detail::Candidate>& all) {
  const double h = params.dt, r_min = hs.r_min;
  const double punch_speed = world.punch ? norm(world.punch->velocity) : 0.0;
  grid.find_pairs(world.position, world.radius, margin, threads, found.pairs, world.period_z);
  detail::find_plane_contacts(world, margin, found.planes);
  detail::find_punch_contacts(world, margin, found.punch);
  all.clear();
  all.insert(all.end(), found.pairs.begin(), found.pairs.end());
  all.insert(all.end(), found.planes.begin(), found.planes.end());
  all.insert(all.end(), found.punch.begin(), found.punch.end());
  if (params.local_margin && params.contact_margin < 0) {
    // The automatic margin per contact: the same 2.2 h |u| but with the faster of the contact's own spheres
    // (free velocities) instead of the fastest sphere of the whole bed, so that one rattler does not admit
    // every near neighbour of a resting bed. A falling bed moves as a whole and keeps the global margin.
    const double floor_margin = 0.01 * r_min;
    std::size_t kept = 0;
    for (const detail::Candidate& c : all) {
      double speed = norm(P.velocity[static_cast<std::size_t>(c.b)]);
      if (c.kind == ContactKind::sphere_sphere)
        speed = std::max(speed, norm(P.velocity[static_cast<std::size_t>(c.a)]));
      else if (c.kind == ContactKind::sphere_punch)
        speed += 0.5 * punch_speed;
      if (c.gap < std::max(floor_margin, 2.2 * h * speed)) all[kept++] = c;
    }
    all.resize(kept);
  }
}

/// Row i of the contact problem from candidate c: kind, bodies, frame, levers, gap bias (h in s), W_ii, μ and
/// the rolling resistance; impulses start at zero.
void fill_contact_row(const World& world, const StepParams& params, const detail::Candidate& c, std::size_t i,
                      bool rolling, ContactProblem& P) {
  const double h = params.dt;
  const Vec3 punch_velocity = world.punch ? world.punch->velocity : Vec3{};
  const auto b = static_cast<std::size_t>(c.b);
  P.kind[i] = c.kind;
  P.body_a[i] = c.a;
  P.body_b[i] = c.b;
  P.frame[i] = make_frame(c.normal);
  P.lever_a[i] = c.lever_a;
  P.lever_b[i] = c.lever_b;
  P.gap[i] = c.gap;
  // Open gaps close through the velocity condition; existing overlaps are not pushed apart.
  // An overlap left by an unconverged solve is recovered gently (a fraction per step, not a stiff push),
  // so that it cannot creep from step to step.
  P.bias[i] = (c.gap > 0 ? params.gap_closure : params.overlap_recovery) * c.gap / h;
  // W_ii for spheres with the lever along n: normal 1/m_a + 1/m_b, tangential adds r²/I per sphere.
  double wn = P.inv_mass[b], wt = P.inv_mass[b] + c.lever_b * c.lever_b * P.inv_inertia[b];
  int mat_a;
  if (c.kind == ContactKind::sphere_sphere) {
    const auto a = static_cast<std::size_t>(c.a);
    wn += P.inv_mass[a];
    wt += P.inv_mass[a] + c.lever_a * c.lever_a * P.inv_inertia[a];
    mat_a = world.material[a];
    P.obstacle_velocity[i] = {};
  } else if (c.kind == ContactKind::sphere_plane) {
    mat_a = world.planes[static_cast<std::size_t>(c.a)].material;
    P.obstacle_velocity[i] = {};
  } else {
    mat_a = world.punch->material;
    P.obstacle_velocity[i] = punch_velocity;
  }
  P.delassus[i] = {wn, 0, 0, 0, wt, 0, 0, 0, wt};
  P.mu[i] = world.friction(mat_a, world.material[b]);
  P.impulse[i] = {};
  if (rolling) {
    // Reduced radius R*: r_a r_b / (r_a + r_b) for two spheres, the sphere's own radius on an obstacle.
    const double r_star =
        c.kind == ContactKind::sphere_sphere ? c.lever_a * c.lever_b / (c.lever_a + c.lever_b) : c.lever_b;
    P.rolling[i] = world.rolling(mat_a, world.material[b]) * r_star;
    P.rolling_impulse[i] = {};
  }
}

/// Warm start of row i (key `key`) from the last step's impulses; `cursor` moves forward through the cache,
/// which is sorted by key like the contacts.
void warm_start_row(const ContactCache& cache, std::uint64_t key, std::size_t i, bool rolling_cache,
                    std::size_t& cursor, ContactProblem& P) {
  while (cursor < cache.key.size() && cache.key[cursor] < key) ++cursor;
  if (cursor < cache.key.size() && cache.key[cursor] == key) {
    const Vec3& g = cache.impulse[cursor];
    const auto& f = P.frame[i];
    P.impulse[i] = {dot(g, f[0]), dot(g, f[1]), dot(g, f[2])};
    if (rolling_cache) {
      // The rolling impulse stays ⊥ the new normal.
      const Vec3& mr = cache.rolling[cursor];
      P.rolling_impulse[i] = mr - dot(mr, f[0]) * f[0];
    }
  }
}

/// Assembly of the contact problem (paper eq. 2.2) from the detected contacts: one row per contact (frames,
/// Delassus blocks, μ, gap bias, warm start from `cache`), then the sweep order and the solver domains.
void assemble_contact_problem(const World& world, const StepParams& params,
                              const std::vector<detail::Candidate>& contacts, const ContactCache& cache, int threads,
                              ContactProblem& P, std::vector<std::uint32_t>& layer) {
  const std::size_t m = contacts.size();
  P.resize_contacts(m);
  const bool rolling = world.has_rolling();
  if (rolling) {
    P.rolling.resize(m);
    P.rolling_impulse.resize(m);
  }
  const bool rolling_cache = rolling && cache.rolling.size() == cache.key.size();
  parallel_ranges(m, parts_for(m, threads), [&](std::size_t begin, std::size_t end, int) {
    // Warm start: the cache is sorted by key like the contacts, so a moving cursor finds each match.
    std::size_t cursor =
        begin < m ? static_cast<std::size_t>(std::lower_bound(cache.key.begin(), cache.key.end(), contacts[begin].key) -
                                             cache.key.begin())
                  : 0;
    for (std::size_t i = begin; i < end; ++i) {
      fill_contact_row(world, params, contacts[i], i, rolling, P);
      if (params.warm_start) warm_start_row(cache, contacts[i].key, i, rolling_cache, cursor, P);
    }
  });
  P.sweep_order.clear();
  if (params.sweep_order == SweepOrder::height) height_order(world, contacts, P.sweep_order, layer);
  P.body_domain.clear();
  if (params.parallel_solver && world.size() > 0) assign_domains(world, params.solver_domains, P.body_domain);
}

/// The solver's parameters for one step of StepParams (h in s: the sink tolerance, a length per step,
/// becomes a closing velocity).
SolverParams solver_params(const StepParams& params, int threads) {
  SolverParams sp;
  sp.tolerance = params.tolerance;
  sp.max_iterations = params.max_iterations;
  sp.threads = threads;
  sp.partitioned = params.parallel_solver;
  sp.symmetric = params.symmetric_sweeps;
  sp.relaxation = params.relaxation;
  if (params.sink_tolerance > 0) sp.approach_tolerance = params.sink_tolerance / params.dt;
  return sp;
}

/// Eq. 2.3: u(t+h) from the solved problem; second half step q(t+h) = q(t+h/2) + h/2 u(t+h); time += h (s).
void second_half_step(const ContactProblem& P, double h, World& world) {
  const std::size_t n = world.size();
  const double half = 0.5 * h, period_z = world.period_z;
  for (std::size_t i = 0; i < n; ++i) {
    world.velocity[i] = P.velocity[i];
    world.angular_velocity[i] = P.angular_velocity[i];
    world.position[i] += half * world.velocity[i];
    if (period_z > 0) world.position[i].z -= period_z * std::floor(world.position[i].z / period_z);
    world.orientation[i] =
        normalized(quat_from_rotation_vector(half * world.angular_velocity[i]) * world.orientation[i]);
  }
  if (world.punch) world.punch->centre += half * world.punch->velocity;  // velocity stays the prescribed one
  world.time += h;
}

/// Keeps the impulses (global frame) for the next step's warm start, and counts the active contacts, Σ r_n and
/// the largest overlap into stats.
void remember_impulses(const ContactProblem& P, const std::vector<detail::Candidate>& contacts, bool rolling,
                       ContactCache& cache, StepStats& stats) {
  const std::size_t m = contacts.size();
  cache.key.resize(m);
  cache.impulse.resize(m);
  if (rolling)
    cache.rolling = P.rolling_impulse;
  else
    cache.rolling.clear();
  for (std::size_t i = 0; i < m; ++i) {
    cache.key[i] = contacts[i].key;
    cache.impulse[i] = global_impulse(P, i);
    if (P.impulse[i].x > 0) ++stats.active_contacts;
    stats.normal_impulse_sum += P.impulse[i].x;
    stats.max_overlap = std::max(stats.max_overlap, -P.gap[i]);
  }
}

}  // namespace

struct Stepper::Impl {
  detail::CellGrid grid;
  Detected found;
  std::vector<detail::Candidate> all;
  ContactProblem problem;
  ContactCache cache;
  std::unique_ptr<ContactSolver> solver;
  SolverKind solver_kind = SolverKind::nsgs;
  std::vector<std::uint32_t> layer;
};

Stepper::Stepper() : impl_(std::make_unique<Impl>()) {}
Stepper::~Stepper() = default;
Stepper::Stepper(Stepper&&) noexcept = default;
Stepper& Stepper::operator=(Stepper&&) noexcept = default;

const ContactProblem& Stepper::problem() const { return impl_->problem; }
const ContactCache& Stepper::cache() const { return impl_->cache; }
void Stepper::set_cache(ContactCache cache) {
  if (cache.key.size() != cache.impulse.size())
    throw InputError("Stepper::set_cache: " + std::to_string(cache.key.size()) + " keys but " +
                     std::to_string(cache.impulse.size()) + " impulses");
  if (!cache.rolling.empty() && cache.rolling.size() != cache.key.size())
    throw InputError("Stepper::set_cache: " + std::to_string(cache.key.size()) + " keys but " +
                     std::to_string(cache.rolling.size()) + " rolling impulses");
  if (!std::is_sorted(cache.key.begin(), cache.key.end()))
    throw InputError("Stepper::set_cache: contact keys must be sorted ascending");
  impl_->cache = std::move(cache);
}

StepStats Stepper::step(World& world, const StepParams& params, const RunOptions& run) {
  const auto t_start = Clock::now();
  check_step_params(params);
  Impl& s = *impl_;
  if (!s.solver || s.solver_kind != params.solver) {
    s.solver = make_solver(params.solver);
    s.solver_kind = params.solver;
  }
  const int threads = resolve_threads(run);
  const double h = params.dt;
  StepStats stats;
  ContactProblem& P = s.problem;
  const HalfStep hs = first_half_step(world, h, threads, P);

  // Contacts about to close within the step are included: the margin covers two spheres approaching.
  const double punch_speed = world.punch ? norm(world.punch->velocity) : 0.0;
  const double margin = params.contact_margin >= 0
                            ? params.contact_margin
                            : std::max(0.01 * hs.r_min, 2.2 * h * (hs.v_max + 0.5 * punch_speed));
  auto t0 = Clock::now();
  detect_contacts(world, params, P, hs, margin, threads, s.grid, s.found, s.all);
  stats.detect_s = seconds_since(t0);

  t0 = Clock::now();
  assemble_contact_problem(world, params, s.all, s.cache, threads, P, s.layer);
  stats.assemble_s = seconds_since(t0);

  // Eq. 2.2: Signorini + Coulomb at velocity level at t + h/2.
  t0 = Clock::now();
  const SolverResult result = s.solver->solve(P, solver_params(params, threads));
  stats.solve_s = seconds_since(t0);

  second_half_step(P, h, world);
  remember_impulses(P, s.all, world.has_rolling(), s.cache, stats);
  stats.iterations = result.iterations;
  stats.residual = result.residual;
  stats.converged = result.converged;
  stats.contacts = s.all.size();
  check_state(world);
  stats.total_s = seconds_since(t_start);
  return stats;
}

}  // namespace grainflow::nscd
