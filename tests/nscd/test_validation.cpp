// SPDX-License-Identifier: MIT
// Physics validation of the NSCD core against analytic answers (issue 5 acceptance).
#include <cmath>
#include <numbers>
#include <random>

#include <catch2/catch.hpp>

#include "grainflow/nscd/stepper.hpp"

using namespace grainflow::nscd;

namespace {

constexpr double g = 10.0;
constexpr double d = 1.0;  // sphere diameter
constexpr double r = 0.5 * d;

World world_with_floor(double mu) {
  World w;
  w.gravity = {0, -g, 0};
  w.set_friction(0, 0, mu);
  w.add_plane({0, 0, 0}, {0, 1, 0});
  return w;
}

}  // namespace

TEST_CASE("A sphere at rest on a plane stays and carries m g h", "[validation]") {
  World w = world_with_floor(0.4);
  w.add_sphere({0.3, r, -0.2}, r, 1.0);
  const Vec3 start = w.position[0];
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  const grainflow::RunOptions run{true, 1};
  double max_drift = 0;
  for (int k = 0; k < 10000; ++k) {
    const StepStats st = stepper.step(w, params, run);
    REQUIRE(st.contacts == 1);
    REQUIRE(st.normal_impulse_sum == Approx(w.mass[0] * g * params.dt).epsilon(1e-12));
    max_drift = std::max(max_drift, norm(w.position[0] - start));
  }
  CHECK(max_drift < 1e-9 * d);
  CHECK(norm(w.velocity[0]) < 1e-12);
}

TEST_CASE("A sphere on an incline rolls or slides as Coulomb says", "[validation]") {
  struct Case {
    double alpha_deg, mu;
    bool rolls;
  };
  // tan α ≤ 7/2 μ: rolling; beyond: sliding.
  const auto c = GENERATE(Case{30, 0.4, true}, Case{50, 0.4, true}, Case{30, 0.1, false}, Case{60, 0.4, false});
  const double alpha = c.alpha_deg * std::numbers::pi / 180;
  REQUIRE((std::tan(alpha) <= 3.5 * c.mu) == c.rolls);
  World w;
  w.gravity = {0, -g, 0};
  w.set_friction(0, 0, c.mu);
  const Vec3 normal{std::sin(alpha), std::cos(alpha), 0};
  const Vec3 downhill{std::cos(alpha), -std::sin(alpha), 0};
  w.add_plane({0, 0, 0}, normal);
  w.add_sphere(r * normal, r, 7.8);
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  const int steps = 500;
  for (int k = 0; k < steps; ++k) stepper.step(w, params, {true, 1});
  const double t = steps * params.dt;
  const double a = dot(w.velocity[0], downhill) / t;
  // Spin about the axis n × downhill (rolling downhill turns the sphere about −z here).
  const Vec3 axis = cross(normal, downhill);
  const double angular_acc = dot(w.angular_velocity[0], axis) / t;
  if (c.rolls) {
    CHECK(a == Approx(5.0 / 7.0 * g * std::sin(alpha)).epsilon(0.005));
    CHECK(angular_acc == Approx(a / r).epsilon(0.005));  // no slip: ω = v / R
  } else {
    CHECK(a == Approx(g * (std::sin(alpha) - c.mu * std::cos(alpha))).epsilon(0.005));
    CHECK(angular_acc == Approx(5 * c.mu * g * std::cos(alpha) / (2 * r)).epsilon(0.005));
  }
  // It stays on the plane: no normal velocity, no drift off it.
  CHECK(std::abs(dot(w.velocity[0], normal)) < 1e-12);
  CHECK(std::abs(dot(w.position[0], normal) - r) < 1e-9 * d);
}

TEST_CASE("A dropped sphere does not bounce", "[validation]") {
  World w = world_with_floor(0.4);
  w.add_sphere({0, r + 0.1234 * d, 0}, r, 1.0);
  w.velocity[0] = {0.3, -0.5, 0.1};
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  int first_contact = -1;
  double min_gap = 1;
  for (int k = 0; k < 600; ++k) {
    const StepStats st = stepper.step(w, params, {true, 1});
    const double gap = w.position[0].y - r;
    if (first_contact < 0 && st.active_contacts > 0) first_contact = k;
    if (first_contact >= 0 && k > first_contact) {
      INFO("step " << k << " after contact at step " << first_contact);
      REQUIRE(std::abs(w.velocity[0].y) < 1e-12);  // restitution zero: normal velocity zero after one step
      min_gap = std::min(min_gap, gap);
    }
  }
  REQUIRE(first_contact > 0);
  CHECK(min_gap > -1e-3 * d);
}

TEST_CASE("A column of 10 spheres: the force under the j-th from the top is j m g", "[validation]") {
  World w = world_with_floor(0.4);
  const int count = 10;
  for (int i = 0; i < count; ++i) w.add_sphere({0, r + i * d, 0}, r, 1.0);
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  // The sweep variants converge to the same statically determinate impulses. (Not symmetric sweeps: a
  // backward sweep starts with the contacts the forward sweep has just relaxed, so the relative impulse
  // change looks small too early and the column is left 0.2 % short; see docs/nscd.md.)
  const int variant = GENERATE(0, 1, 2);
  if (variant == 1) {
    params.sweep_order = SweepOrder::height;
  } else if (variant == 2) {
    params.relaxation = 1.4;
  }
  INFO("sweep variant " << variant);
  for (int k = 0; k < 300; ++k) stepper.step(w, params, {true, 1});
  const ContactProblem& p = stepper.problem();
  const double mgh = w.mass[0] * g * params.dt;
  int checked = 0;
  for (std::size_t c = 0; c < p.contact_count(); ++c) {
    // The contact below sphere i (pair (i-1, i), or the floor under sphere 0) carries the spheres i..9.
    const int below = p.kind[c] == ContactKind::sphere_plane ? 0 : p.body_b[c];
    const int j = count - below;  // j-th from the top
    INFO("contact under sphere " << below);
    CHECK(p.impulse[c].x == Approx(j * mgh).epsilon(1e-3));
    ++checked;
  }
  CHECK(checked == count);
}
