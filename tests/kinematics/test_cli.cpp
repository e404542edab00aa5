// SPDX-License-Identifier: MIT
// fields.h5 I/O and the `grainflow kinematics` command on real files: tracks.h5, trackpy CSV and sim.h5.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "../support/cli_run.hpp"
#include "../support/packing.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/kinematics/kinematics.hpp"

using namespace grainflow;
using namespace grainflow::kinematics;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("grainflow_kin_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Three frames of a packing under uniform shear u = 0.002·y px/frame (image coordinates).
TrackTable sheared_tracks(bool with_velocity) {
  const auto p = test::jittered_packing({40 * 15.0, 30 * 15.0}, 15, 0.1, 3);
  TrackTable t;
  for (int frame = 0; frame < 3; ++frame)
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      t.push_back(frame, static_cast<long long>(i), p.x[i] + 0.002 * p.y[i] * frame, p.y[i]);
      if (with_velocity) t.u.back() = 0.002 * p.y[i], t.v.back() = 0;
    }
  t.pixel_size_mm = 0.06, t.fps = 50, t.punch_speed_mm_s = 0.2;
  return t;
}
}  // namespace

TEST_CASE("grainflow kinematics on tracks.h5 writes fields.h5 and CSV that read back", "[cli][io]") {
  const auto dir = temp_dir("h5");
  write_tracks_h5(sheared_tracks(true), dir / "tracks.h5");
  const auto r = test::run_cli("kinematics --quiet " + (dir / "tracks.h5").string() + " -o " +
                               (dir / "fields.h5").string() + " --csv " + (dir / "fields.csv").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const Fields f = read_fields_h5(dir / "fields.h5");
  REQUIRE(f.particles.rows() == 3 * (sheared_tracks(true).rows() / 3));
  CHECK(f.meta.position_unit == "px");
  CHECK(f.meta.fps == 50);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < f.particles.rows(); ++i) {
    if (f.particles.flags[i] & kGradientInvalidMask) continue;
    ++valid;
    // ∂u/∂y = 0.002 /frame = 0.1 /s; ω = ∂u/∂y in image coordinates.
    REQUIRE(f.particles.dudy[i] == Approx(0.1).epsilon(1e-9));
    REQUIRE(f.particles.vorticity[i] == Approx(0.1).epsilon(1e-9));
    REQUIRE(f.particles.exy[i] == Approx(0.05).epsilon(1e-9));
  }
  CHECK(valid > 0.99 * static_cast<double>(f.particles.rows()));
  // Frame 2 against frame 0: simple shear γ = 0.004 → E_xy = γ/2, η = sqrt(γ²/4 + γ⁴/12).
  const double g = 0.004;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < f.particles.rows(); ++i)
    if (f.particles.frame[i] == 2 && !(f.particles.flags[i] & kStrainInvalidMask)) {
      REQUIRE(f.particles.eta[i] == Approx(std::sqrt(g * g / 4 + g * g * g * g / 12)).epsilon(1e-9));
      REQUIRE(std::abs(f.particles.d2min[i]) < 1e-12);
      ++checked;
    }
  CHECK(checked > 1000);
  std::ifstream csv(dir / "fields.csv");
  std::string header;
  std::getline(csv, header);
  CHECK(header ==
        "frame,particle,x,y,u,v,dudx,dudy,dvdx,dvdy,vorticity,exx,eyy,exy,strain_rate_invariant,eta,d2min,"
        "gradient_valid,strain_valid,flags");
}

TEST_CASE("a trackpy CSV without velocities gets them from positions", "[cli][io]") {
  const auto dir = temp_dir("csv");
  write_tracks_csv(sheared_tracks(false), dir / "tracks.csv");
  std::ofstream(dir / "cfg.yaml") << "velocity: {frame_span: 2}\ncamera: {fps: 10}\n";
  const auto r = test::run_cli("kinematics --quiet " + (dir / "tracks.csv").string() + " -c " +
                               (dir / "cfg.yaml").string() + " -o " + (dir / "fields.h5").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const Fields f = read_fields_h5(dir / "fields.h5");
  CHECK(f.meta.fps == 10);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < f.particles.rows(); ++i)
    if (!(f.particles.flags[i] & kGradientInvalidMask)) {
      REQUIRE(f.particles.dudy[i] == Approx(0.02).epsilon(1e-5));  // 0.002 /frame × 10 fps (CSV: 10 digits)
      ++valid;
    }
  CHECK(valid > 1000);
}

TEST_CASE("bad input: clear errors with exit code 2, or flagged rows; no output on error", "[cli][bad-input]") {
  const auto dir = temp_dir("bad");
  SECTION("a CSV missing a column") {
    std::ofstream(dir / "t.csv") << "frame,particle,x\n0,1,2.5\n";
    const auto r = test::run_cli("kinematics " + (dir / "t.csv").string() + " -o " + (dir / "f.h5").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("'y'") || Contains("y"));
    CHECK(!fs::exists(dir / "f.h5"));
  }
  SECTION("a missing file") {
    const auto r = test::run_cli("kinematics " + (dir / "none.h5").string() + " -o " + (dir / "f.h5").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("does not exist"));
  }
  SECTION("an unknown config key names the valid ones") {
    std::ofstream(dir / "cfg.yaml") << "gradients: {methd: delaunay}\n";
    write_tracks_h5(sheared_tracks(true), dir / "t.h5");
    const auto r = test::run_cli("kinematics " + (dir / "t.h5").string() + " -c " + (dir / "cfg.yaml").string() +
                                 " -o " + (dir / "f.h5").string());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains("methd") && Contains("max_edge_d"));
  }
  SECTION("tiny, collinear, duplicate and NaN frames are flagged, the run succeeds") {
    TrackTable t;
    t.push_back(0, 0, 0, 0), t.push_back(0, 1, 15, 0);                              // < 3 particles
    t.push_back(1, 0, 0, 0), t.push_back(1, 1, 15, 15), t.push_back(1, 2, 30, 30);  // collinear
    t.push_back(2, 0, 0, 0), t.push_back(2, 1, 15, 0), t.push_back(2, 2, 7, 13), t.push_back(2, 3, 7, 13);  // dup
    t.push_back(2, 4, 30, 5);
    for (auto& u : t.u) u = 0.1;
    for (auto& v : t.v) v = 0.0;
    t.u[9] = std::nan("");  // NaN velocity
    t.fps = 50, t.pixel_size_mm = 0.06;
    write_tracks_h5(t, dir / "t.h5");
    const auto r = test::run_cli("kinematics --quiet " + (dir / "t.h5").string() + " -o " + (dir / "f.h5").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto f = read_fields_h5(dir / "f.h5");
    for (std::size_t i = 0; i < 5; ++i) CHECK((f.particles.flags[i] & kFlagDegenerateFrame) != 0);
    CHECK((f.particles.flags[9] & kFlagBadInput) != 0);
    CHECK(((f.particles.flags[7] | f.particles.flags[8]) & kFlagDuplicate) != 0);
    for (std::size_t i = 0; i < f.particles.rows(); ++i) {
      if (f.particles.flags[i] & kGradientInvalidMask)
        CHECK(std::isnan(f.particles.dudx[i]));
      else
        CHECK(f.particles.dudx[i] == Approx(0.0).margin(1e-12));  // the triangle left in frame 2 is valid
    }
  }
  SECTION("empty tracks") {
    TrackTable t;
    CHECK_THROWS_WITH(compute_fields(t, read_kinematics_params(ConfigDocument()), {true, 1}), Contains("no rows"));
  }
}

TEST_CASE("an interrupt stops compute_fields with Interrupted", "[cli]") {
  const auto tracks = sheared_tracks(true);
  const auto params = read_kinematics_params(ConfigDocument());
  set_interrupt_requested(true);
  CHECK_THROWS_AS(compute_fields(tracks, params, {true, 2}), Interrupted);
  set_interrupt_requested(false);
  CHECK(compute_fields(tracks, params, {true, 2}).particles.rows() == tracks.rows());
}

TEST_CASE("grainflow kinematics never returns an empty result silently: a warning names the key", "[cli]") {
  const auto dir = temp_dir("warnings");
  write_tracks_h5(sheared_tracks(true), dir / "tracks.h5");
  SECTION("no geometry.punch_bottom_px: no stagnation, vortices or layers, and a warning saying so") {
    const auto r =
        test::run_cli("kinematics --quiet " + (dir / "tracks.h5").string() + " -o " + (dir / "f.h5").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.output, Contains("warning: geometry.punch_bottom_px is not set"));
    // The one-line summary of a successful run.
    CHECK_THAT(r.output, Contains("particle-frames in 3 frames") && Contains("no stagnation analysis") &&
                             Contains(" -> " + (dir / "f.h5").string()));
  }
  SECTION("a frame_span longer than the run: no velocity, a warning naming velocity.frame_span") {
    write_tracks_h5(sheared_tracks(false), dir / "novel.h5");
    std::ofstream(dir / "k.yaml") << "velocity: { frame_span: 15 }\ngeometry: { punch_bottom_px: [300, 0] }\n";
    const auto r = test::run_cli("kinematics --quiet " + (dir / "novel.h5").string() + " -c " +
                                 (dir / "k.yaml").string() + " -o " + (dir / "f2.h5").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.output, Contains("warning: no track is long enough for a velocity over velocity.frame_span = 15"));
    CHECK_THAT(r.output, Contains("0 with gradients"));
  }
  SECTION("a trackpy CSV without a camera block: the assumed pixel size and frame rate are named") {
    const TrackTable t = sheared_tracks(false);
    std::ofstream csv(dir / "t.csv");
    csv << "frame,particle,x,y\n";
    for (std::size_t i = 0; i < t.rows(); ++i)
      csv << t.frame[i] << ',' << t.particle[i] << ',' << t.x[i] << ',' << t.y[i] << '\n';
    csv.close();
    std::ofstream(dir / "v.yaml") << "velocity: { frame_span: 1 }\n";
    const auto r = test::run_cli("kinematics --quiet " + (dir / "t.csv").string() + " -c " + (dir / "v.yaml").string() +
                                 " -o " + (dir / "f3.h5").string());
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.output,
               Contains("warning: '" + (dir / "t.csv").string() + "' is a CSV without a pixel size or frame rate") &&
                   Contains("camera.pixel_size_mm = 0.06") && Contains("camera.fps = 50"));
    std::ofstream(dir / "c.yaml") << "velocity: { frame_span: 1 }\ncamera: { pixel_size_mm: 0.08, fps: 25 }\n";
    const auto quiet = test::run_cli("kinematics --quiet " + (dir / "t.csv").string() + " -c " +
                                     (dir / "c.yaml").string() + " -o " + (dir / "f4.h5").string());
    REQUIRE(quiet.exit_code == 0);
    CHECK(quiet.output.find("is a CSV without") == std::string::npos);
  }
}
