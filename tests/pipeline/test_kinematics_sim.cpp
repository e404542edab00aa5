// SPDX-License-Identifier: MIT
// grainflow kinematics on a sim.h5 whose 3D motion is known by construction (a rigid rotation of a jittered
// lattice plus v_z ∝ z), written with nscd's real writer: here, in the cross-module tests, because the kinematics
// tests link only kinematics and core.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "../support/cli_run.hpp"
#include "../support/scratch.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "grainflow/nscd/sim_file.hpp"

using namespace grainflow;
using namespace grainflow::kinematics;
namespace fs = std::filesystem;

TEST_CASE("sim.h5: mid-plane slab, |v_z| profile, followed layers and the tilted plane", "[cli][slab3d]") {
  const fs::path dir = test::scratch("kinematics_sim");
  fs::create_directories(dir);
  const fs::path path = dir / "sim.h5";
  // Jittered cubic lattice, d = 1 mm: x ∈ [−15, 15], y ∈ [−10, 0], z ∈ {0.5, 1.5, 2.5}; rigid rotation about z
  // (counter-clockwise seen with x right, y up) at Ω = 0.01 /s plus v_z = 0.02·z.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> jit(-0.08, 0.08);
  std::vector<double> p0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j <= 10; ++j)
      for (int i = -15; i <= 15; ++i) p0.insert(p0.end(), {i + jit(rng), -j + jit(rng), 0.5 + k});
  const std::size_t n = p0.size() / 3;
  const double omega = 0.01;
  SimInfo info;
  info.particle_count = n;
  info.radius_mm.assign(n, 0.5);
  info.box_length_mm = 32, info.box_height_mm = 12, info.box_thickness_mm = 3;
  info.punch_width_mm = 10, info.punch_height_mm = 5, info.punch_thickness_mm = 3;
  info.punch_speed_mm_s = 0.2, info.friction = 0.4, info.scenario_yaml = "box: {}\n";
  {
    auto w = nscd::SimWriter::create(path, info, nscd::SimParameters{});
    const double force[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      SimFrame f;
      f.step = k, f.time_s = k, f.punch_bottom_y_mm = -0.2 * k;
      const double c = std::cos(omega * k), sn = std::sin(omega * k);  // the bed turns rigidly
      for (std::size_t i = 0; i < n; ++i) {
        const double x = c * p0[3 * i] - sn * p0[3 * i + 1], y = sn * p0[3 * i] + c * p0[3 * i + 1], z = p0[3 * i + 2];
        f.position_mm.insert(f.position_mm.end(), {x, y, z});
        f.velocity_mm_s.insert(f.velocity_mm_s.end(), {-omega * y, omega * x, 0.02 * z});
      }
      RestartState rs;
      rs.position = f.position_mm, rs.velocity = f.velocity_mm_s;
      rs.angular_velocity.assign(3 * n, 0.0), rs.orientation.assign(4 * n, 0.0);
      rs.punch_centre = {0, 0, 0}, rs.punch_velocity = {0, 0, 0};
      w.write_frame(f, force, rs);
    }
  }
  const auto r = test::run_cli("kinematics --quiet " + path.string() + " -o " + (dir / "fields.h5").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto f = read_fields_h5(dir / "fields.h5");
  CHECK(f.has_3d);
  CHECK(f.meta.position_unit == "mm");
  CHECK_FALSE(f.meta.y_down);
  REQUIRE(f.particles.rows() == 3 * 31 * 11);  // only the z = 1.5 layer lies in the 1.5 d mid-plane slab
  std::size_t valid = 0;
  for (std::size_t i = 0; i < f.particles.rows(); ++i)
    if (!(f.particles.flags[i] & kGradientInvalidMask)) {
      REQUIRE(f.particles.vorticity[i] == Approx(2 * omega).epsilon(1e-9));  // counter-clockwise: positive
      ++valid;
    }
  CHECK(valid > 900);
  for (std::size_t i = 0; i < f.particles.rows(); ++i)
    if (!(f.particles.flags[i] & kStrainInvalidMask)) REQUIRE(std::abs(f.particles.eta[i]) < 1e-12);
  REQUIRE(f.vz.z_mm.size() == 3);
  CHECK(f.vz.mean_abs_vz_over_vp[0] == Approx(0.02 * 0.5 / 0.2));
  CHECK(f.vz.mean_abs_vz_over_vp[2] == Approx(0.02 * 2.5 / 0.2));
  CHECK(f.surface_layer.particle.size() == 3 * 31 * 2);  // y = 0 and y = −1 rows
  CHECK(f.column.particle.size() >= 11);                 // |x| < 1 d in the slab: at least the x = 0 column of 11
  for (std::size_t k = 0; k < f.column.particle.size(); ++k) {
    CHECK(std::abs(f.column.first_position_mm[3 * k]) < 1.0);
    CHECK(f.column.first_position_mm[3 * k + 2] == Approx(1.5).margin(0.1));
  }
  REQUIRE(!f.plane.particle.empty());
  // Rigid rotation through 2 s at Ω = 0.01/s: F is a rotation, so E = 0, η = 0 and D²min = 0 in 3D.
  REQUIRE(f.strain3d.particle.size() == n);
  for (std::size_t i = 0; i < n; ++i)
    if (!(f.strain3d.flags[i] & kStrainInvalidMask)) {
      REQUIRE(std::abs(f.strain3d.eta[i]) < 1e-12);
      REQUIRE(std::abs(f.strain3d.d2min[i]) < 1e-24);
    }
  const double phi = std::atan(4.0 / 3.0);
  for (std::size_t k = 0; k < f.plane.particle.size(); ++k) {
    const auto i = static_cast<std::size_t>(f.plane.particle[k]);
    const double c = std::cos(2 * omega), sn = std::sin(2 * omega);  // last frame: turned by 2Ω
    const double x = c * p0[3 * i] - sn * p0[3 * i + 1], y = sn * p0[3 * i] + c * p0[3 * i + 1];
    CHECK(f.plane.v_parallel_mm_s[k] == Approx(-omega * y * std::cos(phi) + omega * x * std::sin(phi)));
  }
}
