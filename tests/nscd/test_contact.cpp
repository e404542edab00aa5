// SPDX-License-Identifier: MIT
// Contact detection: the cell grid finds exactly the pairs a brute-force search finds; punch-box geometry.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "grainflow/nscd/stepper.hpp"

using namespace grainflow::nscd;

TEST_CASE("Cell-grid detection finds exactly the brute-force pairs, for any thread count", "[contact]") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> pos(0, 12), rad(0.3, 0.6);
  World w;
  w.gravity = {0, 0, 0};
  for (int i = 0; i < 5000; ++i) w.add_sphere({pos(rng), pos(rng), 0.5 * pos(rng)}, rad(rng), 1.0);
  w.add_sphere({500, 500, 500}, 0.5, 1.0);  // a far-flung sphere must not blow up the grid
  const double margin = 0.05;
  std::vector<std::pair<int, int>> brute;
  for (std::size_t i = 0; i < w.size(); ++i)
    for (std::size_t j = i + 1; j < w.size(); ++j)
      if (norm(w.position[j] - w.position[i]) - w.radius[i] - w.radius[j] < margin)
        brute.emplace_back(static_cast<int>(i), static_cast<int>(j));
  REQUIRE(brute.size() > 1000);
  for (int threads : {1, 2}) {
    World copy = w;
    Stepper stepper;
    StepParams params;
    params.dt = 1e-9;  // positions barely move: detection sees the initial configuration
    params.contact_margin = margin;
    stepper.step(copy, params, {true, threads});
    const ContactProblem& p = stepper.problem();
    std::vector<std::pair<int, int>> found;
    for (std::size_t c = 0; c < p.contact_count(); ++c) {
      REQUIRE(p.kind[c] == ContactKind::sphere_sphere);
      found.emplace_back(p.body_a[c], p.body_b[c]);
      // The gap and normal are those of the pair.
      const Vec3 dx =
          w.position[static_cast<std::size_t>(p.body_b[c])] - w.position[static_cast<std::size_t>(p.body_a[c])];
      CHECK(norm(p.frame[c][0] - dx * (1.0 / norm(dx))) < 1e-9);
    }
    CHECK(found == brute);  // same pairs, sorted by (a, b)
  }
}

TEST_CASE("Sphere–punch contacts on faces, edges and corners", "[contact]") {
  World w;
  w.gravity = {0, 0, 0};
  w.punch = Punch{{0, 0, 0}, {2, 1, 3}, {0, 0, 0}, 0};
  const double r = 0.5;
  struct Case {
    Vec3 centre, normal;
    double gap;
  };
  const double s = 1 / std::sqrt(2.0), t = 1 / std::sqrt(3.0);
  const Case cases[] = {
      {{0.5, 1.6, 0.2}, {0, 1, 0}, 0.1},                             // bottom/top face
      {{-2.52, 0.3, -1}, {-1, 0, 0}, 0.02},                          // side face
      {{2 + 0.5 * s, 1 + 0.5 * s, 0}, {s, s, 0}, 0.0},               // edge, touching
      {{2 + 0.4 * t, -1 - 0.4 * t, 3 + 0.4 * t}, {t, -t, t}, -0.1},  // corner, overlapping
      {{0.1, 0.9, 0}, {0, 1, 0}, -0.6},                              // centre inside: out through the nearest face
  };
  for (const Case& c : cases) w.add_sphere(c.centre, r, 1.0);
  w.add_sphere({0, 5, 0}, r, 1.0);  // far away: no contact
  Stepper stepper;
  StepParams params;
  params.dt = 1e-9;
  params.contact_margin = 0.2;
  stepper.step(w, params, {true, 1});
  const ContactProblem& p = stepper.problem();
  std::size_t punch_contacts = 0;
  for (std::size_t c = 0; c < p.contact_count(); ++c) {
    if (p.kind[c] != ContactKind::sphere_punch) continue;  // spheres 0 and 4 also touch each other
    ++punch_contacts;
    INFO("sphere " << p.body_b[c]);
    const Case& want = cases[static_cast<std::size_t>(p.body_b[c])];
    CHECK(p.gap[c] == Approx(want.gap).margin(1e-9));
    CHECK(norm(p.frame[c][0] - want.normal) < 1e-9);
  }
  CHECK(punch_contacts == std::size(cases));
}

TEST_CASE("Sphere–plane contacts and the local frame", "[contact]") {
  World w;
  w.add_plane({0, 0, 0}, {0, 0, 2});  // normalised by add_plane
  w.add_sphere({1, 2, 0.55}, 0.5, 1.0);
  w.add_sphere({5, 2, 0.65}, 0.5, 1.0);  // beyond the margin
  Stepper stepper;
  StepParams params;
  params.dt = 1e-9;
  params.contact_margin = 0.1;
  stepper.step(w, params, {true, 1});
  const ContactProblem& p = stepper.problem();
  REQUIRE(p.contact_count() == 1);
  CHECK(p.gap[0] == Approx(0.05));
  const auto& [n, t1, t2] = p.frame[0];
  CHECK(norm(n - Vec3{0, 0, 1}) < 1e-15);
  CHECK(std::abs(dot(n, t1)) < 1e-15);
  CHECK(std::abs(dot(n, t2)) < 1e-15);
  CHECK(norm(t1) == Approx(1));
  CHECK(norm(cross(t1, t2) - n) < 1e-15);  // right-handed
  // Delassus block of a sphere on a plane: 1/m normal, 7/(2m) tangential.
  const double m = w.mass[0];
  CHECK(p.delassus[0][0] == Approx(1 / m));
  CHECK(p.delassus[0][4] == Approx(3.5 / m));
  CHECK(p.delassus[0][8] == Approx(3.5 / m));
  // Bias: the open gap closes by the next mid-point.
  CHECK(p.bias[0] == Approx(0.05 / params.dt));
}
