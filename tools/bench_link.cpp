// SPDX-License-Identifier: MIT
// Linking throughput (particles/s) on ~5,700-particle frames (2000×830 px, d = 16.7 px, area fraction 0.8) at
// 0.3 d per frame in a sheared, swirling flow, with and without the neighbours predictor; and, with
// `--memory-run DIR`, the peak RSS of tracking a 2,000-frame rendered sequence written into DIR.
//
//   ./build/bin/bench_link --benchmark_min_time=2
//   ./build/bin/bench_link --memory-run /tmp/gf-mem [frames=2000] [width=320] [height=240]
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "grainflow/tracking/image_io.hpp"
#include "grainflow/tracking/link.hpp"
#include "grainflow/tracking/synthetic.hpp"
#include "grainflow/tracking/track.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {

FlowField test_flow(double max_step_px, double width_px, double height_px) {
  FlowField flow;
  flow.y0_px = height_px / 2;
  flow.shear_per_frame = 1.0;
  flow.swirl_amplitude_px = 1.0;
  flow.swirl_wavelength_px = 500;
  double vmax = 0;
  for (double y = 0; y <= height_px; y += 5)
    for (double x = 0; x <= width_px; x += 5) {
      double u, v;
      flow.velocity(x, y, u, v);
      vmax = std::max(vmax, std::hypot(u, v));
    }
  flow.shear_per_frame *= max_step_px / vmax;
  flow.swirl_amplitude_px *= max_step_px / vmax;
  return flow;
}

// 16 frames of positions (with 0.03 px detection noise), built once.
const std::vector<FramePositions>& frames_0p3d() {
  static const std::vector<FramePositions> frames = [] {
    Packing2DParams pp;  // defaults: 2000×830 px, d = 16.7 px, area fraction 0.8
    std::vector<Disc> discs = dense_packing(pp);
    const FlowField flow = test_flow(0.3 * pp.diameter_px, pp.width_px, pp.height_px);
    std::mt19937_64 rng(1);
    std::normal_distribution<double> noise(0.0, 0.03);
    std::vector<FramePositions> out;
    for (int f = 0; f < 16; ++f) {
      FramePositions fp;
      for (const Disc& d : discs) {
        fp.x_px.push_back(d.x_px + noise(rng));
        fp.y_px.push_back(d.y_px + noise(rng));
      }
      out.push_back(std::move(fp));
      discs = advect(discs, flow, 1.0);
    }
    return out;
  }();
  return frames;
}

void link_throughput(benchmark::State& state, Predictor predictor) {
  const auto& frames = frames_0p3d();
  LinkParams p;
  p.search_range_px = 6.0;
  p.memory = 3;
  p.predictor = predictor;
  std::size_t particles = 0;
  for (auto _ : state) {
    Linker linker(p);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      auto ids = linker.link(long(f), frames[f].x_px, frames[f].y_px);
      benchmark::DoNotOptimize(ids.data());
      particles += ids.size();
    }
  }
  state.counters["particles_per_s"] = benchmark::Counter(double(particles), benchmark::Counter::kIsRate);
  state.counters["particles_per_frame"] = double(frames[0].x_px.size());
}

void BM_link_neighbours(benchmark::State& state) { link_throughput(state, Predictor::neighbours); }
void BM_link_no_predictor(benchmark::State& state) { link_throughput(state, Predictor::none); }
BENCHMARK(BM_link_no_predictor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_link_neighbours)->Unit(benchmark::kMillisecond);

long max_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// Render a sequence to `dir` (skipped if already there), then track it and report peak RSS.
int memory_run(const std::filesystem::path& dir, int n_frames, int width, int height) {
  std::filesystem::create_directories(dir);
  Packing2DParams pp;
  pp.width_px = width;
  pp.height_px = height;
  std::vector<Disc> discs = dense_packing(pp);
  const FlowField flow = test_flow(0.1 * pp.diameter_px, width, height);
  BallLook look;
  SensorParams sensor;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < n_frames; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame%05d.png", f);
    if (!std::filesystem::exists(dir / name))
      write_image(render_balls(discs, width, height, look, sensor, std::uint64_t(f)), dir / name, 8);
    // Shear back and forth (50 frames each way) so that the packing stays in view and free of overlaps.
    discs = advect(discs, flow, (f / 50) % 2 == 0 ? 1.0 : -1.0);
  }
  const long rss_before = max_rss_kb();
  const auto t1 = std::chrono::steady_clock::now();
  auto doc = ConfigDocument::from_string(
      "tracking: {diameter_px: 17, separation_px: 11}\nlinking: {search_range_px: 6}\n", "bench.yaml");
  TrackSummary summary;
  const TrackTable table = track_frames(dir, read_track_config(doc), RunOptions{true, 2}, &summary);
  const auto t2 = std::chrono::steady_clock::now();
  const double table_mb = double(table.rows()) * 12 * 8 / 1e6;
  std::printf("memory run: %d frames of %dx%d px (%zu balls): %s\n", n_frames, width, height, discs.size(),
              summary.line().c_str());
  std::printf("  render %.1f s, track %.1f s (%.1f ms/frame)\n", std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(t2 - t1).count(),
              1e3 * std::chrono::duration<double>(t2 - t1).count() / n_frames);
  std::printf("  max RSS before tracking %.1f MB, after %.1f MB; the output table itself holds %.1f MB\n",
              rss_before / 1024.0, max_rss_kb() / 1024.0, table_mb);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--memory-run") == 0) {
    const int frames = argc > 3 ? std::atoi(argv[3]) : 2000;
    const int width = argc > 4 ? std::atoi(argv[4]) : 320;
    const int height = argc > 5 ? std::atoi(argv[5]) : 240;
    return memory_run(argv[2], frames, width, height);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
