// SPDX-License-Identifier: MIT
// The physics the paper reports for the punch indentation, on a tiny slice (≈ 30 s): a stagnation zone under
// the punch that moves with it, and material rising beside it.
#include <catch2/catch.hpp>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "grainflow/nscd/scenario.hpp"
#include "grainflow/nscd/sim_file.hpp"
#include "grainflow/nscd/simulate.hpp"

using namespace grainflow;
using namespace grainflow::nscd;
namespace fs = std::filesystem;

namespace {
// 24 × 14 × 2 mm box (two layers of 1 mm spheres), a 6 mm punch pushed 2 mm in; 15 mm/s keeps the run short
// and still quasi-static (inertial number ~1e-2).
const char* kTinySlice = R"(
box:       { length_mm: 24, height_mm: 14, thickness_mm: 2 }
punch:     { width_mm: 6, height_mm: 10, thickness_mm: 2, speed_mm_s: 15, travel_mm: 2 }
particles: { diameter_mm: 1, count: 450 }
time:      { step: 1.25e-3, settle_time: 1.0 }
solver:    { tolerance: 1.0e-3, max_iterations: 200, overlap_recovery: 0.1 }
packing:   { target_fraction: 0.5 }
output:    { every_steps: 100 }
)";
}  // namespace

TEST_CASE("the punch makes a stagnation zone and lifts the material beside it",
          "[punch][validation][slow_under_asan]") {
  const fs::path dir = fs::temp_directory_path() / ("grainflow_punch_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const Scenario s = scenario_from_string(kTinySlice, "tiny_slice.yaml");
  SimulateOptions opt;
  opt.output = dir / "sim.h5";
  const SimulateSummary summary = simulate(s, opt, RunOptions{true, 0});
  INFO("packing " << summary.packing_fraction << ", iterations/step " << summary.mean_iterations);
  // Issue 5: interpenetration below 1e-3 d at the bundled settings (small_slice.yaml's step, tolerance and
  // overlap_recovery), as the largest overlap of any step, settling included (the solver statistics).
  CHECK(summary.max_overlap_mm < 1e-3 * s.particles.diameter_mm);
  double recorded_max_mm = 0;
  for (const SolverRecord& r : read_solver_records(opt.output))
    recorded_max_mm = std::max(recorded_max_mm, r.max_overlap_mm);
  CHECK(recorded_max_mm == Approx(summary.max_overlap_mm));
  CHECK(recorded_max_mm < 1e-3 * s.particles.diameter_mm);

  SimReader reader(opt.output);
  REQUIRE(reader.frame_count() >= 3);
  const SimFrame first = reader.frame(0), last = reader.frame(reader.frame_count() - 1);
  const double half_w = 0.5 * s.punch.width_mm;
  CHECK(first.punch_bottom_y_mm == Approx(0.0).margin(1e-12));
  const double punch_dy = last.punch_bottom_y_mm - first.punch_bottom_y_mm;
  CHECK(punch_dy == Approx(-s.punch.travel_mm).epsilon(0.01));
  const double dt = last.time_s - first.time_s;
  CHECK(punch_dy / dt == Approx(-s.punch.speed_mm_s).epsilon(1e-6));

  // Grains that start right under the punch (|x| < D/2, within D/2 below its face) move with it.
  double rel_sum = 0, beside_vy = 0;
  int under = 0, beside = 0;
  const std::size_t n = reader.info().particle_count;
  for (std::size_t i = 0; i < n; ++i) {
    const double x0 = first.position_mm[3 * i], y0 = first.position_mm[3 * i + 1];
    const double dy = last.position_mm[3 * i + 1] - y0;
    if (std::abs(x0) < 0.5 * half_w && y0 > -0.5 * half_w) {
      rel_sum += std::abs(dy - punch_dy);
      ++under;
    }
    // Beside the punch: from its edge to one punch width out, the top 3 mm.
    if (std::abs(x0) > half_w + 0.5 && std::abs(x0) < 3 * half_w && y0 > -3.0) {
      beside_vy += dy / dt;
      ++beside;
    }
  }
  REQUIRE(under >= 4);
  REQUIRE(beside >= 10);
  const double stagnation = rel_sum / under / std::abs(punch_dy);
  const double rising = beside_vy / beside;
  INFO("under the punch: " << under << " grains, mean |Δy − Δy_p| / |Δy_p| = " << stagnation << "; beside: " << beside
                           << " grains, mean v_y = " << rising << " mm/s");
  CHECK(stagnation < 0.2);  // nearly stationary relative to the punch
  CHECK(rising > 0.0);      // material rises beside the punch (lab frame)
}
