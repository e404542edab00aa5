// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "grainflow/core/uniform_grid.hpp"

using namespace grainflow;

namespace {
template <int Dim>
using Points = std::vector<std::array<double, Dim>>;

template <int Dim>
UniformGrid<Dim> grid_of(const Points<Dim>& p, double cell, const GridSizing& sizing = {},
                         const std::array<double, Dim>& period = {}) {
  UniformGrid<Dim> g;
  g.build(
      p.size(), [&](std::size_t i) { return p[i]; }, [&](std::size_t i) { return std::isfinite(p[i][0]); }, cell,
      sizing, period);
  return g;
}

// The documented visit order, computed independently: (linear cell id, index) with the cell from
// floor((v − lo) / side) and axis 0 varying fastest.
template <int Dim>
std::vector<std::size_t> expected_within(const Points<Dim>& p, const std::array<double, Dim>& q, double r,
                                         const UniformGrid<Dim>& g) {
  std::array<double, Dim> lo;
  lo.fill(INFINITY);
  std::array<std::size_t, Dim> dims;
  for (const auto& x : p)
    for (int k = 0; k < Dim; ++k)
      if (std::isfinite(x[0])) lo[k] = std::min(lo[k], x[k]);
  std::array<double, Dim> hi;
  hi.fill(-INFINITY);
  for (const auto& x : p)
    for (int k = 0; k < Dim; ++k)
      if (std::isfinite(x[0])) hi[k] = std::max(hi[k], x[k]);
  for (int k = 0; k < Dim; ++k) dims[k] = static_cast<std::size_t>((hi[k] - lo[k]) / g.cell_side(k)) + 1;
  std::vector<std::pair<std::size_t, std::size_t>> hits;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i][0])) continue;
    double d2 = 0;
    for (int k = 0; k < Dim; ++k) d2 += (p[i][k] - q[k]) * (p[i][k] - q[k]);
    if (d2 > r * r) continue;
    std::size_t id = 0;
    for (int k = Dim - 1; k >= 0; --k)
      id = id * dims[k] + std::min(dims[k] - 1, static_cast<std::size_t>((p[i][k] - lo[k]) / g.cell_side(k)));
    hits.push_back({id, i});
  }
  std::sort(hits.begin(), hits.end());
  std::vector<std::size_t> out;
  for (const auto& h : hits) out.push_back(h.second);
  return out;
}
}  // namespace

TEST_CASE("uniform grid: a hand-computed query, its distances and its visit order", "[grid]") {
  // Cell side 1 from lo = (0, 0): p0, p2 in cell (0,0); p3 in (2,0); p1 in (3,0). From (1.5, 0) with r = 1.6
  // all four lie within (d² = 2.25, 2.25, 1.25, 1.01), visited cell by cell: 0, 2, 3, 1.
  const Points<2> p{{0, 0}, {3, 0}, {0.5, 0.5}, {2.5, 0.1}};
  const auto g = grid_of<2>(p, 1.0);
  std::vector<std::size_t> order;
  std::vector<double> d2;
  g.for_each_within({1.5, 0}, 1.6, [&](std::size_t j, double d) { order.push_back(j), d2.push_back(d); });
  CHECK(order == std::vector<std::size_t>{0, 2, 3, 1});
  REQUIRE(d2.size() == 4);
  CHECK(d2[0] == 2.25);
  CHECK(d2[1] == 1.25);
  CHECK(d2[2] == Approx(1.01).margin(1e-15));
  CHECK(d2[3] == 2.25);
  // r = 1.5 is inclusive: p0 and p1 sit exactly on it.
  order.clear();
  g.for_each_within({1.5, 0}, 1.5, [&](std::size_t j, double) { order.push_back(j); });
  CHECK(order == std::vector<std::size_t>{0, 2, 3, 1});
  order.clear();
  g.for_each_within({1.5, 0}, 1.2, [&](std::size_t j, double) { order.push_back(j); });
  CHECK(order == std::vector<std::size_t>{2, 3});
  order.clear();
  g.for_each_within({100, 100}, 1.0, [&](std::size_t j, double) { order.push_back(j); });  // outside the grid
  CHECK(order.empty());
}

TEST_CASE("uniform grid: queries find exactly the points within r, in cell then index order", "[grid]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-20, 35);
  Points<2> p2(800);
  for (auto& x : p2) x = {u(rng), 0.4 * u(rng)};
  p2[17] = {NAN, NAN};  // left out of the grid
  Points<3> p3(800);
  for (auto& x : p3) x = {u(rng), u(rng), 0.5 * u(rng)};
  for (const double cell : {0.7, 2.0, 9.0}) {
    INFO("cell " << cell);
    const auto g2 = grid_of<2>(p2, cell);
    const auto g3 = grid_of<3>(p3, cell);
    for (int t = 0; t < 200; ++t) {
      const double r = 0.1 + 0.05 * t;  // up to several cells: the query may span more than the 3^d block
      const std::array<double, 2> q2{u(rng), 0.4 * u(rng)};
      const std::array<double, 3> q3{u(rng), u(rng), 0.5 * u(rng)};
      std::vector<std::size_t> got2, got3;
      g2.for_each_within(q2, r, [&](std::size_t j, double) { got2.push_back(j); });
      g3.for_each_within(q3, r, [&](std::size_t j, double) { got3.push_back(j); });
      REQUIRE(got2 == expected_within<2>(p2, q2, r, g2));
      REQUIRE(got3 == expected_within<3>(p3, q3, r, g3));
    }
  }
}

TEST_CASE("uniform grid: the 3^d block holds every neighbour within one cell side, wrapping a periodic axis",
          "[grid]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  const double period = 10, cell = 1.3;  // 7 cells of 10/7 along z
  Points<3> p(1500);
  for (auto& x : p) x = {8 * u(rng), 6 * u(rng), period * u(rng)};
  const auto g = grid_of<3>(p, cell, GridSizing{}, {0, 0, period});
  CHECK(g.cell_side(2) == Approx(10.0 / 7).margin(1e-15));
  CHECK(g.cell_side(0) == cell);
  std::size_t seam_pairs = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::vector<std::size_t> near;
    g.for_each_near(g.cell_of(p[i]), [&](std::size_t j) { near.push_back(j); });
    for (std::size_t j = 0; j < p.size(); ++j) {
      double dz = p[j][2] - p[i][2];
      dz -= period * std::round(dz / period);
      const double dx = p[j][0] - p[i][0], dy = p[j][1] - p[i][1];
      if (dx * dx + dy * dy + dz * dz < cell * cell) {
        REQUIRE(std::count(near.begin(), near.end(), j) == 1);  // found, and once
        if (std::abs(p[j][2] - p[i][2]) > period / 2) ++seam_pairs;
      }
    }
  }
  CHECK(seam_pairs > 0);  // the wrap was exercised
}

TEST_CASE("uniform grid: a far-flung point grows the cells instead of the memory", "[grid]") {
  Points<2> p{{0, 0}, {1, 1}, {2, 0}, {1e7, 1e7}};
  const auto g = grid_of<2>(p, 1.0, GridSizing{2.0, 4, 16});
  // At most 4·4 + 16 = 32 cells: the side doubles from 1 until (floor(1e7 / side) + 1)² ≤ 32, i.e. until
  // floor(1e7 / side) ≤ 4: side = 2^21 (1e7 / 2^21 = 4.77), where 2^20 still gives 10² cells.
  CHECK(g.cell_side(0) == std::ldexp(1.0, 21));
  std::vector<std::size_t> got;
  g.for_each_within({1e7, 1e7}, 0.5, [&](std::size_t j, double) { got.push_back(j); });
  CHECK(got == std::vector<std::size_t>{3});
  UniformGrid<2> empty;
  empty.build(
      0, [](std::size_t) { return std::array<double, 2>{}; }, [](std::size_t) { return true; }, 1.0);
  CHECK(empty.empty());
  empty.for_each_within({0, 0}, 1.0, [](std::size_t, double) { FAIL("no point"); });
}
