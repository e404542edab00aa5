// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/packing.hpp"

using namespace grainflow;
using namespace grainflow::nscd;
using Catch::Matchers::Contains;

namespace {
/// FCC lattice of nearest-neighbour distance d in a cube of `cells`³ unit cells.
std::vector<Vec3> fcc(int cells, double d) {
  const double a = d * std::sqrt(2.0);
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<Vec3> p;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const auto& b : basis) p.push_back(Vec3{(i + b.x) * a, (j + b.y) * a, (k + b.z) * a});
  return p;
}

PackingParams cube(double side, double fraction, std::uint64_t seed) {
  PackingParams p;
  p.lower = {0, 0, 0};
  p.upper = {side, side, side};
  p.diameter = 1.0;
  p.count = static_cast<std::size_t>(std::lround(fraction * side * side * side / (M_PI / 6)));
  p.seed = seed;
  return p;
}
}  // namespace

TEST_CASE("packing measures against analytic cases", "[packing]") {
  // One sphere inside a 2×2×2 box: fraction π/6 / 8.
  CHECK(measure_packing_fraction({{1, 1, 1}}, 1.0, {0, 0, 0}, {2, 2, 2}) == Approx(M_PI / 6 / 8).epsilon(0.01));
  // Perfect FCC fills 0.7405 and has 12 neighbours and Q6 = 0.5745.
  const auto lattice = fcc(6, 1.0);
  const double a = std::sqrt(2.0);
  CHECK(measure_packing_fraction(lattice, 1.0, {a, a, a}, {4 * a, 4 * a, 4 * a}) ==
        Approx(M_PI / (3 * std::sqrt(2.0))).epsilon(0.01));
  // Interior spheres have 12 neighbours; the cube's faces fewer, so the mean lies between.
  const double z = coordination_number(lattice, 1.0, 1e-6);
  CHECK(z > 9.0);
  CHECK(z < 12.0);
  CHECK(bond_order_q6(lattice, 1.0, 1.2) == Approx(0.5745).epsilon(0.005));
}

TEST_CASE("a random packing reaches 0.60 without crystallising", "[packing][validation][slow_under_asan]") {
  // Hard walls keep the first layer loose, so the whole box is filled to 0.56 for a bulk above 0.60.
  const PackingParams p = cube(12.0, 0.56, 7);
  const Packing pk = make_packing(p, RunOptions{true, 0});
  INFO("bulk fraction " << pk.packing_fraction << ", overall " << pk.overall_fraction << ", Z " << pk.coordination
                        << ", Q6 " << pk.q6 << ", sweeps " << pk.sweeps);
  CHECK(pk.packing_fraction >= 0.60);
  CHECK(pk.max_overlap < 1e-3 * p.diameter);
  CHECK(pk.q6 < 0.15);  // FCC: 0.575
  CHECK(pk.coordination > 3.0);
  for (const auto& q : pk.position) {
    REQUIRE(q.x >= 0.5 - 1e-12);
    REQUIRE(q.x <= 11.5 + 1e-12);
    REQUIRE(q.y >= 0.5 - 1e-12);
    REQUIRE(q.z <= 11.5 + 1e-12);
  }
}

TEST_CASE("packing is deterministic per seed", "[packing]") {
  const Packing a = make_packing(cube(8.0, 0.5, 3), RunOptions{true, 1});
  const Packing b = make_packing(cube(8.0, 0.5, 3), RunOptions{true, 2});
  const Packing c = make_packing(cube(8.0, 0.5, 4), RunOptions{true, 1});
  REQUIRE(a.position.size() == b.position.size());
  CHECK(a.position == b.position);
  CHECK_FALSE(a.position == c.position);
}

TEST_CASE("packing rejects more spheres than fit", "[packing]") {
  PackingParams p = cube(5.0, 0.7, 1);
  REQUIRE_THROWS_WITH(make_packing(p, RunOptions{true, 1}), Contains("above random close packing"));
  p = cube(5.0, 0.63, 1);
  p.max_sweeps = 5;
  REQUIRE_THROWS_WITH(make_packing(p, RunOptions{true, 1}), Contains("lower packing.target_fraction"));
}

TEST_CASE("sort_into_layers numbers the centres bottom up, row by row", "[packing]") {
  // Hand-made: two layers (y in [0, 1) and [1, 2)), rows along z, x ascending within a row.
  std::vector<Vec3> p{{2.0, 1.5, 0.2}, {0.5, 0.1, 0.3}, {0.1, 0.2, 1.4}, {0.3, 0.9, 0.1}, {1.0, 1.2, 0.0}};
  sort_into_layers(p, 1.0);
  const std::vector<Vec3> expected{{0.3, 0.9, 0.1}, {0.5, 0.1, 0.3}, {0.1, 0.2, 1.4}, {1.0, 1.2, 0.0}, {2.0, 1.5, 0.2}};
  CHECK(p == expected);
  // A packing comes out in that order: the layer index never decreases along the index.
  const Packing pack = make_packing(cube(6, 0.5, 3), {true, 1});
  double y0 = pack.position[0].y;
  for (const Vec3& q : pack.position) y0 = std::min(y0, q.y);
  for (std::size_t i = 1; i < pack.position.size(); ++i)
    REQUIRE(std::floor(pack.position[i].y - y0) >= std::floor(pack.position[i - 1].y - y0));
}
