// SPDX-License-Identifier: MIT
// Linking: exact subnetwork solution, memory, adaptive search, and accuracy on a dense packing advected by a
// sheared, swirling flow with detection noise (acceptance: ≥ 0.999 right at 0.3 d/frame, ≥ 0.99 at 0.5 d/frame).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/link.hpp"
#include "grainflow/tracking/synthetic.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {

struct Sequence {
  std::vector<FramePositions> frames;
  std::vector<std::vector<int>> truth;  // truth[f][i]: true particle of feature i in frame f
  double max_step_px = 0;               // largest true displacement between consecutive frames
};

// A dense packing (area fraction 0.8) advected by shear + swirl scaled so that the fastest particle moves
// `max_step_px` per frame; positions get Gaussian noise `noise_px`; features shuffled; particles outside the
// image dropped.
Sequence make_sequence(double diameter_px, double max_step_px, int n_frames, double noise_px, std::uint64_t seed) {
  Packing2DParams pp;
  pp.width_px = 640;
  pp.height_px = 400;
  pp.diameter_px = diameter_px;
  pp.area_fraction = 0.8;
  pp.seed = seed;
  std::vector<Disc> discs = dense_packing(pp);
  FlowField flow;
  flow.y0_px = pp.height_px / 2.0;
  flow.shear_per_frame = 1.0;  // scaled below
  flow.swirl_amplitude_px = 1.0;
  flow.swirl_wavelength_px = 300;
  flow.u_px = 0.3;
  flow.v_px = -0.2;
  // Scale the flow so that its largest displacement per frame over the image is max_step_px.
  double vmax = 0;
  for (double y = 0; y <= pp.height_px; y += 4)
    for (double x = 0; x <= pp.width_px; x += 4) {
      double u, v;
      flow.velocity(x, y, u, v);
      vmax = std::max(vmax, std::hypot(u, v));
    }
  const double s = max_step_px / vmax;
  flow.shear_per_frame *= s, flow.swirl_amplitude_px *= s, flow.u_px *= s, flow.v_px *= s;

  Sequence seq;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<Disc> prev = discs;
  for (int f = 0; f < n_frames; ++f) {
    std::vector<Disc> now = f == 0 ? discs : advect(prev, flow, 1.0);
    if (f > 0)
      for (std::size_t i = 0; i < now.size(); ++i)
        seq.max_step_px = std::max(seq.max_step_px, std::hypot(now[i].x_px - prev[i].x_px, now[i].y_px - prev[i].y_px));
    std::vector<int> order(now.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    FramePositions fp;
    std::vector<int> truth;
    for (int i : order) {
      const Disc& d = now[std::size_t(i)];
      if (d.x_px < 0 || d.y_px < 0 || d.x_px > pp.width_px - 1 || d.y_px > pp.height_px - 1) continue;
      fp.x_px.push_back(d.x_px + noise(rng));
      fp.y_px.push_back(d.y_px + noise(rng));
      truth.push_back(i);
    }
    seq.frames.push_back(std::move(fp));
    seq.truth.push_back(std::move(truth));
    prev = now;
  }
  return seq;
}

// Fraction of true frame-to-frame links (particle present in f and f+1) that carry the same id in both frames.
double fraction_right(const Sequence& seq, const std::vector<std::vector<long long>>& ids, std::size_t* n_links) {
  std::size_t total = 0, right = 0;
  for (std::size_t f = 0; f + 1 < seq.frames.size(); ++f) {
    std::vector<long long> id_a, id_b;
    const int n = 1 + std::max(*std::max_element(seq.truth[f].begin(), seq.truth[f].end()),
                               *std::max_element(seq.truth[f + 1].begin(), seq.truth[f + 1].end()));
    id_a.assign(std::size_t(n), -2), id_b.assign(std::size_t(n), -3);
    for (std::size_t i = 0; i < seq.truth[f].size(); ++i) id_a[std::size_t(seq.truth[f][i])] = ids[f][i];
    for (std::size_t i = 0; i < seq.truth[f + 1].size(); ++i) id_b[std::size_t(seq.truth[f + 1][i])] = ids[f + 1][i];
    for (int p = 0; p < n; ++p) {
      if (id_a[std::size_t(p)] == -2 || id_b[std::size_t(p)] == -3) continue;
      ++total;
      if (id_a[std::size_t(p)] == id_b[std::size_t(p)]) ++right;
    }
  }
  if (n_links) *n_links = total;
  return total ? double(right) / double(total) : 0.0;
}

}  // namespace

TEST_CASE("linking solves a competing subnetwork exactly, not greedily", "[link]") {
  // Track A at 0, track B at 4; new features at 2.5 and 7. Greedy (nearest first) gives B→2.5 (1.5 px) and
  // A→7 is out of range → A lost. The exact minimum of squared distances links A→2.5 and B→7.
  LinkParams p;
  p.search_range_px = 4.0;
  p.memory = 0;
  p.predictor = Predictor::none;
  Linker linker(p);
  auto a = linker.link(0, {0.0, 4.0}, {0.0, 0.0});
  auto b = linker.link(1, {7.0, 2.5}, {0.0, 0.0});
  CHECK(b[1] == a[0]);
  CHECK(b[0] == a[1]);
  CHECK(linker.last_stats().largest_subnet == 2);
}

TEST_CASE("linking keeps the id of a particle lost for up to `memory` frames", "[link]") {
  LinkParams p;
  p.search_range_px = 3.0;
  p.predictor = Predictor::none;
  for (int memory : {0, 1, 2, 3}) {
    p.memory = memory;
    Linker linker(p);
    auto f0 = linker.link(0, {10.0, 50.0}, {10.0, 10.0});
    linker.link(1, {10.5}, {10.0});  // particle at 50 missing for frames 1 and 2
    linker.link(2, {11.0}, {10.0});
    auto f3 = linker.link(3, {11.5, 50.2}, {10.0, 10.0});
    CHECK(f3[0] == f0[0]);
    if (memory >= 2)
      CHECK(f3[1] == f0[1]);
    else
      CHECK(f3[1] == 2);  // a new id: 0 and 1 were taken in frame 0
  }
}

TEST_CASE("linking: a subnetwork too large even after adaptive shrinking is a clear error", "[link]") {
  // A row of particles 2 px apart moving 0.6 px: with range 5 every particle competes with its neighbours.
  std::vector<double> x0, x1, y(40, 0.0);
  for (int i = 0; i < 40; ++i) x0.push_back(2.0 * i), x1.push_back(2.0 * i + 0.6);
  LinkParams p;
  p.search_range_px = 5.0;
  p.predictor = Predictor::none;
  p.max_subnet_size = 5;
  p.adaptive_stop_px = 4.0;
  Linker strict(p);
  strict.link(0, x0, y);
  REQUIRE_THROWS_AS(strict.link(1, x1, y), InputError);
  Linker again(p);
  again.link(0, x0, y);
  REQUIRE_THROWS_WITH(again.link(1, x1, y), Catch::Contains("max_subnet_size") && Catch::Contains("search_range_px"));

  // Adaptive search (down to the default stop, range / 4) splits it and links every particle right.
  p.adaptive_stop_px = 0.0;
  Linker adaptive(p);
  auto a = adaptive.link(0, x0, y);
  auto b = adaptive.link(1, x1, y);
  CHECK(a == b);
  CHECK(adaptive.last_stats().shrunk_subnets > 0);
  CHECK(adaptive.last_stats().largest_subnet <= 5);
}

TEST_CASE("linking rejects bad parameters and frames out of order", "[link]") {
  LinkParams p;
  p.search_range_px = 0;
  CHECK_THROWS_AS(Linker(p), InputError);
  p.search_range_px = 5;
  p.predictor = Predictor::none;
  Linker l(p);
  l.link(3, {1.0}, {1.0});
  CHECK_THROWS_AS(l.link(3, {1.0}, {1.0}), InputError);
  CHECK_THROWS_WITH(l.link(4, {std::numeric_limits<double>::quiet_NaN()}, {1.0}), Catch::Contains("non-finite"));

  auto doc =
      ConfigDocument::from_string("linking: {search_range_px: 7, memory: 1, predictor: none, bogus: 1}\n", "t.yaml");
  CHECK_THROWS_WITH(read_link_params(doc), Catch::Contains("bogus") && Catch::Contains("max_subnet_size"));
  auto doc2 = ConfigDocument::from_string("linking: {search_range_px: 7, memory: 1, predictor: none}\n", "t.yaml");
  const LinkParams q = read_link_params(doc2);
  CHECK(q.search_range_px == 7.0);
  CHECK(q.memory == 1);
  CHECK(q.predictor == Predictor::none);
  auto doc4 = ConfigDocument::from_string("linking: {predictor: kalman}\n", "t.yaml");
  CHECK_THROWS_WITH(read_link_params(doc4),
                    Catch::Contains("linking.predictor") && Catch::Contains("none, neighbours"));
  auto doc3 = ConfigDocument::from_string("linking: {search_range_px: -1}\n", "t.yaml");
  CHECK_THROWS_WITH(read_link_params(doc3), Catch::Contains("search_range_px"));
}

namespace {
// Link two seeds' sequences at `step` diameters per frame with search range `range` diameters; returns the
// fraction of right links with the predictor and without it.
void check_accuracy(double step, double range, std::uint64_t seed, double required) {
  const double d = 12.0;
  Sequence seq = make_sequence(d, step * d, 12, 0.03, seed);
  LinkParams p;
  p.search_range_px = range * d;
  p.memory = 3;
  std::size_t n = 0;
  const double right = fraction_right(seq, link_sequence(seq.frames, p), &n);
  p.predictor = Predictor::none;
  const double right_none = fraction_right(seq, link_sequence(seq.frames, p), nullptr);
  INFO("seed " << seed << ", links " << n << ", max step " << seq.max_step_px << " px, right " << right
               << ", without predictor " << right_none);
  CHECK(seq.max_step_px > (step - 0.01) * d);
  CHECK(n > 10000);
  CHECK(right >= required);
  // The predictor must not be worse than none, and is what makes 0.5 d work.
  CHECK(right >= right_none);
}
}  // namespace

TEST_CASE("linking a dense sheared, swirling packing: acceptance accuracy", "[link][validation]") {
  SECTION("0.3 d per frame: >= 0.999 right") {
    for (std::uint64_t seed : {1u, 2u}) check_accuracy(0.3, 0.5, seed, 0.999);
  }
  SECTION("0.5 d per frame: >= 0.99 right") {
    for (std::uint64_t seed : {3u, 4u}) check_accuracy(0.5, 0.75, seed, 0.99);
  }
}
