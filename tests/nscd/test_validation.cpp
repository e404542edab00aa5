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

/// A sphere of density 7.8 released at rest on a plane inclined by `alpha` (rad) about z, with friction μ and
/// rolling resistance η, after 500 steps of h = 1e-3: its mean acceleration down the slope and angular
/// acceleration about n × downhill (rolling downhill turns the sphere about −z here).
struct InclineRun {
  World w;
  Vec3 normal, downhill;
  double a = 0, angular_acc = 0;
};
InclineRun run_incline(double alpha, double mu, double eta) {
  InclineRun run;
  World& w = run.w;
  w.gravity = {0, -g, 0};
  w.set_friction(0, 0, mu);
  w.set_rolling(0, 0, eta);
  run.normal = {std::sin(alpha), std::cos(alpha), 0};
  run.downhill = {std::cos(alpha), -std::sin(alpha), 0};
  w.add_plane({0, 0, 0}, run.normal);
  w.add_sphere(r * run.normal, r, 7.8);
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  const int steps = 500;
  for (int k = 0; k < steps; ++k) stepper.step(w, params, {true, 1});
  const double t = steps * params.dt;
  run.a = dot(w.velocity[0], run.downhill) / t;
  run.angular_acc = dot(w.angular_velocity[0], cross(run.normal, run.downhill)) / t;
  return run;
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
  const InclineRun run = run_incline(alpha, c.mu, 0.0);
  const World& w = run.w;
  const Vec3& normal = run.normal;
  const double a = run.a, angular_acc = run.angular_acc;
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

TEST_CASE("Rolling resistance: a sphere on an incline holds up to tan α = η, then rolls at 5/7 g (sin α − η cos α)",
          "[validation]") {
  // Torque balance about the contact point: the rolling torque |M| ≤ η r N holds the sphere while
  // m g sin α · r ≤ η r m g cos α; beyond, rolling without slip (μ = 0.8 is ample) gives
  // (m + I/r²) a = m g (sin α − η cos α).
  struct Case {
    double alpha_deg, eta;
    bool holds;
  };
  const auto c = GENERATE(Case{5, 0.1, true}, Case{10, 0.1, false}, Case{2, 0.05, true}, Case{20, 0.05, false});
  const double alpha = c.alpha_deg * std::numbers::pi / 180;
  REQUIRE((std::tan(alpha) <= c.eta) == c.holds);
  const InclineRun run = run_incline(alpha, 0.8, c.eta);
  const World& w = run.w;
  const Vec3& normal = run.normal;
  const double a = run.a, angular_acc = run.angular_acc;
  INFO("alpha " << c.alpha_deg << " eta " << c.eta << ": a = " << a);
  if (c.holds) {
    // At rest, absolutely: no creep down the slope (rolling on for the 0.5 time units would take it
    // a t²/2 > 0.01 d; the first step's solve, converged to the relative tolerance, leaves ~2e-9 d).
    CHECK(norm(w.velocity[0]) < 1e-9);
    CHECK(norm(w.angular_velocity[0]) < 1e-9);
    CHECK(norm(w.position[0] - r * normal) < 1e-6 * d);
  } else {
    const double expected = 5.0 / 7.0 * g * (std::sin(alpha) - c.eta * std::cos(alpha));
    CHECK(std::abs(a - expected) < 2e-3 * g);
    CHECK(std::abs(angular_acc * r - a) < 2e-3 * g);  // no slip
  }
  CHECK(std::abs(dot(w.velocity[0], normal)) < 1e-12);
}

TEST_CASE("Rolling resistance: a rolling sphere stops after v² / (2 · 5/7 η g)", "[validation]") {
  const double eta = 0.05, v0 = 0.5;
  World w = world_with_floor(0.8);
  w.set_rolling(0, 0, eta);
  w.add_sphere({0, r, 0}, r, 1.0);
  w.velocity[0] = {v0, 0, 0};
  w.angular_velocity[0] = {0, 0, -v0 / r};  // rolling without slip along +x
  Stepper stepper;
  StepParams params;
  params.dt = 1e-3;
  const double decel = 5.0 / 7.0 * eta * g, stop_time = v0 / decel;
  for (int k = 0; k < static_cast<int>(1.5 * stop_time / params.dt); ++k) stepper.step(w, params, {true, 1});
  CHECK(std::abs(w.position[0].x - v0 * v0 / (2 * decel)) < 2e-3 * d);
  CHECK(norm(w.velocity[0]) < 1e-9);
  CHECK(norm(w.angular_velocity[0]) < 1e-9);
  // Without rolling resistance it would roll on for ever.
  World free = world_with_floor(0.8);
  free.add_sphere({0, r, 0}, r, 1.0);
  free.velocity[0] = {v0, 0, 0};
  free.angular_velocity[0] = {0, 0, -v0 / r};
  Stepper s2;
  for (int k = 0; k < 100; ++k) s2.step(free, params, {true, 1});
  CHECK(free.velocity[0].x == Approx(v0).epsilon(1e-9));
}
