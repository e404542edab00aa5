// SPDX-License-Identifier: MIT
// Detection speed on one 2000×830 frame of ~6000 dense steel balls (16.7 px, area fraction 0.8, 1.5 % noise):
// bias-free radial-symmetry refinement vs the plain-centroid baseline on one core, and frames per second with
// frames processed in parallel on 2 threads.
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "grainflow/tracking/features.hpp"
#include "grainflow/tracking/synthetic.hpp"

using namespace grainflow::tracking;

namespace {

const std::vector<Image>& frames() {
  static const std::vector<Image> images = [] {
    const auto discs = dense_packing(Packing2DParams{});
    std::vector<Image> out;
    for (std::uint64_t seed = 1; seed <= 2; ++seed)
      out.push_back(render_balls(discs, 2000, 830, BallLook{}, SensorParams{}, seed));
    return out;
  }();
  return images;
}

LocateParams params(Refinement refine) {
  LocateParams p;
  p.diameter_px = 17;
  p.separation_px = 12;
  p.minmass = 3.0;
  p.refine = refine;
  return p;
}

void run_one_core(benchmark::State& state, Refinement refine, bool one_tile = false) {
  const Image& img = frames().front();
  LocateParams p = params(refine);
  if (one_tile) p.tile_width_px = p.tile_height_px = 1 << 20;  // no tiling: the whole frame at once
  std::size_t n = 0;
  for (auto _ : state) {
    const FeatureTable f = locate(img, p);
    n = f.size_rows();
    benchmark::DoNotOptimize(f.x.data());
  }
  state.counters["features"] = double(n);
  state.counters["frames_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_locate_radial_symmetry(benchmark::State& state) { run_one_core(state, Refinement::radial_symmetry); }
void BM_locate_centroid_baseline(benchmark::State& state) { run_one_core(state, Refinement::centroid); }
void BM_locate_radial_symmetry_one_tile(benchmark::State& state) {
  run_one_core(state, Refinement::radial_symmetry, true);
}

// Frames in parallel: each of `threads` workers locates its own frames (OpenCV single-threaded inside).
void BM_locate_parallel_frames(benchmark::State& state) {
  const int threads = int(state.range(0));
  const int frames_per_iteration = 8;
  const LocateParams p = params(Refinement::radial_symmetry);
  const auto& imgs = frames();
  for (auto _ : state) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        for (int k = t; k < frames_per_iteration; k += threads) {
          const FeatureTable f = locate(imgs[std::size_t(k) % imgs.size()], p);
          benchmark::DoNotOptimize(f.x.data());
        }
      });
    for (auto& th : pool) th.join();
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(double(state.iterations()) * frames_per_iteration, benchmark::Counter::kIsRate);
}

// The generator itself (frames for tests and `grainflow render`): one 2000 × 830 frame of 6063 balls.
void BM_render_frame(benchmark::State& state) {
  static const auto discs = dense_packing(Packing2DParams{});
  std::uint64_t seed = 1;
  for (auto _ : state) {
    const Image img = render_balls(discs, 2000, 830, BallLook{}, SensorParams{}, seed++);
    benchmark::DoNotOptimize(img.pixels.data());
  }
}

}  // namespace

BENCHMARK(BM_render_frame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_locate_centroid_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_locate_radial_symmetry)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_locate_radial_symmetry_one_tile)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_locate_parallel_frames)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
