// SPDX-License-Identifier: MIT
// The local Coulomb solve and the NSGS solver on small problems with known answers.
#include <cmath>
#include <random>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/solver.hpp"

using namespace grainflow::nscd;

namespace {

/// Checks the Signorini–Coulomb conditions of ContactProblem for R and U = W R + q.
void check_coulomb(const std::array<double, 9>& W, const Vec3& q, double mu, const Vec3& r) {
  const Vec3 u{W[0] * r.x + W[1] * r.y + W[2] * r.z + q.x, W[3] * r.x + W[4] * r.y + W[5] * r.z + q.y,
               W[6] * r.x + W[7] * r.y + W[8] * r.z + q.z};
  const double scale = norm(q) + 1e-300;
  const double rt = std::hypot(r.y, r.z), ut = std::hypot(u.y, u.z);
  CHECK(r.x >= 0);
  CHECK(u.x >= -1e-9 * scale);
  CHECK(std::abs(u.x * r.x) <= 1e-9 * scale * (norm(r) + 1));
  CHECK(rt <= mu * r.x * (1 + 1e-9) + 1e-300);
  if (rt < mu * r.x * (1 - 1e-6)) {
    CHECK(ut <= 1e-8 * scale);  // sticking
  } else if (r.x > 0 && ut > 1e-8 * scale) {
    // sliding: r_t opposite to u_t
    CHECK((r.y * u.y + r.z * u.z) / (rt * ut) == Approx(-1).margin(1e-6));
  }
}

}  // namespace

TEST_CASE("Local Coulomb solve: separation, sticking, sliding (closed form)", "[solver]") {
  const std::array<double, 9> W{2, 0, 0, 0, 7, 0, 0, 0, 7};
  // Separating: no impulse.
  CHECK(solve_local_coulomb(W, {1, 3, 4}, 0.4) == Vec3{0, 0, 0});
  // Approaching with small slip: sticks, r = −W⁻¹ q.
  Vec3 r = solve_local_coulomb(W, {-2, 0.07, -0.14}, 0.4);
  CHECK(r.x == Approx(1));
  CHECK(r.y == Approx(-0.01));
  CHECK(r.z == Approx(0.02));
  // Large slip: slides on the cone edge opposite to the slip.
  r = solve_local_coulomb(W, {-2, 30, 40}, 0.5);
  CHECK(r.x == Approx(1));
  CHECK(r.y == Approx(-0.3));
  CHECK(r.z == Approx(-0.4));
}

TEST_CASE("isotropic_coulomb: the closed form on hand-computed impulses", "[solver]") {
  // W = diag(2, 4, 4), q = (−6, 8, 0): r_n = 6/2 = 3, sticking r_t = −8/4 = −2. With μ = 0.5 the disc has
  // radius 1.5, so r = (3, −1.5, 0) and U = W r + q = (0, 2, 0): sliding at |r_t| = μ r_n against U_t.
  CoulombImpulse r = isotropic_coulomb(3.0, {0, -2, 0}, 0.5);
  CHECK(r.normal == 3.0);
  CHECK(r.tangential.x == 0.0);
  CHECK(r.tangential.y == Approx(-1.5).margin(1e-15));
  CHECK(r.tangential.z == 0.0);
  CHECK(solve_local_coulomb({2, 0, 0, 0, 4, 0, 0, 0, 4}, {-6, 8, 0}, 0.5).y == Approx(-1.5).margin(1e-15));
  // μ = 1: inside the disc (2 ≤ 3), the sticking impulse comes back bit for bit.
  r = isotropic_coulomb(3.0, {0, -2, 0}, 1.0);
  CHECK(r.tangential.y == -2.0);
  // A global tangential vector (3, 4, 0) ⊥ n = z, r_n = 2, μ = 0.5: |r_t| = 5 → 1 along (0.6, 0.8, 0).
  r = isotropic_coulomb(2.0, {3, 4, 0}, 0.5);
  CHECK(r.normal == 2.0);
  CHECK(r.tangential.x == Approx(0.6).margin(1e-15));
  CHECK(r.tangential.y == Approx(0.8).margin(1e-15));
  CHECK(r.tangential.z == 0.0);
  // Separating (negative trial): no impulse at all, whatever the sticking impulse.
  r = isotropic_coulomb(-1.0, {3, 4, 0}, 0.5);
  CHECK(r.normal == 0.0);
  CHECK(r.tangential == Vec3{0, 0, 0});
  // Frictionless: only the normal part survives.
  r = isotropic_coulomb(2.0, {3, 4, 0}, 0.0);
  CHECK(r.tangential == Vec3{0, 0, 0});
}

TEST_CASE("Local Coulomb solve satisfies the conditions for general W", "[solver]") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  for (int k = 0; k < 200; ++k) {
    // Random SPD W = A Aᵀ + 0.1 I.
    double A[9];
    for (double& a : A) a = n01(rng);
    std::array<double, 9> W{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        double s = i == j ? 0.1 : 0.0;
        for (int l = 0; l < 3; ++l) s += A[i * 3 + l] * A[j * 3 + l];
        W[static_cast<std::size_t>(i * 3 + j)] = s;
      }
    const Vec3 q{n01(rng), n01(rng), n01(rng)};
    const double mu = std::abs(n01(rng)) * 0.5;
    INFO("case " << k);
    check_coulomb(W, q, mu, solve_local_coulomb(W, q, mu));
  }
}

TEST_CASE("NSGS on a two-sphere stack gives the static impulses", "[solver]") {
  // Two unit-mass spheres stacked on a plane, free velocities −g h: the lower contact carries 2 m g h.
  ContactProblem p;
  const double gh = 0.01;
  p.velocity = {{0, -gh, 0}, {0, -gh, 0}};
  p.angular_velocity = {{}, {}};
  p.inv_mass = {1, 1};
  p.inv_inertia = {10, 10};
  p.resize_contacts(2);
  const std::array<Vec3, 3> frame{Vec3{0, 1, 0}, Vec3{0, 0, 1}, Vec3{1, 0, 0}};
  // Contact 0: sphere 0 – sphere 1; contact 1: plane – sphere 0.
  p.kind = {ContactKind::sphere_sphere, ContactKind::sphere_plane};
  p.body_a = {0, 0};
  p.body_b = {1, 0};
  p.frame = {frame, frame};
  p.lever_a = {0.5, 0};
  p.lever_b = {0.5, 0.5};
  p.obstacle_velocity = {{}, {}};
  p.delassus = {std::array<double, 9>{2, 0, 0, 0, 2 + 5, 0, 0, 0, 2 + 5},
                std::array<double, 9>{1, 0, 0, 0, 3.5, 0, 0, 0, 3.5}};
  p.mu = {0.4, 0.4};
  p.gap = {0, 0};
  p.bias = {0, 0};
  p.impulse = {{}, {}};
  NsgsSolver solver;
  SolverParams params;
  params.tolerance = 1e-12;
  const SolverResult res = solver.solve(p, params);
  CHECK(res.converged);
  CHECK(res.iterations > 1);
  CHECK(res.residual <= 1e-12);
  CHECK(p.impulse[0].x == Approx(gh));
  CHECK(p.impulse[1].x == Approx(2 * gh));
  CHECK(std::abs(p.velocity[0].y) < 1e-12);
  CHECK(std::abs(p.velocity[1].y) < 1e-12);
  CHECK(local_velocity(p, 0).x == Approx(0).margin(1e-12));
  CHECK(obstacle_impulse(p, ContactKind::sphere_plane, 0).y == Approx(-2 * gh));
  // Hitting the cap is reported.
  for (auto& r : p.impulse) r = {};
  p.velocity = {{0, -gh, 0}, {0, -gh, 0}};
  params.max_iterations = 1;
  const SolverResult capped = solver.solve(p, params);
  CHECK(capped.iterations == 1);
  CHECK_FALSE(capped.converged);
}

TEST_CASE("make_solver makes the solver of each kind", "[solver]") {
  CHECK(make_solver(SolverKind::nsgs)->name() == "nsgs");
  CHECK_THROWS_AS(make_solver(static_cast<SolverKind>(7)), std::invalid_argument);
}
