// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <H5Cpp.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/nscd/sim_file.hpp"

using namespace grainflow;
using namespace grainflow::nscd;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

fs::path temp_file(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("grainflow_simfile_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

SimInfo make_info(std::size_t n) {
  SimInfo info;
  info.particle_count = n;
  for (std::size_t i = 0; i < n; ++i) info.radius_mm.push_back(0.5 + 0.01 * static_cast<double>(i));
  info.box_length_mm = 60;
  info.box_height_mm = 30;
  info.box_thickness_mm = 3;
  info.punch_width_mm = 15;
  info.punch_height_mm = 20;
  info.punch_thickness_mm = 3;
  info.punch_speed_mm_s = 0.2;
  info.friction = 0.4;
  info.scenario_yaml = "box: {length_mm: 60}  # µ ≈ 0.4\n";
  return info;
}

SimFrame make_frame(std::size_t n, long long step) {
  SimFrame f;
  f.step = step;
  f.time_s = 0.01 * static_cast<double>(step);
  f.punch_bottom_y_mm = -0.2 * f.time_s;
  for (std::size_t i = 0; i < 3 * n; ++i) {
    f.position_mm.push_back(static_cast<double>(step) + 0.001 * static_cast<double>(i));
    f.velocity_mm_s.push_back(-static_cast<double>(i) / (1.0 + static_cast<double>(step)));
  }
  return f;
}

RestartState make_restart(std::size_t n, long long step) {
  RestartState r;
  r.step = step;
  r.time = 0.3 * static_cast<double>(step);
  r.surface_y = 21.75;
  r.position.assign(3 * n, 1.5 + static_cast<double>(step));
  r.velocity.assign(3 * n, -2.0);
  r.angular_velocity.assign(3 * n, 0.25);
  r.orientation.assign(4 * n, 0.5);
  r.punch_centre = {0, 10, 1.5};
  r.punch_velocity = {0, -0.00632, 0};
  // The warm-start cache changes size from frame to frame.
  for (long long k = 0; k < step % 5 + 2; ++k) {
    r.cache_key.push_back((1ull << 62) | static_cast<std::uint64_t>(k));
    for (int c = 0; c < 3; ++c) r.cache_impulse.push_back(0.1 * static_cast<double>(k + c));
  }
  r.rng_state = "12345 6789";
  return r;
}

void write_run(const fs::path& path, std::size_t n, int frames) {
  SimParameters p;
  p.rescale = "paper";
  p.length_per_mm = 1;
  p.time_per_s = 31.645;
  auto w = SimWriter::create(path, make_info(n), p);
  const double force[3] = {0, 1.5, 0};
  for (int k = 0; k < frames; ++k) {
    for (int s = 0; s < 10; ++s)
      w.add_solver_record(
          {k * 10LL + s, 0.001 * (k * 10 + s), 5 + s, 1e-5, true, 40, 30, 1e-4, 2.5, 0.01, 0.02 + 0.001 * s});
    w.write_frame(make_frame(n, 10LL * (k + 1)), force, make_restart(n, 10LL * (k + 1)));
  }
}

}  // namespace

TEST_CASE("sim.h5 round trip through SimReader", "[sim_file]") {
  const fs::path path = temp_file("round.h5");
  const std::size_t n = 7;
  write_run(path, n, 4);
  SimReader reader(path);
  REQUIRE(reader.frame_count() == 4);
  const SimInfo& info = reader.info();
  CHECK(info.particle_count == n);
  CHECK(info.radius_mm == make_info(n).radius_mm);
  CHECK(info.box_length_mm == 60);
  CHECK(info.box_height_mm == 30);
  CHECK(info.box_thickness_mm == 3);
  CHECK(info.punch_width_mm == 15);
  CHECK(info.punch_height_mm == 20);
  CHECK(info.punch_thickness_mm == 3);
  CHECK(info.punch_speed_mm_s == 0.2);
  CHECK(info.friction == 0.4);
  CHECK(info.scenario_yaml == make_info(n).scenario_yaml);  // UTF-8 survives
  for (std::size_t k = 0; k < 4; ++k) {
    const SimFrame f = reader.frame(k);
    const SimFrame e = make_frame(n, 10LL * static_cast<long long>(k + 1));
    CHECK(f.step == e.step);
    CHECK(f.time_s == e.time_s);
    CHECK(f.punch_bottom_y_mm == e.punch_bottom_y_mm);
    CHECK(f.position_mm == e.position_mm);
    CHECK(f.velocity_mm_s == e.velocity_mm_s);
  }
  REQUIRE_THROWS_WITH(reader.frame(4), Contains("frame 4 does not exist") && Contains("it has 4 frames"));

  const auto records = read_solver_records(path);
  REQUIRE(records.size() == 40);
  CHECK(records[13].step == 13);
  CHECK(records[13].iterations == 8);
  CHECK(records[13].converged);
  CHECK(records[13].active_contacts == 30);

  const RestartState r = read_restart_state(path);
  const RestartState e = make_restart(n, 40);
  CHECK(r.step == 40);
  CHECK(r.frame_count == 4);
  CHECK(r.solver_rows == 40);
  CHECK(r.time == e.time);
  CHECK(r.surface_y == 21.75);
  CHECK(r.position == e.position);
  CHECK(r.orientation == e.orientation);
  CHECK(r.angular_velocity == e.angular_velocity);
  CHECK(r.punch_velocity == e.punch_velocity);
  CHECK(r.cache_key == e.cache_key);
  CHECK(r.cache_impulse == e.cache_impulse);
  CHECK(r.rng_state == e.rng_state);
}

TEST_CASE("sim.h5 follows the H5MD layout MDAnalysis reads", "[sim_file]") {
  const fs::path path = temp_file("layout.h5");
  write_run(path, 5, 3);
  H5::H5File f = h5::open_read(path);
  H5::Group h5md = f.openGroup("h5md");
  int version[2] = {0, 0};
  h5md.openAttribute("version").read(H5::PredType::NATIVE_INT, version);
  CHECK(version[0] == 1);
  CHECK(version[1] == 1);
  // A real author (H5MD): the user running it when the scenario names none, never the program.
  const std::string author = h5::read_string_attribute(f.openGroup("h5md/author"), "name");
  CHECK(author == resolve_author(""));
  CHECK(author != "grainflow");
  CHECK(resolve_author("Ada Lovelace") == "Ada Lovelace");
  CHECK(h5::read_string_attribute(f.openGroup("h5md/creator"), "name") == "grainflow simulate");
  H5::DataSet value = f.openDataSet("particles/grains/position/value");
  hsize_t dims[3], maxdims[3];
  value.getSpace().getSimpleExtentDims(dims, maxdims);
  CHECK(dims[0] == 3);
  CHECK(dims[1] == 5);
  CHECK(dims[2] == 3);
  CHECK(maxdims[0] == H5S_UNLIMITED);  // extendable
  CHECK(maxdims[1] == 5);              // fixed particle count
  CHECK(value.getCreatePlist().getLayout() == H5D_CHUNKED);
  // H5MD units module: every element's value and time state their unit, as fixed-length strings (H5MD 1.1).
  for (auto [ds, unit] : {std::pair{"particles/grains/position/value", "mm"},
                          {"particles/grains/position/time", "s"},
                          {"particles/grains/velocity/value", "mm s-1"},
                          {"observables/punch_bottom_y/value", "mm"},
                          {"observables/punch_force/value", "N"},
                          {"particles/grains/radius", "mm"},
                          {"particles/grains/box/edges/value", "mm"},
                          {"observables/dt/value", "s"}}) {
    INFO(ds);
    H5::DataSet d = f.openDataSet(ds);
    CHECK(h5::read_string_attribute(d, "unit") == unit);
    CHECK_FALSE(d.openAttribute("unit").getStrType().isVariableStr());
  }
  // The scenario is a fixed-length string too, marked UTF-8 since this one holds µ and ≈.
  H5::Attribute scenario = f.openGroup("parameters").openAttribute("scenario");
  H5::StrType type = scenario.getStrType();
  CHECK_FALSE(type.isVariableStr());
  CHECK(type.getCset() == H5T_CSET_UTF8);
  CHECK(h5::read_string_attribute(f.openGroup("parameters"), "scenario") == make_info(5).scenario_yaml);
  CHECK_THAT(h5::read_string_attribute(f.openGroup("parameters"), "units"), Contains("position: mm"));
}

TEST_CASE("a run stopped after k frames leaves k complete frames; restart continues after them", "[sim_file]") {
  const fs::path path = temp_file("stopped.h5");
  const std::size_t n = 4;
  write_run(path, n, 3);
  // Simulate a stop after the frame datasets but before the restart record of a 4th frame: append to the
  // frame data directly, so that the file has one frame more than its restart state.
  {
    H5::H5File f(path.string(), H5F_ACC_RDWR);
    H5::DataSet v = f.openDataSet("particles/grains/position/value");
    hsize_t dims[3] = {4, n, 3};
    v.extend(dims);
  }
  {
    SimReader reader(path);
    CHECK(reader.frame_count() == 3);  // only frames complete in every dataset count
  }
  RestartState state;
  auto w = SimWriter::open_for_restart(path, state);
  CHECK(state.step == 30);
  CHECK(state.frame_count == 3);
  CHECK(w.frame_count() == 3);
  const double force[3] = {0, 0, 0};
  w.write_frame(make_frame(n, 40), force, make_restart(n, 40));
  w.flush();
  SimReader reader(path);
  REQUIRE(reader.frame_count() == 4);
  CHECK(reader.frame(3).position_mm == make_frame(n, 40).position_mm);
  CHECK(reader.frame(2).position_mm == make_frame(n, 30).position_mm);
  CHECK(read_restart_state(path).step == 40);
}

TEST_CASE("per-step CPU times round trip; a file from before the CPU column reads as NaN and gets it on restart",
          "[sim_file]") {
  const fs::path path = temp_file("cpu.h5");
  write_run(path, 3, 2);
  auto rows = read_solver_records(path);
  REQUIRE(rows.size() == 20);
  for (int i = 0; i < 20; ++i) CHECK(rows[i].cpu_s == 0.02 + 0.001 * (i % 10));
  {  // the file as an earlier version wrote it: no /solver/cpu_s
    H5::H5File f(path.string(), H5F_ACC_RDWR);
    f.unlink("solver/cpu_s");
  }
  rows = read_solver_records(path);
  REQUIRE(rows.size() == 20);
  CHECK(std::isnan(rows[5].cpu_s));
  CHECK(rows[5].wall_s == 0.01);
  RestartState state;
  auto w = SimWriter::open_for_restart(path, state);
  w.add_solver_record({21, 0.021, 7, 1e-5, true, 40, 30, 1e-4, 2.5, 0.01, 0.5});
  const double force[3] = {0, 0, 0};
  w.write_frame(make_frame(3, 30), force, make_restart(3, 30));
  w.close();
  rows = read_solver_records(path);
  REQUIRE(rows.size() == 21);
  CHECK(std::isnan(rows[19].cpu_s));  // not recorded then
  CHECK(rows[20].cpu_s == 0.5);
  CHECK(rows[20].step == 21);
}

TEST_CASE("bad sim.h5 input is reported naming the file", "[sim_file]") {
  REQUIRE_THROWS_WITH(SimReader("/nonexistent/sim.h5"), Contains("/nonexistent/sim.h5") && Contains("does not exist"));
  const fs::path text = temp_file("not_h5.h5");
  {
    std::FILE* f = std::fopen(text.c_str(), "w");
    std::fputs("hello", f);
    std::fclose(f);
  }
  REQUIRE_THROWS_AS(SimReader(text), InputError);
  REQUIRE_THROWS_WITH(SimReader(text), Contains("not an HDF5 file"));
  const fs::path other = temp_file("other.h5");
  {
    H5::H5File f(other.string(), H5F_ACC_TRUNC);
    f.createGroup("tracks");
  }
  REQUIRE_THROWS_WITH(SimReader(other), Contains("is not a grainflow sim.h5"));
  RestartState s;
  REQUIRE_THROWS_WITH(SimWriter::open_for_restart(other, s), Contains("has no restart state"));
}

namespace {
/// Superblock version of `path` (3: the HDF5 1.10 format SWMR needs; 0: the default, earliest format).
unsigned superblock_version(const fs::path& path) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
  REQUIRE(f >= 0);
  H5F_info2_t info{};
  REQUIRE(H5Fget_info2(f, &info) >= 0);
  H5Fclose(f);
  return info.super.version;
}

/// `from` rewritten as grainflow wrote it before SWMR: the earliest file format (superblock 0, which cannot
/// switch to SWMR) and /restart/rng_state a variable-length string attribute instead of a byte dataset.
void write_pre_swmr_copy(const fs::path& from, const fs::path& to, const std::string& rng_state) {
  const hid_t src = H5Fopen(from.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dst = H5Fcreate(to.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE((src >= 0 && dst >= 0));
  for (const char* g : {"h5md", "particles", "observables", "solver", "parameters", "restart"})
    REQUIRE(H5Ocopy(src, g, dst, g, H5P_DEFAULT, H5P_DEFAULT) >= 0);
  H5Fclose(src);
  H5Fclose(dst);
  H5::H5File f(to.string(), H5F_ACC_RDWR);
  H5::Group restart = f.openGroup("restart");
  restart.unlink("rng_state");
  h5::write_string_attribute(restart, "rng_state", rng_state);
}
}  // namespace

TEST_CASE("sim.h5 is in the SWMR-capable format; a file from before SWMR reads and continues in its own format",
          "[sim_file][swmr]") {
  const fs::path path = temp_file("swmr.h5"), old = temp_file("pre_swmr.h5");
  const std::size_t n = 3;
  write_run(path, n, 2);
  CHECK(superblock_version(path) == 3);
  CHECK(read_restart_state(path).rng_state == "12345 6789");

  write_pre_swmr_copy(path, old, "old generator state");
  REQUIRE(superblock_version(old) == 0);
  {
    const RestartState before = read_restart_state(old);  // the attribute form
    CHECK(before.rng_state == "old generator state");
    CHECK(before.step == 20);
    CHECK(SimReader(old).frame_count() == 2);
  }
  RestartState state;
  auto w = SimWriter::open_for_restart(old, state);
  CHECK(state.rng_state == "old generator state");
  const double force[3] = {0, 0, 0};
  RestartState next = make_restart(n, 30);
  next.rng_state = "a new state, longer than the last one";
  w.write_frame(make_frame(n, 30), force, next);
  w.close();
  CHECK(superblock_version(old) == 0);
  const SimReader reader(old);
  REQUIRE(reader.frame_count() == 3);
  CHECK(reader.frame(2).position_mm == make_frame(n, 30).position_mm);
  const RestartState after = read_restart_state(old);  // now the dataset form
  CHECK(after.rng_state == "a new state, longer than the last one");
  CHECK(after.step == 30);
}

TEST_CASE("a new sim.h5 has no restart state until its first frame", "[sim_file][swmr]") {
  const fs::path path = temp_file("empty.h5");
  {
    auto w = SimWriter::create(path, make_info(3), SimParameters{});
    w.close();
  }
  CHECK_THROWS_WITH(read_restart_state(path), Contains("has no restart state"));
  CHECK(SimReader(path).frame_count() == 0);
}
