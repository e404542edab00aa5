// SPDX-License-Identifier: MIT
// How readers open HDF5 files (core/src/h5.cpp, open_file_for_reading): as a SWMR reader only when the file can
// have been written in SWMR mode (superblock version 3), and then with a bounded number of metadata read
// attempts, so that a corrupt checksum is refused at once instead of after seconds of libhdf5's retries.
#include <catch2/catch.hpp>

#include <H5Fpublic.h>
#include <H5Ppublic.h>

#include <filesystem>
#include <fstream>

#include "../support/scratch.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/tracks.hpp"

using namespace grainflow;
namespace fs = std::filesystem;

namespace {
/// An HDF5 file holding one small dataset, written with libhdf5's format bounds [low, high] and a user block
/// of `userblock_bytes` (0 or a power of two ≥ 512) before the superblock.
void write_file(const fs::path& path, H5F_libver_t low, H5F_libver_t high, hsize_t userblock_bytes) {
  const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  REQUIRE(H5Pset_userblock(fcpl, userblock_bytes) >= 0);
  REQUIRE(H5Pset_libver_bounds(fapl, low, high) >= 0);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
  REQUIRE(file >= 0);
  const hsize_t n = 4;
  const double values[4] = {1, 2, 3, 4};
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t set = H5Dcreate2(file, "x", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values) >= 0);
  H5Dclose(set), H5Sclose(space), H5Fclose(file), H5Pclose(fapl), H5Pclose(fcpl);
}

unsigned intent_of(const H5::H5File& file) {
  unsigned intent = 0;
  REQUIRE(H5Fget_intent(file.getId(), &intent) >= 0);
  return intent;
}

unsigned read_attempts_of(const H5::H5File& file) {
  const hid_t fapl = H5Fget_access_plist(file.getId());
  unsigned attempts = 0;
  REQUIRE(H5Pget_metadata_read_attempts(fapl, &attempts) >= 0);
  H5Pclose(fapl);
  return attempts;
}
}  // namespace

TEST_CASE("superblock_version reads the version where the format puts the superblock", "[io][h5]") {
  const fs::path dir = test::scratch("h5_open");
  fs::create_directories(dir);
  write_file(dir / "earliest.h5", H5F_LIBVER_EARLIEST, H5F_LIBVER_LATEST, 0);
  write_file(dir / "v18.h5", H5F_LIBVER_V18, H5F_LIBVER_V18, 0);
  write_file(dir / "v110.h5", H5F_LIBVER_V110, H5F_LIBVER_V110, 0);
  write_file(dir / "userblock.h5", H5F_LIBVER_V110, H5F_LIBVER_V110, 2048);
  std::ofstream(dir / "text.h5") << "not an HDF5 file, and long enough to hold a signature\n";
  std::ofstream(dir / "short.h5") << "\x89HDF";

  CHECK(h5::superblock_version(dir / "earliest.h5") == 0);
  CHECK(h5::superblock_version(dir / "v18.h5") == 2);
  CHECK(h5::superblock_version(dir / "v110.h5") == 3);
  CHECK(h5::superblock_version(dir / "userblock.h5") == 3);
  CHECK(h5::superblock_version(dir / "text.h5") == -1);
  CHECK(h5::superblock_version(dir / "short.h5") == -1);
  CHECK(h5::superblock_version(dir / "missing.h5") == -1);

  // grainflow's own tracks.h5 is in the earliest format.
  TrackTable t;
  t.push_back(0, 0, 1.0, 2.0);
  write_tracks_h5(t, dir / "tracks.h5");
  CHECK(h5::superblock_version(dir / "tracks.h5") == 0);
  fs::remove_all(dir);
}

TEST_CASE("only a version-3 file is opened as a SWMR reader, with bounded metadata read attempts", "[io][h5]") {
  const fs::path dir = test::scratch("h5_open_mode");
  fs::create_directories(dir);
  write_file(dir / "earliest.h5", H5F_LIBVER_EARLIEST, H5F_LIBVER_LATEST, 0);
  write_file(dir / "v110.h5", H5F_LIBVER_V110, H5F_LIBVER_V110, 0);
  {
    const H5::H5File plain = h5::open_file_for_reading(dir / "earliest.h5");
    CHECK((intent_of(plain) & H5F_ACC_SWMR_READ) == 0);
    CHECK(read_attempts_of(plain) == 1);  // libhdf5 reads a non-SWMR file's metadata once
    const H5::H5File swmr = h5::open_file_for_reading(dir / "v110.h5");
    CHECK((intent_of(swmr) & H5F_ACC_SWMR_READ) != 0);
    CHECK(read_attempts_of(swmr) == h5::kSwmrReadAttempts);
  }
  fs::remove_all(dir);
}
