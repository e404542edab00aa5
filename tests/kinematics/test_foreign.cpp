// SPDX-License-Identifier: MIT
// Foreign simulations in (core/sim_frames.hpp): LAMMPS/LIGGGHTS `dump custom` text and another code's H5MD, mapped
// by block `foreign`, through kinematics and compare. Known answers: a dump written here from a rigid translation
// plus a simple shear (its gradient), an H5MD file of the same flow, and the committed LIGGGHTS run of
// data_samples/liggghts (in.punch), whose punch moves as a rigid body at 50 mm/s by construction.
#include <catch2/catch.hpp>

#include <H5Cpp.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../support/cli_run.hpp"
#include "grainflow/core/config.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/sim_frames.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/kinematics.hpp"

using namespace grainflow;
namespace fs = std::filesystem;

namespace {

// The flow, SI units as LIGGGHTS writes them: u = U0 + γ̇ y, v = V0, w = 0 (m, m/s).
constexpr double kShearRate = 2.0;  // γ̇, 1/s
constexpr double kU0 = 0.01, kV0 = -0.003;
constexpr double kStep_s = 1e-4;  // the dump's timestep
constexpr int kNx = 20, kNy = 10;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("grainflow_foreign_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

/// Particle i's position (m) at time t: a jittered grid (x ∈ [−9.5, 9.5] mm, y ∈ [−9.5, −0.5] mm, z = 1.5 mm)
/// advected by the flow from t = 0.
void particle(int i, double t, double p[3], double v[3]) {
  const int ix = i % kNx, iy = i / kNx;
  const double x0 = (-9.5 + ix + 0.2 * std::sin(1.7 * i)) * 1e-3, y0 = (-9.5 + iy + 0.2 * std::cos(2.3 * i)) * 1e-3;
  const double y = y0 + kV0 * t;
  // x(t) = x0 + U0 t + γ̇ (y0 t + V0 t²/2), so that dx/dt = U0 + γ̇ y(t).
  p[0] = x0 + kU0 * t + kShearRate * (y0 * t + 0.5 * kV0 * t * t);
  p[1] = y;
  p[2] = 1.5e-3;
  v[0] = kU0 + kShearRate * y;
  v[1] = kV0;
  v[2] = 0;
}

/// The shear flow as a dump: columns in a shuffled order, rows in reverse id order, type 1, radius 0.5 mm.
fs::path write_shear_dump() {
  const fs::path path = scratch("shear.dump");
  std::ofstream out(path);
  out.precision(17);
  for (int k = 0; k < 3; ++k) {
    const long step = 100L * k;
    out << "ITEM: TIMESTEP\n" << step << "\nITEM: NUMBER OF ATOMS\n" << kNx * kNy << "\n";
    out << "ITEM: BOX BOUNDS ff ff pp\n-0.01 0.01\n-0.01 0.0\n0 0.003\n";
    out << "ITEM: ATOMS vy radius id z x vx type y vz\n";
    for (int i = kNx * kNy - 1; i >= 0; --i) {
      double p[3], v[3];
      particle(i, static_cast<double>(step) * kStep_s, p, v);
      out << v[1] << " 0.0005 " << i + 1 << " " << p[2] << " " << p[0] << " " << v[0] << " 1 " << p[1] << " " << v[2]
          << "\n";
    }
  }
  return path;
}

kinematics::KinematicsParams params_from(const std::string& yaml) {
  return kinematics::read_kinematics_params(ConfigDocument::from_string(yaml, "foreign.yaml"));
}

const char* const kShearMap =
    "foreign: {length_unit: m, timestep: 1.0e-4, punch: speed, punch_speed_mm_s: 5, punch_start_y_mm: 1,"
    " punch_start_time_s: 0, punch_width_mm: 4}\n"
    "gradients: {}\n";

}  // namespace

TEST_CASE("a dump is mapped to mm, s and the punch of a constant speed, whatever its column order", "[foreign]") {
  const fs::path dump = write_shear_dump();
  REQUIRE(detect_sim_file(dump) == SimFileKind::lammps_dump);
  const auto params = params_from(std::string(kShearMap));
  const auto sim = open_foreign_sim(dump, params.foreign);
  REQUIRE(sim->frame_count() == 3);
  REQUIRE(sim->info().particle_count == kNx * kNy);
  CHECK(sim->info().box_length_mm == Approx(20).margin(1e-12));
  CHECK(sim->info().box_thickness_mm == Approx(3).margin(1e-12));
  CHECK(sim->info().punch_width_mm == 4);
  CHECK(sim->info().punch_speed_mm_s == 5);
  for (std::size_t k = 0; k < 3; ++k) {
    const SimFrame f = sim->frame(k);
    CHECK(f.step == static_cast<long long>(100 * k));
    CHECK(f.time_s == Approx(1e-2 * static_cast<double>(k)).margin(1e-15));
    CHECK(f.punch_bottom_y_mm == Approx(1 - 5 * f.time_s).margin(1e-12));
    for (int i : {0, 57, 199}) {  // rows were written in reverse: particle i is id i + 1
      double p[3], v[3];
      particle(i, f.time_s, p, v);
      for (int c = 0; c < 3; ++c) {
        CHECK(f.position_mm[3 * i + c] == Approx(p[c] * 1e3).margin(1e-12));
        CHECK(f.velocity_mm_s[3 * i + c] == Approx(v[c] * 1e3).margin(1e-12));
      }
    }
  }
  // origin_mm moves the file's point to (0, 0, 0), the punch's y_p with it.
  const auto shifted = open_foreign_sim(
      dump,
      params_from("foreign: {length_unit: m, timestep: 1.0e-4, punch_speed_mm_s: 5, origin_mm: [1, 2, 0.5]}").foreign);
  double p[3], v[3];
  particle(57, 0, p, v);
  CHECK(shifted->frame(0).position_mm[3 * 57 + 0] == Approx(p[0] * 1e3 - 1).margin(1e-12));
  CHECK(shifted->frame(0).position_mm[3 * 57 + 1] == Approx(p[1] * 1e3 - 2).margin(1e-12));
  CHECK(shifted->frame(0).position_mm[3 * 57 + 2] == Approx(p[2] * 1e3 - 0.5).margin(1e-12));
}

TEST_CASE("kinematics of a dumped rigid translation plus simple shear gives the shear's gradient", "[foreign]") {
  const fs::path dump = write_shear_dump();
  const kinematics::Fields f = kinematics::compute_fields_file(dump, params_from(kShearMap), RunOptions{true, 1});
  const kinematics::FieldsTable& t = f.particles;
  CHECK(f.meta.position_unit == "mm");
  CHECK(f.meta.fps == Approx(100).epsilon(1e-12));  // frames 10 ms apart
  std::size_t valid = 0;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    if ((t.flags[r] & kinematics::kGradientInvalidMask) != 0) continue;
    ++valid;
    INFO("row " << r);
    // u = U0 + γ̇ y (y up, mm/s over mm = 1/s): ∂u/∂y = γ̇, the other three 0, at every particle.
    CHECK(t.dudy[r] == Approx(kShearRate).margin(1e-9));
    CHECK(t.dudx[r] == Approx(0).margin(1e-9));
    CHECK(t.dvdx[r] == Approx(0).margin(1e-9));
    CHECK(t.dvdy[r] == Approx(0).margin(1e-9));
  }
  CHECK(valid > t.rows() / 2);
}

TEST_CASE("an H5MD file of another code (/particles/all, with units) reads like its dump", "[foreign]") {
  const fs::path path = scratch("shear_h5md.h5");
  {
    H5::H5File file(path.string(), H5F_ACC_TRUNC);
    file.createGroup("h5md").close();
    file.createGroup("particles").close();
    H5::Group all = file.createGroup("particles/all");
    const hsize_t frames = 3, n = kNx * kNy;
    std::vector<double> pos(frames * n * 3), vel(frames * n * 3), time(frames), step(frames);
    for (hsize_t k = 0; k < frames; ++k) {
      time[k] = 1e-2 * static_cast<double>(k);
      step[k] = 100.0 * static_cast<double>(k);
      for (hsize_t i = 0; i < n; ++i)
        particle(static_cast<int>(i), time[k], &pos[3 * (k * n + i)], &vel[3 * (k * n + i)]);
    }
    auto element = [&](const char* name, const std::vector<double>& value, const char* unit) {
      H5::Group g = all.createGroup(name);
      const hsize_t dims[3] = {frames, n, 3};
      H5::DataSet v = g.createDataSet("value", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(3, dims));
      v.write(value.data(), H5::PredType::NATIVE_DOUBLE);
      H5::StrType st(H5::PredType::C_S1, std::string(unit).size() + 1);
      v.createAttribute("unit", st, H5::DataSpace(H5S_SCALAR)).write(st, std::string(unit).c_str());
      H5::DataSet t = g.createDataSet("time", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &frames));
      t.write(time.data(), H5::PredType::NATIVE_DOUBLE);
      H5::DataSet s = g.createDataSet("step", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &frames));
      s.write(step.data(), H5::PredType::NATIVE_DOUBLE);
    };
    element("position", pos, "m");
    element("velocity", vel, "m s-1");
    // LAMMPS writes the box edges as a time-dependent element: value (frames, 3).
    H5::Group edges = file.createGroup("particles/all/box").createGroup("edges");
    const hsize_t edims[2] = {frames, 3};
    const std::vector<double> lengths = {0.02, 0.01, 0.003, 0.02, 0.01, 0.003, 0.02, 0.01, 0.003};
    edges.createDataSet("value", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(2, edims))
        .write(lengths.data(), H5::PredType::NATIVE_DOUBLE);
  }
  REQUIRE(detect_sim_file(path) == SimFileKind::foreign_h5md);
  // No length_unit: the file's `unit` attribute (m) is used.
  const auto params =
      params_from("foreign: {punch_speed_mm_s: 5, punch_start_y_mm: 1, punch_width_mm: 4, radius_mm: 0.5}");
  const auto sim = open_foreign_sim(path, params.foreign);
  REQUIRE(sim->frame_count() == 3);
  CHECK(sim->info().box_length_mm == Approx(20).margin(1e-12));
  CHECK(sim->info().box_thickness_mm == Approx(3).margin(1e-12));
  double p[3], v[3];
  particle(57, 0.02, p, v);
  CHECK(sim->frame(2).position_mm[3 * 57] == Approx(p[0] * 1e3).margin(1e-12));
  CHECK(sim->frame(2).velocity_mm_s[3 * 57] == Approx(v[0] * 1e3).margin(1e-12));
  const kinematics::Fields f = kinematics::compute_fields_file(path, params, RunOptions{true, 1});
  for (std::size_t r = 0; r < f.particles.rows(); ++r)
    if ((f.particles.flags[r] & kinematics::kGradientInvalidMask) == 0)
      REQUIRE(f.particles.dudy[r] == Approx(kShearRate).margin(1e-9));
}

TEST_CASE("bad dumps and mappings are errors naming the file, line:column or key", "[foreign]") {
  const fs::path dump = write_shear_dump();
  std::string text;
  {
    std::ifstream in(dump);
    std::ostringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  auto write = [&](const std::string& name, const std::string& body) {
    const fs::path p = scratch(name);
    std::ofstream(p) << body;
    return p;
  };
  const auto params = params_from(kShearMap);
  // A number that is not one, on line 10 (the first atom row), column of its token.
  std::string bad = text;
  const std::size_t row = bad.find('\n', bad.find("ITEM: ATOMS")) + 1;
  bad.replace(row, bad.find(' ', row) - row, "0.0x1");
  const fs::path bad_number = write("bad_number.dump", bad);
  CHECK_THROWS_WITH(open_foreign_sim(bad_number, params.foreign),
                    "'" + bad_number.string() + "':10:1: '0.0x1' is not a finite number (velocity)");
  std::string no_vx = text;
  for (std::size_t at; (at = no_vx.find(" vx ")) != std::string::npos;) no_vx.replace(at, 4, " ux ");
  const fs::path missing = write("no_vx.dump", no_vx);
  CHECK_THROWS_WITH(open_foreign_sim(missing, params.foreign),
                    Catch::Contains("':9:12: the ITEM: ATOMS header has no column 'vx'"));
  const fs::path cut = write("cut.dump", text.substr(0, text.rfind('\n', text.size() / 2) + 1));  // whole lines
  CHECK_THROWS_WITH(open_foreign_sim(cut, params.foreign), Catch::Contains("is it truncated?"));
  CHECK_THROWS_WITH(open_foreign_sim(dump, params_from("foreign: {timestep: 1.0e-4, punch_speed_mm_s: 5}").foreign),
                    Catch::Contains("set foreign.length_unit"));
  CHECK_THROWS_WITH(params_from("foreign: {length_unit: m, punch: type}"), Catch::Contains("punch_type"));
  CHECK_THROWS_WITH(params_from("foreign: {length_unit: furlong}"), Catch::Contains("length_unit"));
  // A foreign file without the block says which block to write.
  CHECK_THROWS_WITH(kinematics::compute_fields_file(dump, params_from("gradients: {}"), RunOptions{true, 1}),
                    Catch::Contains("give a `foreign` block"));
}

namespace {
const fs::path kLiggghts = fs::path(GRAINFLOW_SOURCE_DIR) / "data_samples" / "liggghts";
}

TEST_CASE("the committed LIGGGHTS run maps to its punch by construction", "[foreign][liggghts]") {
  const auto params = kinematics::read_kinematics_params(ConfigDocument::load_file(kLiggghts / "foreign.yaml"));
  const auto sim = open_foreign_sim(kLiggghts / "punch.dump", params.foreign);
  // in.punch: 363 bed spheres (the 60 of the punch leave the grains), a dump every 1000 steps of 10 µs.
  REQUIRE(sim->info().particle_count == 363);
  REQUIRE(sim->frame_count() == 11);
  CHECK(sim->info().box_length_mm == Approx(16).margin(1e-9));
  CHECK(sim->info().box_height_mm == Approx(19).margin(1e-9));
  CHECK(sim->info().box_thickness_mm == Approx(3.9).margin(1e-9));
  // The punch: 5 spheres across at x = −2 … 2 mm, r = 0.5 mm, so 5 mm wide; `fix move linear 0 -0.05 0`
  // from a bottom face at 0.5 mm when dumping starts (step 15000).
  CHECK(sim->info().punch_width_mm == Approx(5).margin(1e-6));
  CHECK(sim->info().punch_speed_mm_s == Approx(50).margin(1e-4));
  for (std::size_t k = 0; k < sim->frame_count(); ++k) {
    const SimFrame f = sim->frame(k);
    CHECK(f.time_s == Approx(0.15 + 0.01 * static_cast<double>(k)).margin(1e-12));
    CHECK(f.punch_bottom_y_mm == Approx(0.5 - 0.5 * static_cast<double>(k)).margin(1e-6));
  }
  for (double r : sim->info().radius_mm) REQUIRE(r == Approx(0.5).margin(1e-12));
}

TEST_CASE("kinematics and compare report on the LIGGGHTS run from the CLI", "[foreign][liggghts]") {
  const fs::path fields = scratch("liggghts_fields.h5"), report = scratch("liggghts_report");
  const std::string map = (kLiggghts / "foreign.yaml").string(), dump = (kLiggghts / "punch.dump").string();
  const auto k = test::run_cli("kinematics '" + dump + "' -c '" + map + "' -o '" + fields.string() + "' --quiet");
  INFO(k.output);
  REQUIRE(k.exit_code == 0);
  const kinematics::Fields f = kinematics::read_fields_h5(fields);
  CHECK(f.has_3d);
  CHECK(f.meta.fps == Approx(100).epsilon(1e-9));
  CHECK(f.meta.punch_speed_mm_s == Approx(50).margin(1e-4));
  CHECK(f.particles.rows() > 0);
  // Compare the run with itself: every difference is zero by construction.
  std::ofstream(scratch("compare.yaml")) << "foreign: {length_unit: m, timestep: 1.0e-5, punch: type, punch_type: 2}\n"
                                            "compare: {ball_diameter_mm: 1.0, min_particles_per_frame: 0.1}\n"
                                            "stagnation: {window_mm: 1.0}\n";
  const auto c = test::run_cli("compare --quiet --experiment '" + dump + "' --simulation '" + dump + "' -c '" +
                               scratch("compare.yaml").string() + "' -o '" + report.string() + "'");
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  CHECK(fs::exists(report / "index.html"));
  CHECK(fs::exists(report / "metrics.json"));
  CHECK_THAT(c.output, Catch::Contains("RMS velocity difference: 0.0000 v_p"));
  CHECK_THAT(c.output, Catch::Contains("mean θ difference (sim − exp): 0.00 deg"));
}

TEST_CASE("the committed dump is what Debian's LIGGGHTS makes of in.punch", "[foreign][liggghts]") {
  if (std::system("command -v liggghts > /dev/null 2>&1") != 0) {
    WARN("liggghts is not installed (Debian: apt-get install liggghts): the regeneration check is skipped");
    return;
  }
  const fs::path dir = scratch("liggghts_run");
  fs::create_directories(dir);
  fs::copy_file(kLiggghts / "in.punch", dir / "in.punch", fs::copy_options::overwrite_existing);
  // About 3 s of CPU on one process (in.punch's header gives the command).
  const std::string cmd = "cd '" + dir.string() + "' && liggghts -in in.punch -log none > liggghts.out 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const std::string made = slurp(dir / "punch.dump"), committed = slurp(kLiggghts / "punch.dump");
  REQUIRE(!made.empty());
  CHECK(made == committed);
}
