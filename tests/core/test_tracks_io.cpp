// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/text.hpp"
#include "grainflow/core/tracks.hpp"

using namespace grainflow;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {
fs::path temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("grainflow_core_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TrackTable sample_table() {
  TrackTable t;
  t.push_back(1, 7, 10.25, 20.5);
  t.push_back(0, 3, 1.5, 2.5);
  t.push_back(0, -1, 4.0, 5.0);
  t.mass = {1, 2, 3};
  t.u = {0.5, std::nan(""), 0.25};
  t.pixel_size_mm = 0.05;
  t.fps = 30;
  t.punch_speed_mm_s = 0.2;
  t.config = "camera: {fps: 30}\n";
  t.sort();
  return t;
}
}  // namespace

TEST_CASE("tracks.h5 round trip keeps every column and attribute", "[io]") {
  auto dir = temp_dir("h5");
  auto t = sample_table();
  REQUIRE(t.frame == std::vector<long long>{0, 0, 1});
  REQUIRE(t.particle == std::vector<long long>{-1, 3, 7});
  write_tracks_h5(t, dir / "tracks.h5");
  auto r = read_tracks_h5(dir / "tracks.h5");
  CHECK(r.frame == t.frame);
  CHECK(r.particle == t.particle);
  CHECK(r.x == t.x);
  CHECK(r.mass == t.mass);
  CHECK(std::isnan(r.u[1]));
  CHECK(r.u[0] == 0.25);
  CHECK(r.pixel_size_mm == 0.05);
  CHECK(r.fps == 30);
  CHECK(r.config == t.config);
  // No temporary sibling left behind.
  int entries = 0;
  for (auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file();
  CHECK(entries == 1);
}

TEST_CASE("CSV round trip uses trackpy's column names", "[io]") {
  auto dir = temp_dir("csv");
  auto t = sample_table();
  write_tracks_csv(t, dir / "t.csv");
  std::ifstream f(dir / "t.csv");
  std::string header;
  std::getline(f, header);
  CHECK(header == "frame,particle,x,y,mass,size,ecc,signal,raw_mass,ep,u,v");
  auto r = read_tracks_csv(dir / "t.csv");
  CHECK(r.x == t.x);
  CHECK(r.particle == t.particle);
  CHECK(std::isnan(r.u[1]));
}

TEST_CASE("a CSV missing a column is a clear error", "[io]") {
  auto dir = temp_dir("csvbad");
  {
    std::ofstream f(dir / "bad.csv");
    f << "frame,particle,x\n0,1,2.0\n";
  }
  REQUIRE_THROWS_AS(read_tracks_csv(dir / "bad.csv"), InputError);
  REQUIRE_THROWS_WITH(read_tracks_csv(dir / "bad.csv"), Contains("has no column 'y'"));
  {
    std::ofstream f(dir / "bad2.csv");
    f << "frame,particle,x,y\n0,1,2.0,abc\n";
  }
  REQUIRE_THROWS_WITH(read_tracks_csv(dir / "bad2.csv"), Contains("line 2, column 'y'"));
}

TEST_CASE("reading a file that is not tracks.h5 names the file", "[io]") {
  auto dir = temp_dir("h5bad");
  {
    std::ofstream f(dir / "x.h5");
    f << "not hdf5";
  }
  REQUIRE_THROWS_WITH(read_tracks_h5(dir / "x.h5"), Contains("x.h5' is not an HDF5 file"));
  REQUIRE_THROWS_WITH(read_tracks_h5(dir / "missing.h5"), Contains("missing.h5' does not exist"));
}

TEST_CASE("an unwritable output path fails before any work and leaves nothing", "[io]") {
  REQUIRE_THROWS_WITH(AtomicOutput("/nonexistent_dir/out.h5"), Contains("does not exist"));
  auto dir = temp_dir("atomic");
  {
    AtomicOutput out(dir / "a.txt");
    std::ofstream(out.temp_path()) << "partial";
    // destroyed without commit: as if interrupted
  }
  CHECK(fs::is_empty(dir));
}

TEST_CASE("natural sort orders frame numbers numerically", "[text]") {
  CHECK(natural_less("frame2.png", "frame10.png"));
  CHECK_FALSE(natural_less("frame10.png", "frame2.png"));
  CHECK(natural_less("a", "b"));
  CHECK(natural_less("img_009", "img_010"));
}
