// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "../support/packing.hpp"
#include "grainflow/kinematics/gradients.hpp"
#include "grainflow/kinematics/strain.hpp"

using namespace grainflow;
using namespace grainflow::kinematics;

TEST_CASE("von Mises strain follows design.md's formula", "[strain]") {
  // Simple shear γ in 2D: E = [[0, γ/2], [γ/2, γ²/2]] → η = sqrt(γ²/4 + (γ⁴/4 + 0 + γ⁴/4)/6).
  const double g = 0.3;
  std::array<double, 9> E{0, g / 2, 0, g / 2, g * g / 2, 0, 0, 0, 0};
  CHECK(von_mises_strain(E) == Approx(std::sqrt(g * g / 4 + g * g * g * g / 12)));
  std::array<double, 9> E3{0.1, 0.02, -0.03, 0.02, -0.05, 0.04, -0.03, 0.04, 0.2};
  const double a = -0.05 - 0.2, b = 0.1 - 0.2, c = -0.05 - 0.1;
  CHECK(von_mises_strain(E3) ==
        Approx(std::sqrt(0.04 * 0.04 + 0.03 * 0.03 + 0.02 * 0.02 + (a * a + b * b + c * c) / 6)));
}

TEST_CASE("affine deformation in 2D: exact F, E and eta, D2min = 0", "[strain][validation]") {
  const auto p = test::jittered_packing({40 * 15.0, 30 * 15.0}, 15, 0.1, 9);
  const double F[2][2] = {{1.08, 0.15}, {-0.04, 0.93}};
  std::vector<double> ref, cur;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    ref.push_back(p.x[i]), ref.push_back(p.y[i]);
    cur.push_back(F[0][0] * p.x[i] + F[0][1] * p.y[i] + 7), cur.push_back(F[1][0] * p.x[i] + F[1][1] * p.y[i] - 3);
  }
  // E = (FᵀF − I)/2
  double E[2][2];
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) E[r][c] = 0.5 * (F[0][r] * F[0][c] + F[1][r] * F[1][c] - (r == c));
  const double eta = von_mises_strain({E[0][0], E[0][1], 0, E[1][0], E[1][1], 0, 0, 0, 0});
  const auto s = compute_strain(2, ref, cur, {}, 15, 2);
  std::size_t valid = 0;
  for (const auto& v : s) {
    if (v.flags) {
      REQUIRE(v.flags == kFlagStrainFewNeighbours);  // lattice corners have only two neighbours
      continue;
    }
    ++valid;
    REQUIRE(v.F[0] == Approx(F[0][0]).epsilon(1e-12));
    REQUIRE(v.F[1] == Approx(F[0][1]).epsilon(1e-12));
    REQUIRE(v.F[3] == Approx(F[1][0]).epsilon(1e-12));
    REQUIRE(v.E[0] == Approx(E[0][0]).epsilon(1e-10));
    REQUIRE(v.E[1] == Approx(E[0][1]).epsilon(1e-10));
    REQUIRE(v.E[4] == Approx(E[1][1]).epsilon(1e-10));
    REQUIRE(v.E[8] == 0.0);
    REQUIRE(v.eta == Approx(eta).epsilon(1e-10));
    REQUIRE(std::abs(v.d2min) < 1e-18);
  }
  CHECK(valid + 4 >= s.size());
}

TEST_CASE("affine deformation in 3D and a non-affine displacement", "[strain][validation]") {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> jit(-0.1, 0.1);
  std::vector<double> ref, cur;
  const double F[3][3] = {{1.05, 0.1, 0.0}, {0.02, 0.97, -0.06}, {0.0, 0.03, 1.01}};
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      for (int k = 0; k < 12; ++k) {
        const double p[3] = {i + jit(rng), j + jit(rng), k + jit(rng)};
        for (int r = 0; r < 3; ++r)
          ref.push_back(p[r]), cur.push_back(F[r][0] * p[0] + F[r][1] * p[1] + F[r][2] * p[2]);
      }
  StrainParams params;
  params.min_neighbours = 3;
  auto s = compute_strain(3, ref, cur, params, 1.0, 1);
  double E[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) E[r][c] = 0.5 * (F[0][r] * F[0][c] + F[1][r] * F[1][c] + F[2][r] * F[2][c] - (r == c));
  std::array<double, 9> Ea{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Ea[static_cast<std::size_t>(r * 3 + c)] = E[r][c];
  for (const auto& v : s) {
    REQUIRE(v.flags == 0);
    for (std::size_t k = 0; k < 9; ++k) REQUIRE(v.E[k] == Approx(Ea[k]).margin(1e-12));
    REQUIRE(v.eta == Approx(von_mises_strain(Ea)).epsilon(1e-10));
    REQUIRE(std::abs(v.d2min) < 1e-20);
  }
  // Displace one particle off the affine field: D²min of it and its neighbours becomes positive.
  const std::size_t mid = (6 * 12 + 6) * 12 + 6;
  cur[mid * 3] += 0.2;
  s = compute_strain(3, ref, cur, params, 1.0, 1);
  CHECK(s[mid].d2min > 0.01);
  CHECK(s[0].d2min < 1e-20);
}

TEST_CASE("strain rows without reference, neighbours or spanning neighbours are flagged", "[strain][bad-input]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // 0–2: a line (collinear neighbours → singular), 3: isolated (too few), 4: absent from the reference.
  std::vector<double> ref{0, 0, 1, 0, 2, 0, 50, 50, nan, nan};
  std::vector<double> cur{0, 0, 1.1, 0, 2.2, 0, 50, 50, 3, 3};
  StrainParams params;
  params.min_neighbours = 2;
  const auto s = compute_strain(2, ref, cur, params, 1.0, 1);
  CHECK(s[1].flags == kFlagStrainSingular);
  CHECK(s[3].flags == kFlagStrainFewNeighbours);
  CHECK(s[4].flags == kFlagStrainNoReference);
  for (const auto& v : s) CHECK(std::isnan(v.eta));
  CHECK_THROWS_WITH(compute_strain(2, ref, std::vector<double>{1, 2}, params, 1.0, 1),
                    Catch::Matchers::Contains("same length"));
}
