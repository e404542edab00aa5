// SPDX-License-Identifier: MIT
// The reproduction study's 3D analyses on sim.h5 files whose answer is known by construction (real nscd writer).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "grainflow/core/errors.hpp"
#include "grainflow/pipeline/sim_analyses.hpp"
#include "synthetic_sim.hpp"

using namespace grainflow;
using Catch::Matchers::Contains;

namespace {

/// Four frames at penetration 0, 1, 2, 3 mm (steady part: the last third = 2 and 3 mm). A static bed of
/// spheres on a 1 mm lattice over x ∈ [−14.5, 14.5], y ∈ [−9.5, −0.5], z ∈ [0.5, 5.5], except that the spheres
/// at x = −0.5, z = 2.5 sit at x = 0, z = 3: the column (|x| < ½ d, |z − T/2| < ½ d), one sphere wide.
/// `velocity(k, x, y, z, i)` gives each sphere's velocity at frame k.
template <class F>
test::SyntheticRun lattice_run(F velocity) {
  test::SyntheticRun run;
  for (int k = 0; k < 4; ++k) {
    std::vector<double> p, v;
    std::size_t i = 0;
    for (double x = -14.5; x <= 14.5; x += 1.0)
      for (double y = -9.5; y <= -0.5; y += 1.0)
        for (double z = 0.5; z <= 5.5; z += 1.0, ++i) {
          const bool in_column = x == -0.5 && z == 2.5;
          const double px = in_column ? 0.0 : x, pz = in_column ? 3.0 : z;
          p.insert(p.end(), {px, y, pz});
          const auto u = velocity(k, px, y, pz, i);
          v.insert(v.end(), u.begin(), u.end());
        }
    run.position.push_back(p), run.velocity.push_back(v);
    run.punch_y_mm.push_back(-double(k));
  }
  return run;
}

/// Equal element by element, NaN equal to NaN (empty bins).
bool same(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])))) return false;
  return true;
}

}  // namespace

TEST_CASE("v_perp: a prescribed |v_z| per plane is returned exactly, steady frames and flow region only",
          "[pipeline][analyses]") {
  const double vp = 10.0;
  // Plane k (z = k + ½) carries |v_z| = 0.01 (k + 1) v_p with alternating sign in the steady frames; earlier
  // frames and spheres outside the region (|x| > 2D = 10 mm) carry 5 v_p, which must not leak in.
  auto run = lattice_run([&](int k, double x, double, double z, std::size_t i) {
    const double sign = i % 2 ? 1.0 : -1.0;
    const double vz = (k >= 2 && std::abs(x) <= 10.0) ? 0.01 * (std::floor(z) + 1) * vp : 5 * vp;
    return std::vector<double>{0.0, 0.0, sign * vz};
  });
  const auto path = test::pipeline_scratch("vperp.h5");
  test::write_synthetic_sim(run, path);
  const pipeline::SimAnalyses a = pipeline::analyse_sim(path);
  REQUIRE(a.v_perp.frames == 2);
  REQUIRE(a.v_perp.z_mm.size() == 6);
  for (std::size_t k = 0; k < 6; ++k) {
    CHECK(a.v_perp.z_mm[k] == Approx(k + 0.5).margin(1e-12));
    CHECK(a.v_perp.mean_abs_vz_over_vp[k] == Approx(0.01 * double(k + 1)).margin(1e-12));
  }
  CHECK(a.v_perp.peak_over_vp == Approx(0.06).margin(1e-12));
  CHECK(a.v_perp.peak_z_mm == Approx(5.5).margin(1e-12));
  CHECK_FALSE(a.periodic_z);
  CHECK(a.final_penetration_mm == Approx(3.0).margin(1e-12));
  // The spheres rattle in place (their positions never change): no displacement from frame to frame.
  REQUIRE(a.v_perp.frame_abs_dz_dt_over_vp.size() == 6);
  for (double v : a.v_perp.frame_abs_dz_dt_over_vp) CHECK(v == 0.0);
}

TEST_CASE(
    "v_perp from frame-to-frame displacements: a prescribed drift per plane is returned exactly, across "
    "the period of a periodic slab too",
    "[pipeline][analyses]") {
  const double vp = 10.0;  // mm/s; the synthetic frames are 0.1 s apart (1 mm of travel at v_p)
  for (const bool periodic : {false, true}) {
    INFO("periodic " << periodic);
    // Spheres of plane j (z = j + ½, j = 0..5) drift along ±z at 0.01 (j + 1) v_p (sign by index), staying in
    // their plane; the instantaneous velocity says 3 v_p, a rattle the displacements must not see. In the
    // periodic slab one more sphere crosses z = T = 6 between the two steady frames: 5.99 → 0.01 (|Δz| 0.02 mm).
    test::SyntheticRun run;
    run.periodic = periodic;
    for (int k = 0; k < 4; ++k) {
      std::vector<double> p, v;
      std::size_t i = 0;
      const double t = 0.1 * k;
      for (double x = -4.5; x <= 4.5; x += 1.0)
        for (double y = -9.5; y <= -0.5; y += 1.0)  // down to the floor band (floor at −10 mm)
          for (int j = 0; j < 6; ++j, ++i) {
            const double sign = i % 2 ? 1.0 : -1.0;
            p.insert(p.end(), {x, y, j + 0.5 + sign * 0.01 * (j + 1) * vp * t});
            v.insert(v.end(), {0.0, 0.0, 3 * vp});
          }
      for (double y = -9.5; y <= -0.5; y += 1.0) {  // a static column at x = 0, z = 3 (plane 3)
        p.insert(p.end(), {0.0, y, 3.0});
        v.insert(v.end(), {0.0, 0.0, 3 * vp});
      }
      if (periodic) {
        p.insert(p.end(), {0.0, -5.5, k < 3 ? 5.99 : 0.01});
        v.insert(v.end(), {0.0, 0.0, 3 * vp});
      }
      run.position.push_back(p), run.velocity.push_back(v);
      run.punch_y_mm.push_back(-double(k));
    }
    const auto path = test::pipeline_scratch(periodic ? "vperp_frames_periodic.h5" : "vperp_frames.h5");
    test::write_synthetic_sim(run, path);
    const pipeline::SimAnalyses a = pipeline::analyse_sim(path);
    REQUIRE(a.v_perp.frame_abs_dz_dt_over_vp.size() == 6);
    // Frames 2 and 3 are steady; frame 2's displacement is from frame 1, frame 3's from frame 2: 2 per sphere.
    for (std::size_t j = 0; j < 6; ++j) {
      double expected = 0.01 * double(j + 1);
      // Plane 0 also holds the crossing sphere at frame 3 (z = 0.01): 0.02 mm in 0.1 s = 0.02 v_p, and at
      // frame 2 (z = 5.99, plane 5) it has not moved: 0.
      // 10 × 10 spheres per plane and frame, 2 steady frames: 200 samples, 201 with the crossing sphere.
      if (periodic && j == 0) expected = (200 * expected + 0.02) / 201.0;
      if (periodic && j == 5) expected = (200 * expected + 0.0) / 201.0;
      if (j == 3) expected = 200 * expected / 220.0;  // and the static column's 2 × 10 samples
      CHECK(a.v_perp.frame_abs_dz_dt_over_vp[j] == Approx(expected).margin(1e-9));
    }
    CHECK(a.v_perp.frame_peak_z_mm == Approx(5.5).margin(1e-12));
    for (double v : a.v_perp.mean_abs_vz_over_vp) CHECK(v == Approx(3.0).margin(1e-9));
  }
}

TEST_CASE("floor flow: a static bed gives 0, a sliding bottom band gives its speed, rattling no net flow",
          "[pipeline][analyses]") {
  const auto path = test::pipeline_scratch("floor.h5");
  // Floor at y = −10: the centres at −9.5 and −8.5 lie within 2 d of it. Everything above moves at 2 v_p.
  for (const double floor_speed : {0.0, 0.3}) {
    auto run = lattice_run([&](int, double, double y, double, std::size_t) {
      return std::vector<double>{y < -8.0 ? floor_speed * 10.0 : 20.0, 0.0, 0.0};
    });
    // The band's positions follow its velocity: x += v t (t = 0.1 s per frame).
    for (std::size_t k = 0; k < run.position.size(); ++k)
      for (std::size_t i = 0; i < run.count(); ++i)
        if (run.position[k][3 * i + 1] < -8.0) run.position[k][3 * i] += floor_speed * 10.0 * 0.1 * double(k);
    test::write_synthetic_sim(run, path);
    const pipeline::SimAnalyses a = pipeline::analyse_sim(path);
    CHECK(a.floor.floor_y_mm == -10.0);
    CHECK(a.floor.samples == 2 * 30 * 2 * 6);  // 2 frames × 30 columns × 2 rows × 6 planes
    CHECK(a.floor.mean_speed_over_vp == Approx(floor_speed).margin(1e-12));
    CHECK(a.floor.net_speed_over_vp == Approx(floor_speed).margin(1e-9));
  }
  // Spheres that rattle in place (velocity ±v_p, positions fixed): instantaneous speed v_p, net flow 0.
  auto run = lattice_run([](int k, double, double, double, std::size_t i) {
    return std::vector<double>{(k + i) % 2 ? 10.0 : -10.0, 0.0, 0.0};
  });
  test::write_synthetic_sim(run, path);
  const pipeline::SimAnalyses a = pipeline::analyse_sim(path);
  CHECK(a.floor.mean_speed_over_vp == Approx(1.0).margin(1e-12));
  CHECK(a.floor.net_speed_over_vp == Approx(0.0).margin(1e-12));
}

TEST_CASE("column: a column tilted by a known angle returns it; the surface pile-up returns its height",
          "[pipeline][analyses]") {
  const double tilt_deg = 12.0;
  auto run = lattice_run([](int, double, double, double, std::size_t) { return std::vector<double>{0, 0, 0}; });
  // At the last frame the column leans by tilt_deg around its top sphere.
  const std::size_t n = run.count();
  const auto& first = run.position[0];
  std::vector<std::size_t> column;
  for (std::size_t i = 0; i < n; ++i)
    if (first[3 * i] == 0.0 && first[3 * i + 2] == 3.0) column.push_back(i);
  REQUIRE(column.size() == 10);
  for (std::size_t i : column) {
    const double y = first[3 * i + 1];
    run.position[3][3 * i] = std::tan(tilt_deg * M_PI / 180.0) * (y + 0.5);
  }
  // The surface: the top sphere of the bin x ∈ [7, 8] (beside the punch, D = 5) rises by 1.25 mm.
  for (std::size_t i = 0; i < n; ++i)
    if (first[3 * i] == 7.5 && first[3 * i + 1] == -0.5) run.position[3][3 * i + 1] += 1.25;
  const auto path = test::pipeline_scratch("column.h5");
  test::write_synthetic_sim(run, path);
  const pipeline::SimAnalyses a = pipeline::analyse_sim(path);
  REQUIRE(a.column.start_x_mm.size() == 10);
  CHECK(a.column.start_tilt_deg == Approx(0.0).margin(1e-9));
  CHECK(a.column.end_tilt_deg == Approx(tilt_deg).margin(1e-9));
  CHECK(a.column.start_y_mm.front() == -0.5);  // ordered top first
  CHECK(a.column.max_lateral_mm == Approx(9 * std::tan(tilt_deg * M_PI / 180.0)).margin(1e-9));
  CHECK(a.surface.pileup_mm == Approx(1.25).margin(1e-12));
  CHECK(a.surface.pileup_x_mm == Approx(7.5).margin(1e-12));
}

TEST_CASE("3D analyses refuse files they cannot analyse, naming the file", "[pipeline][analyses]") {
  auto run = lattice_run([](int, double, double, double, std::size_t) { return std::vector<double>{0, 0, 0}; });
  run.position.resize(1), run.velocity.resize(1), run.punch_y_mm.resize(1);
  const auto path = test::pipeline_scratch("one_frame.h5");
  test::write_synthetic_sim(run, path);
  REQUIRE_THROWS_WITH(pipeline::analyse_sim(path), Contains("one_frame.h5") && Contains("need 2"));
}

TEST_CASE("sim_analyses.json round trip keeps every number", "[pipeline][analyses]") {
  auto run = lattice_run([](int k, double, double, double z, std::size_t) { return std::vector<double>{0, 0, k * z}; });
  const auto path = test::pipeline_scratch("round.h5");
  test::write_synthetic_sim(run, path);
  const pipeline::SimAnalyses a = pipeline::analyse_sim(path);
  const auto json = test::pipeline_scratch("round.json");
  pipeline::write_sim_analyses(a, json);
  const pipeline::SimAnalyses b = pipeline::read_sim_analyses(json);
  CHECK(same(b.v_perp.mean_abs_vz_over_vp, a.v_perp.mean_abs_vz_over_vp));
  CHECK(std::count_if(a.surface.end_y_mm.begin(), a.surface.end_y_mm.end(), [](double v) { return std::isnan(v); }) ==
        10);
  CHECK(same(b.surface.end_y_mm, a.surface.end_y_mm));
  CHECK(same(b.surface.start_y_mm, a.surface.start_y_mm));
  CHECK(b.column.end_x_mm == a.column.end_x_mm);
  CHECK(b.floor.mean_speed_over_vp == a.floor.mean_speed_over_vp);
  CHECK(b.floor.net_speed_over_vp == a.floor.net_speed_over_vp);
  CHECK(b.final_penetration_mm == a.final_penetration_mm);
}
