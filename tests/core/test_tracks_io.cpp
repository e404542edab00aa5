// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <H5Dpublic.h>
#include <H5Fpublic.h>
#include <H5Ppublic.h>
#include <H5Zpublic.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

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

TEST_CASE("large tracks.h5 columns are shuffled and deflated chunk by chunk and read back bit for bit", "[io]") {
  // 3 full chunks of 65,536 rows and a partial one: the edge chunk is stored padded, as libhdf5 does.
  const std::size_t rows = 3 * 65536 + 12345;
  TrackTable t;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(0, 2000);
  for (std::size_t i = 0; i < rows; ++i)
    t.push_back(static_cast<long long>(i / 5800), static_cast<long long>(i % 5800), pos(rng), pos(rng));
  t.mass.resize(rows);
  for (std::size_t i = 0; i < rows; ++i)
    t.mass[i] = i % 97 == 0 ? std::nan("") : 4 + 1e-3 * static_cast<double>(i % 1000);
  t.u.assign(rows, 0.0);
  t.u[rows - 1] = -1.5;
  t.pixel_size_mm = 0.06;
  t.fps = 50;
  t.sort();
  const fs::path d = temp_dir("deflate");
  write_tracks_h5(t, d / "big.h5");
  const TrackTable back = read_tracks_h5(d / "big.h5");  // through libhdf5's own shuffle and deflate filters
  REQUIRE(back.rows() == rows);
  CHECK(std::memcmp(back.x.data(), t.x.data(), rows * sizeof(double)) == 0);
  CHECK(std::memcmp(back.y.data(), t.y.data(), rows * sizeof(double)) == 0);
  CHECK(back.frame == t.frame);
  CHECK(back.particle == t.particle);
  CHECK(std::memcmp(back.mass.data(), t.mass.data(), rows * sizeof(double)) == 0);  // NaNs bit for bit
  CHECK(back.u[rows - 1] == -1.5);

  // The standard filters are declared (so h5py and MATLAB read the file), and the chunks are compressed.
  const hid_t f = H5Fopen((d / "big.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  for (const char* name : {"tracks/frame", "tracks/x", "tracks/mass"}) {
    const hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
    REQUIRE(ds >= 0);
    const hid_t dcpl = H5Dget_create_plist(ds);
    REQUIRE(H5Pget_nfilters(dcpl) == 2);
    unsigned flags = 0, values[4] = {};
    std::size_t n = 4;
    CHECK(H5Pget_filter2(dcpl, 0, &flags, &n, values, 0, nullptr, nullptr) == H5Z_FILTER_SHUFFLE);
    n = 4;
    CHECK(H5Pget_filter2(dcpl, 1, &flags, &n, values, 0, nullptr, nullptr) == H5Z_FILTER_DEFLATE);
    const double stored = static_cast<double>(H5Dget_storage_size(ds)), raw = 8.0 * rows;
    INFO(name << ": " << stored << " bytes stored of " << raw);
    CHECK(stored < (std::strcmp(name, "tracks/x") == 0 ? 0.9 : 0.2) * raw);  // random doubles compress little
    H5Pclose(dcpl);
    H5Dclose(ds);
  }
  H5Fclose(f);
  fs::remove_all(d);
}
