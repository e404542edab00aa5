// SPDX-License-Identifier: MIT
// A settling bed: force balance, interpenetration, containment, energy (issue 5 acceptance).
#include <cmath>

#include <catch2/catch.hpp>

#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/stepper.hpp"
#include "test_stepper_bed.hpp"

using namespace grainflow::nscd;

namespace {

double plane_load_y(const ContactProblem& p) {
  double fy = 0;
  for (std::size_t c = 0; c < p.contact_count(); ++c)
    if (p.kind[c] == ContactKind::sphere_plane) fy += global_impulse(p, c).y;
  return fy;
}

}  // namespace

TEST_CASE("A settling bed: walls and floor carry its weight, no overlap, no escape, no energy gain",
          "[validation][slow_under_asan]") {
  testing::BedSpec spec;
  spec.count = 150;
  spec.box_x = spec.box_z = 5;
  World w = testing::make_loose_bed(spec);
  const double r = 0.5 * spec.diameter;
  const double weight = static_cast<double>(w.size()) * w.mass[0] * spec.g;
  StepParams params;
  params.dt = 5e-3;  // above the bundled scenarios' steps (1e-3, 2e-3): overlaps grow with h
  Stepper stepper;
  const grainflow::RunOptions run{true, 1};
  double energy = w.kinetic_energy() + w.potential_energy();
  double max_gain = 0, max_overlap = 0, max_escape = 0;
  auto advance = [&] {
    const StepStats st = stepper.step(w, params, run);
    const double e = w.kinetic_energy() + w.potential_energy();
    max_gain = std::max(max_gain, e - energy);
    energy = e;
    max_overlap = std::max(max_overlap, st.max_overlap);
    for (const Vec3& p : w.position) {
      max_escape = std::max({max_escape, r - p.x, p.x - (spec.box_x - r), r - p.z, p.z - (spec.box_z - r), r - p.y});
    }
    return st;
  };
  // Translational kinetic energy: a sphere left spinning about the floor normal keeps its spin for ever
  // (point contacts exert no torsional friction, see docs/nscd.md, limitations) without moving or changing
  // the load, so the rotational part is no measure of rest.
  auto translational_energy = [&] {
    double e = 0;
    for (std::size_t i = 0; i < w.size(); ++i) e += 0.5 * w.mass[i] * norm2(w.velocity[i]);
    return e;
  };
  int steps = 0;
  // Settle until the bed is still (kinetic energy below 1e-6 of m g d per sphere) or 3000 steps.
  while (steps < 3000 && !(translational_energy() < 1e-6 * weight * spec.diameter && steps > 200)) {
    advance();
    ++steps;
  }
  INFO("settled after " << steps << " steps, translational kinetic energy " << translational_energy());
  REQUIRE(steps < 3000);
  double load = 0;
  const int window = 100;
  for (int k = 0; k < window; ++k) {
    advance();
    load += plane_load_y(stepper.problem());
  }
  CHECK(load / (window * weight * params.dt) == Approx(1.0).epsilon(1e-3));
  CHECK(max_overlap < 1e-3 * spec.diameter);
  CHECK(max_escape < 1e-3 * spec.diameter);
  // Dissipative contacts and a conservative free flight: the total energy never rises beyond solver noise.
  CHECK(max_gain < 1e-6 * weight * spec.diameter);
}

TEST_CASE("Stepper rejects bad parameters and a blown-up state", "[stepper]") {
  World w;
  w.add_sphere({0, 1, 0}, 0.5, 1.0);
  Stepper stepper;
  StepParams params;
  params.dt = 0;
  REQUIRE_THROWS_WITH(stepper.step(w, params), "NSCD step: dt must be > 0, got 0.000000");
  params.dt = 1e-3;
  w.velocity[0].x = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(stepper.step(w, params),
                      "NSCD step: sphere 0 has a non-finite position or velocity (the time step blew up; lower dt)");
}

TEST_CASE("World validates what it is given", "[stepper]") {
  World w;
  REQUIRE_THROWS_WITH(w.add_sphere({}, 0, 1), Catch::Contains("radius must be > 0"));
  REQUIRE_THROWS_WITH(w.add_sphere({}, 1, -1), Catch::Contains("density must be > 0"));
  REQUIRE_THROWS_WITH(w.add_sphere({}, 1, 1, 3), Catch::Contains("material 3 is not declared"));
  REQUIRE_THROWS_WITH(w.set_friction(0, 0, -0.1), Catch::Contains("mu must be >= 0"));
  REQUIRE_THROWS_WITH(w.add_plane({}, {0, 0, 0}), Catch::Contains("normal must be non-zero"));
  w.set_material_count(2, 0.3);
  w.set_friction(0, 1, 0.7);
  CHECK(w.friction(1, 0) == 0.7);
  CHECK(w.friction(1, 1) == 0.3);
  CHECK(w.friction(0, 0) == 0.4);
  const auto i = w.add_sphere({}, 0.5, 2.0, 1);
  CHECK(w.mass[i] == Approx(4.0 / 3.0 * 3.14159265358979 * 0.125 * 2.0));
  CHECK(w.inertia[i] == Approx(0.4 * w.mass[i] * 0.25));
}

TEST_CASE("The punch pushes spheres at its prescribed velocity and keeps it", "[stepper]") {
  World w;
  w.gravity = {0, 0, 0};
  w.set_friction(0, 0, 0.4);
  w.punch = Punch{{0, 2, 0}, {1, 0.5, 1}, {0, -1, 0}, 0};
  w.add_sphere({0.2, 1.0, 0.1}, 0.5, 1.0);  // just under the punch's bottom face (y = 1.5)
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  for (int k = 0; k < 200; ++k) stepper.step(w, params, {true, 1});
  CHECK(w.punch->velocity.y == -1);
  CHECK(w.punch->centre.y == Approx(2 - 0.2).epsilon(1e-12));
  // The sphere is carried ahead of the face without sticking into it and without tangential drift.
  CHECK(w.velocity[0].y == Approx(-1).epsilon(1e-9));
  // Touching at rest at t = 0, the punch's first half step overlaps the sphere by h/2·v_p; that overlap is
  // never pushed apart (no stiff correction) and does not grow.
  const double gap = (w.punch->centre.y - 0.5) - (w.position[0].y + 0.5);
  CHECK(gap == Approx(-0.5 * params.dt * 1.0).margin(1e-9));
  CHECK(std::abs(w.velocity[0].x) < 1e-12);
  // The impulse the sphere exerts on the punch is zero in steady motion without gravity.
  CHECK(norm(obstacle_impulse(stepper.problem(), ContactKind::sphere_punch, 0)) < 1e-12);
}

TEST_CASE("Overlaps are not pushed apart unless overlap_recovery asks for a fraction per step", "[stepper]") {
  const double recovery = GENERATE(0.0, 0.1);
  World w;
  w.gravity = {0, 0, 0};
  w.add_plane({0, 0, 0}, {0, 1, 0});
  w.add_sphere({0, 0.5 - 1e-4, 0}, 0.5, 1.0);  // overlapping the floor by 1e-4
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  params.overlap_recovery = recovery;
  stepper.step(w, params, {true, 1});
  // Mid-point gap −1e-4: U_n ≥ recovery · 1e-4 / h.
  CHECK(w.velocity[0].y == Approx(recovery * 1e-4 / params.dt).margin(1e-15));
  params.overlap_recovery = 1.5;
  REQUIRE_THROWS_WITH(stepper.step(w, params), "NSCD step: overlap_recovery must be in [0, 1]");
}

TEST_CASE("Periodic z: spheres touch across the seam through the nearest image and wrap into the period", "[stepper]") {
  // Two spheres on a frictionless floor, touching across the seam of a period of 4 (centres at z = 0.5 and
  // 3.5: 1 d apart through the seam, 3 d inside the period): only the nearest image is a contact.
  World w;
  w.gravity = {0, -10, 0};
  w.set_friction(0, 0, 0.0);
  w.period_z = 4.0;
  w.add_plane({0, 0, 0}, {0, 1, 0});
  w.add_sphere({0, 0.5, 0.5}, 0.5, 1.0);
  w.add_sphere({0, 0.5, 3.5}, 0.5, 1.0);
  w.velocity[0] = {0, 0, -0.5};  // sphere 0 moves towards the seam, onto its neighbour's image
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  const StepStats first = stepper.step(w, params, {true, 1});
  CHECK(first.contacts == 3);  // two on the floor, one pair across the seam
  // Equal masses, head-on, zero restitution: they share the momentum and move on together.
  CHECK(w.velocity[0].z == Approx(-0.25).margin(1e-9));
  CHECK(w.velocity[1].z == Approx(-0.25).margin(1e-9));
  for (int k = 0; k < 4000; ++k) stepper.step(w, params, {true, 1});
  // 4 time units at −0.25 along z: both crossed the seam (z < 0 wrapped to the top of the period).
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(w.position[i].z >= 0);
    CHECK(w.position[i].z < 4.0);
  }
  CHECK(w.position[0].z == Approx(0.5 - 0.25 * 4.001 + 4.0).margin(2e-3));
  double dz = w.position[1].z - w.position[0].z;
  dz -= 4.0 * std::round(dz / 4.0);
  CHECK(std::abs(std::abs(dz) - 1.0) < 1e-3);  // still touching (1 d apart) through the seam
}
