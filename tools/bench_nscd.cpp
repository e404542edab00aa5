// SPDX-License-Identifier: MIT
// NSCD core benchmark: beds of N spheres settling under gravity (d = 1, ρ = 1, g = 10, μ = 0.4, tolerance 1e-4),
// seconds per step, solver sweeps per step and nanoseconds per contact-iteration (peers.md: Siconos fc3d_nsgs
// 464 sweeps/step and 640 ns per contact-iteration at N = 20,000, h = 1e-3).
//
//   build/bin/bench_nscd --benchmark_counters_tabular=true [--benchmark_out=nscd.csv --benchmark_out_format=csv]
//   GRAINFLOW_BENCH_FULL=1 adds the paper's 233,069 spheres (a few steps only; the bed is a packed block of
//   19,423 spheres replicated 12 times, see replicated_bed).
//
// Start: a random jammed packing (nscd's make_packing, bulk fraction ≈ 0.58–0.6, no order) filling an open box,
// settled for `warmup` untimed steps under gravity so that the contacts carry the weight and the warm start
// holds real impulses; then timed steps of the settling bed.
#include <benchmark/benchmark.h>
#include <time.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <numbers>
#include <vector>

#include "grainflow/nscd/packing.hpp"
#include "grainflow/nscd/stepper.hpp"

using namespace grainflow::nscd;

namespace {

struct BedSize {
  std::size_t count;
  double box_x, box_z;
};

BedSize bed_size(std::size_t count) {
  if (count <= 5000) return {count, 20, 20};   // 20×20 per layer, 12.5 layers
  if (count <= 20000) return {count, 40, 25};  // 40×25 per layer, 20 layers
  return {count, 140, 25};                     // the paper's box footprint, 67 layers
}

struct SettledBed {
  World world;
  ContactCache cache;
  double packing_fraction = 0;
};

/// The centres of a random packing of `count` spheres d = 1 in [0, box_x] × [0, height] × [0, box_z] (nscd's
/// make_packing, seed 11), height chosen for a fraction of 0.58.
std::vector<Vec3> packed_block(std::size_t count, double box_x, double box_z, double& height, double& fraction) {
  PackingParams packing;
  packing.count = count;
  packing.diameter = 1;
  height = static_cast<double>(count) * std::numbers::pi / 6 / 0.58 / (box_x * box_z);
  packing.lower = {0, 0, 0};
  packing.upper = {box_x, height, box_z};
  packing.seed = 11;
  const Packing pack = make_packing(packing, {true, 2});
  fraction = pack.packing_fraction;
  return pack.position;
}

/// The paper's 233,069 spheres in its 140 × 25 d footprint without the LS packer's ~17 minutes: one packed
/// block of 35 × 25 d holding 19,423 spheres, replicated 4 × along x and 3 × up (12 blocks, the last 7
/// spheres dropped). Each block keeps its spheres inside its own walls, so the copies do not overlap; the
/// seams are flat, slightly looser layers. Centres then renumbered bottom up (sort_into_layers).
std::vector<Vec3> replicated_bed(std::size_t count, double& fraction) {
  constexpr std::size_t kBlock = 19423;
  double height = 0;
  const std::vector<Vec3> block = packed_block(kBlock, 35, 25, height, fraction);
  std::vector<Vec3> centres;
  centres.reserve(12 * kBlock);
  for (int layer = 0; layer < 3; ++layer)
    for (int column = 0; column < 4; ++column)
      for (const Vec3& q : block) centres.push_back(q + Vec3{35.0 * column, height * layer, 0});
  centres.resize(count);
  sort_into_layers(centres, 1.0);
  return centres;
}

/// The bed of `count` spheres after `warmup` settling steps (h = 5e-3, 2 threads; h = 2e-2 for the full bed,
/// so that a few steps bring its spheres into loaded contact), built once per size so that every
/// configuration of that size starts from the same state.
const SettledBed& settled_bed(std::size_t count, int warmup) {
  static std::map<std::size_t, SettledBed> beds;
  if (auto it = beds.find(count); it != beds.end()) return it->second;
  const BedSize size = bed_size(count);
  // d = 1, ρ = 1, g = 10, μ = 0.4 for every pair.
  const grainflow::RunOptions run{true, 2};
  double height = 0, fraction = 0;
  const std::vector<Vec3> centres =
      count > 20000 ? replicated_bed(count, fraction) : packed_block(count, size.box_x, size.box_z, height, fraction);
  SettledBed bed;
  bed.packing_fraction = fraction;
  World& world = bed.world;
  world.gravity = {0, -10, 0};
  world.set_friction(0, 0, 0.4);
  world.add_plane({0, 0, 0}, {0, 1, 0});
  world.add_plane({0, 0, 0}, {1, 0, 0});
  world.add_plane({size.box_x, 0, 0}, {-1, 0, 0});
  world.add_plane({0, 0, 0}, {0, 0, 1});
  world.add_plane({0, 0, size.box_z}, {0, 0, -1});
  for (const Vec3& p : centres) world.add_sphere(p, 0.5, 1.0);
  Stepper stepper;
  StepParams params;
  params.dt = count > 20000 ? 2e-2 : 5e-3;
  for (int k = 0; k < warmup; ++k) stepper.step(world, params, run);
  bed.cache = stepper.cache();
  return beds.emplace(count, std::move(bed)).first->second;
}

void settling_bed(benchmark::State& state) {
  const auto count = static_cast<std::size_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const bool partitioned = state.range(2) != 0;
  const double dt = static_cast<double>(state.range(3)) * 1e-4;
  const int warmup = static_cast<int>(state.range(4));
  const SettledBed& bed = settled_bed(count, warmup);
  World world = bed.world;
  Stepper stepper;
  stepper.set_cache(bed.cache);
  StepParams params;
  params.dt = dt;
  params.tolerance = 1e-4;
  params.max_iterations = 1000;
  params.parallel_solver = partitioned;
  const grainflow::RunOptions run{true, threads};

  double iterations = 0, contacts = 0, active = 0, contact_iterations = 0, solve_s = 0, total_s = 0, overlap = 0;
  double capped = 0;
  timespec cpu0{}, cpu1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
  for (auto _ : state) {
    const StepStats st = stepper.step(world, params, run);
    iterations += st.iterations;
    contacts += static_cast<double>(st.contacts);
    active += static_cast<double>(st.active_contacts);
    contact_iterations += static_cast<double>(st.contacts) * st.iterations;
    solve_s += st.solve_s;
    total_s += st.total_s;
    overlap = std::max(overlap, st.max_overlap);
    capped += st.converged ? 0 : 1;
  }
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu1);
  const double cpu_s =
      static_cast<double>(cpu1.tv_sec - cpu0.tv_sec) + 1e-9 * static_cast<double>(cpu1.tv_nsec - cpu0.tv_nsec);
  const double steps = static_cast<double>(state.iterations());
  // CPU seconds (all threads) per step: on a shared machine wall time includes other users' load.
  state.counters["cpu_s_per_step"] = cpu_s / steps;
  state.counters["cpu_ns_per_contact_it"] =
      contact_iterations > 0 && total_s > 0 ? 1e9 * cpu_s * (solve_s / total_s) / contact_iterations : 0;
  state.counters["packing_fraction"] = bed.packing_fraction;
  state.counters["warmup_steps"] = warmup;
  state.counters["h"] = dt;
  state.counters["s_per_step"] = total_s / steps;
  state.counters["sweeps_per_step"] = iterations / steps;
  state.counters["contacts"] = contacts / steps;
  state.counters["active"] = active / steps;
  state.counters["ns_per_contact_it"] = contact_iterations > 0 ? 1e9 * solve_s / contact_iterations : 0;
  state.counters["solve_share"] = total_s > 0 ? solve_s / total_s : 0;
  state.counters["us_per_particle_step"] = 1e6 * total_s / steps / static_cast<double>(count);
  state.counters["capped_steps"] = capped;
  state.counters["max_overlap_d"] = overlap;
  // Time to simulate one unit of time (LIGGGHTS: 103 s / 3 units = 34 s at N = 20,000 on one process).
  state.counters["s_per_time_unit"] = total_s / steps / dt;
}

}  // namespace

// Args: N, threads, partitioned solver, h in 1e-4, untimed warm-up steps. Timed steps: Iterations.
BENCHMARK(settling_bed)
    ->ArgNames({"N", "threads", "parallel", "h_1e4", "warmup"})
    ->Args({5000, 1, 0, 50, 100})
    ->Args({5000, 2, 1, 50, 100})
    ->Args({5000, 1, 0, 10, 100})
    ->Args({5000, 1, 0, 100, 100})
    ->Args({20000, 1, 0, 50, 60})
    ->Args({20000, 1, 0, 10, 60})
    ->Args({20000, 1, 0, 100, 60})
    ->Iterations(20)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

static void register_full() {
  if (!std::getenv("GRAINFLOW_BENCH_FULL")) return;
  benchmark::RegisterBenchmark("settling_bed_full", settling_bed)
      ->ArgNames({"N", "threads", "parallel", "h_1e4", "warmup"})
      ->Args({233069, 1, 0, 200, 10})
      ->Iterations(3)
      ->Unit(benchmark::kSecond)
      ->UseRealTime();
}

int main(int argc, char** argv) {
  register_full();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
