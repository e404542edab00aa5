// SPDX-License-Identifier: MIT
// Crafted HDF5 files (fuzz findings) through the readers of several modules at once: tracks.h5 (core), fields.h5
// (kinematics), sim.h5 (nscd), and the CLI. Here, not in tests/core, because they link those modules.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "../support/cli_run.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/sim_file.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "synthetic_sim.hpp"

using namespace grainflow;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {
const fs::path kUseAfterFree = fs::path(GRAINFLOW_SOURCE_DIR) / "tests/data/fuzz/fields_h5/h5c_heap_use_after_free.h5";
}  // namespace

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GRAINFLOW_TEST_ASAN 1
#endif
#endif

TEST_CASE("fuzz finding: a heap overflow inside libhdf5's variable-length read stays in the validation worker",
          "[safety][crafted][fuzz]") {
  // Found by fuzz_fields_h5: a crossed-over global heap makes H5Aread (H5T__conv_vlen) memcpy 1 MiB between
  // two 4 kB blocks while it reads the `source` attribute. The whole read is probed first in the validation
  // worker (core/src/validation_worker.cpp), so the overflow corrupts only the worker's copy of the heap. Under
  // ASan the worker stops at the overflow and the reader reports an InputError naming the file; a release
  // worker may survive it and answer whatever it read. Either way this process is untouched (ASan would stop
  // it otherwise).
  const fs::path input = fs::path(GRAINFLOW_SOURCE_DIR) / "tests/data/fuzz/fields_h5/vlen_attribute_heap_overflow.h5";
  bool input_error = false;
  try {
    (void)kinematics::read_fields_h5(input);
  } catch (const InputError& e) {
    input_error = true;
    CHECK_THAT(e.what(), Contains(input.filename().string()));
#ifdef GRAINFLOW_TEST_ASAN
    CHECK_THAT(e.what(), Contains("libhdf5 fails on it") && Contains("AddressSanitizer"));
#endif
  }
#ifdef GRAINFLOW_TEST_ASAN
  CHECK(input_error);
#else
  (void)input_error;
#endif
}

TEST_CASE("fuzz finding: the file on which libhdf5 used freed memory is an InputError through every reader",
          "[safety][crafted][fuzz][worker]") {
  // Found by a 20 s fuzz_fields_h5 run (fresh-clone .ci/run, 2026-12-18): read_fields_h5 made libhdf5 1.10
  // copy from a metadata-cache entry it had freed (H5C_protect, H5MM_xfree), in grainflow's own process.
  // Today the probe meets a heap-buffer-overflow in H5O__msg_iterate_real (H5Aexists of `source`) first. In
  // the validation worker either ends the worker, not this process; under ASan this process would be
  // stopped by its report otherwise, so the test fails if any reader touches the file in-process.
  const std::string name = kUseAfterFree.filename().string();
  CHECK_THROWS_WITH(kinematics::read_fields_h5(kUseAfterFree), Contains(name));
  CHECK_THROWS_WITH(read_tracks_h5(kUseAfterFree), Contains(name));
  CHECK_THROWS_WITH(SimReader(kUseAfterFree), Contains(name));
  CHECK_THROWS_WITH(read_restart_state(kUseAfterFree), Contains(name));
  CHECK_THROWS_WITH(read_solver_records(kUseAfterFree), Contains(name));
  bool sim = true;
  try {
    sim = kinematics::is_sim_h5(kUseAfterFree);
  } catch (const InputError& e) {
    sim = false;
    CHECK_THAT(e.what(), Contains(name));
  }
  CHECK_FALSE(sim);

  // Through the CLI: exit 2, the file named, nothing written.
  const fs::path dir = fs::temp_directory_path() / ("grainflow_worker_cli_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const std::string cmd : {"kinematics", "render"}) {
    const auto r =
        test::run_cli(cmd + " '" + kUseAfterFree.string() + "' -o '" + (dir / "out").string() + "' --quiet", 120);
    INFO(cmd << ": " << r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(name));
    CHECK_FALSE(fs::exists(dir / "out"));
  }
  fs::remove_all(dir);
}

TEST_CASE("a sim.h5 whose metadata checksum is wrong is refused at once, not after libhdf5's SWMR retries",
          "[safety][crafted][swmr]") {
  // sim.h5 has a version-3 superblock (SWMR) and is read as a SWMR reader; libhdf5 then reads a block whose
  // checksum fails again and again, sleeping 1 ns, 2 ns, 4 ns, ... in between. With its default of 100
  // attempts one corrupt object header cost the whole probe's wall bound (15 s) and came out as "libhdf5 loops
  // on it"; core bounds the attempts (h5::kSwmrReadAttempts).
  const fs::path dir = test::pipeline_scratch("swmr_checksum");
  fs::create_directories(dir);
  test::SyntheticRun run;
  run.position = {{0, -1, 1, 2, -1, 1}, {0, -1.5, 1, 2, -1.5, 1}};
  run.velocity = {{0, 0, 0, 0, 0, 0}, {0, -1, 0, 0, -1, 0}};
  run.punch_y_mm = {0, -0.1};
  const fs::path good = dir / "sim.h5", bad = dir / "bad.h5";
  test::write_synthetic_sim(run, good);
  REQUIRE(SimReader(good).frame_count() == 2);

  // Flip one byte inside the first object header (the root group's), after its "OHDR" signature.
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto at = bytes.find("OHDR");
  REQUIRE(at != std::string::npos);
  bytes[at + 12] = static_cast<char>(bytes[at + 12] ^ 0x5a);
  std::ofstream(bad, std::ios::binary) << bytes;

  const auto start = std::chrono::steady_clock::now();
  try {
    SimReader reader(bad);
    FAIL("the corrupt file was read");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Contains("bad.h5"));
    CHECK_THAT(e.what(), !Contains("loops on it"));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO("refused in " << seconds << " s");
  // Measured on this file: with libhdf5's 100 attempts the probe gave no answer within its 16 s wall bound
  // ("loops on it"); with 20 the whole case takes 0.17 s. 3 s is loose for a loaded machine.
  CHECK(seconds < 3.0);

  const auto r = test::run_cli("kinematics '" + bad.string() + "' -o '" + (dir / "out").string() + "' --quiet", 120);
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("bad.h5") && !Contains("loops on it"));
  CHECK_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}
