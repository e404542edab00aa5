// SPDX-License-Identifier: MIT
// Compare-stage costs: gridding + differentiation of one side, and a whole report (figures by
// gnuplot, page, metrics) for the analytic punch flow of data_samples/experiment's geometry.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "grainflow/compare/report.hpp"
#include "grainflow/pipeline/demo.hpp"
#include "grainflow/render/streaks.hpp"
#include "grainflow/render/synthetic_flow.hpp"

using namespace grainflow;
using namespace grainflow::compare;
using grainflow::pipeline::experiment_sample_params;
using grainflow::render::SyntheticRunParams;
namespace fs = std::filesystem;

namespace {
const fs::path& analytic_run() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("gf_bench_compare_" + std::to_string(getpid()));
    fs::remove_all(d);
    SyntheticRunParams p = experiment_sample_params();
    write_run_directory(synthesize_run(p, true, RunOptions{true, 1}), p, "analytic", d);
    return d;
  }();
  return dir;
}
}  // namespace

static void BM_grid_fields(benchmark::State& state) {
  const Side side = load_side(analytic_run(), "exp");
  GridSpec grid{-26.0, -20.0, 1.0, 52, 22};
  for (auto _ : state) {
    GridField f = grid_fields(side.tracks, side.view, grid, 0, 29, 3);
    benchmark::DoNotOptimize(f.strain_rate.data());
  }
  state.counters["rows"] = double(side.tracks.rows());
}
BENCHMARK(BM_grid_fields)->Unit(benchmark::kMillisecond);

static void BM_compare_report(benchmark::State& state) {
  const Side side = load_side(analytic_run(), "exp");
  const fs::path report = analytic_run().parent_path() / ("gf_bench_report_" + std::to_string(getpid()));
  CompareParams p;
  p.stagnation.window_mm = 0.5;
  for (auto _ : state) {
    // The report's whole cost, with the streak composites its caller stacks (render) as compare once did.
    Side with_streaks = side;
    with_streaks.streaks = render::streak_composite(side.frames_dir, p.streak_frames);
    Metrics m = compare_runs(with_streaks, with_streaks, p, report, RunOptions{true, 1});
    benchmark::DoNotOptimize(m.common_cells);
  }
  fs::remove_all(report);
}
BENCHMARK(BM_compare_report)->Unit(benchmark::kMillisecond)->Iterations(3);

BENCHMARK_MAIN();
