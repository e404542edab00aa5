// SPDX-License-Identifier: MIT
// Kinematics speed: gradients + rate measures of one frame of 10^5 particles (including the Delaunay
// triangulation), the triangulation alone as the same-run baseline, and the accumulated strain of 2×10^5 3D
// particles. Run: ./build/bin/bench_kinematics --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "../kinematics/src/mesh.hpp"  // baseline: the triangulation step on its own
#include "../tests/support/packing.hpp"
#include "grainflow/core/memory.hpp"
#include "grainflow/kinematics/gradients.hpp"
#include "grainflow/kinematics/strain.hpp"

using namespace grainflow;
using namespace grainflow::kinematics;

namespace {
struct Frame {
  test::Packing p;
  std::vector<double> u, v;
};
const Frame& frame_1e5() {
  static const Frame f = [] {
    Frame fr;
    const double d = 15;
    // ≈ 1.155 particles per d² on a triangular lattice: 340 d × 255 d ≈ 10^5 particles.
    fr.p = test::jittered_packing({340 * d, 255 * d}, d, 0.1, 1);
    for (std::size_t i = 0; i < fr.p.x.size(); ++i) {
      fr.u.push_back(std::sin(fr.p.x[i] / 300) * std::cos(fr.p.y[i] / 200));
      fr.v.push_back(0.01 * fr.p.x[i] - 0.02 * fr.p.y[i]);
    }
    return fr;
  }();
  return f;
}

void gradients_and_rates(benchmark::State& state, GradientMethod method) {
  const Frame& f = frame_1e5();
  GradientParams params;
  params.method = method;
  double sink = 0;
  for (auto _ : state) {
    const auto g = compute_gradients(f.p.x, f.p.y, f.u, f.v, params, 15);
    for (std::size_t i = 0; i < g.dudx.size(); ++i)
      if (!(g.flags[i] & kGradientInvalidMask))
        sink += rates_from_gradient(g.dudx[i], g.dudy[i], g.dvdx[i], g.dvdy[i]).strain_rate_invariant;
    benchmark::DoNotOptimize(sink);
  }
  state.counters["particles"] = static_cast<double>(f.p.x.size());
  state.counters["particles_per_s"] =
      benchmark::Counter(static_cast<double>(f.p.x.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_GradientsRatesDelaunay(benchmark::State& state) { gradients_and_rates(state, GradientMethod::delaunay); }
void BM_GradientsRatesLeastSquares(benchmark::State& state) {
  gradients_and_rates(state, GradientMethod::least_squares);
}

void BM_TriangulationOnly(benchmark::State& state) {
  const Frame& f = frame_1e5();
  const std::vector<std::uint8_t> use(f.p.x.size(), 1);
  for (auto _ : state) benchmark::DoNotOptimize(detail::triangulate(f.p.x, f.p.y, use).tri.size());
  state.counters["particles_per_s"] =
      benchmark::Counter(static_cast<double>(f.p.x.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Strain3D(benchmark::State& state) {
  // 2×10^5 particles: a jittered cubic lattice of spacing d = 1 (60 × 60 × 56) under an affine map plus noise.
  static const auto data = [] {
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> jit(-0.1, 0.1), noise(-0.01, 0.01);
    std::pair<std::vector<double>, std::vector<double>> rc;
    for (int i = 0; i < 60; ++i)
      for (int j = 0; j < 60; ++j)
        for (int k = 0; k < 56; ++k) {
          const double p[3] = {i + jit(rng), j + jit(rng), k + jit(rng)};
          rc.first.insert(rc.first.end(), p, p + 3);
          rc.second.insert(rc.second.end(), {1.02 * p[0] + 0.05 * p[1] + noise(rng), 0.99 * p[1] + noise(rng),
                                             p[2] - 0.01 * p[0] + noise(rng)});
        }
    return rc;
  }();
  StrainParams params;
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(compute_strain(3, data.first, data.second, params, 1.0, threads).size());
  state.counters["particles"] = static_cast<double>(data.first.size() / 3);
  state.counters["particles_per_s"] =
      benchmark::Counter(static_cast<double>(data.first.size() / 3), benchmark::Counter::kIsIterationInvariantRate);
}
}  // namespace

BENCHMARK(BM_TriangulationOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GradientsRatesDelaunay)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GradientsRatesLeastSquares)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Strain3D)->Arg(1)->Unit(benchmark::kMillisecond);  // one thread: per-core CPU time
int main(int argc, char** argv) {
  grainflow::retain_freed_memory();  // as `grainflow kinematics` does; see docs/BENCHMARKS.md for both settings
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
