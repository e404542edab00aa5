// SPDX-License-Identifier: MIT
// The validation worker (core/src/validation_worker.cpp): every reader of an HDF5 file has it probed in a
// separate process first, so that libhdf5's own faults on a crafted file become InputErrors (issue 12).
#include <catch2/catch.hpp>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../support/cli_run.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/tracks.hpp"

using namespace grainflow;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {

const fs::path kGoodTracks = fs::path(GRAINFLOW_SOURCE_DIR) / "fuzz/corpus/tracks_h5/small.h5";
const fs::path kUseAfterFree = fs::path(GRAINFLOW_SOURCE_DIR) / "tests/data/fuzz/fields_h5/h5c_heap_use_after_free.h5";

// Probes that stand for libhdf5 faulting or looping on a file (the real inputs below need ASan to fault).
void crashing_probe(const std::string&) { std::raise(SIGSEGV); }
void looping_probe(const std::string&) {
  for (volatile unsigned long i = 0;; i = i + 1) {
  }
}
void rejecting_probe(const std::string& path) { throw InputError("'" + path + "' is refused by our own check"); }
/// Goes through one of libhdf5's error paths (opening a file that is not HDF5), then refuses the file.
void libhdf5_error_probe(const std::string& path) {
  h5::silence_errors();
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f >= 0) H5Fclose(f);
  throw InputError("'" + path + "' is not HDF5");
}

/// Kills the zygote that forked this worker, then waits to die with it.
void zygote_killing_probe(const std::string&) {
  ::kill(::getppid(), SIGKILL);
  for (;;) ::pause();
}

/// Waits until `pid` has ended (a zombie until the library reaps it, which it does on its next request).
bool wait_until_dead(int pid) {
  for (int i = 0; i < 500; ++i) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string s;
    std::getline(stat, s);
    const auto close = s.rfind(')');
    if (!stat || close == std::string::npos || s.substr(close + 2, 1) == "Z") return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

/// The parent process id of `pid` (field 4 of /proc/<pid>/stat), 0 if it cannot be read.
int parent_of(int pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  std::getline(stat, s);
  const auto close = s.rfind(')');
  if (!stat || close == std::string::npos) return 0;
  std::istringstream rest(s.substr(close + 2));
  std::string state;
  int ppid = 0;
  rest >> state >> ppid;
  return ppid;
}

fs::path text_file(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("grainflow_worker_" + std::to_string(getpid()) + "_" + name);
  std::ofstream(p) << "not an HDF5 file\n";
  return p;
}

}  // namespace

TEST_CASE("a probe that crashes the validation worker is an InputError naming the file; the next file reads",
          "[safety][worker]") {
  (void)read_tracks_h5(kGoodTracks);
  const int before = h5::validation_worker_pid();
  REQUIRE(before > 0);
  CHECK_THROWS_WITH(h5::validate_in_worker(kGoodTracks, crashing_probe, "grainflow track"),
                    Contains(kGoodTracks.string()) && Contains("libhdf5 fails on it") && Contains("signal 11") &&
                        Contains("rewrite it with grainflow track"));
  const TrackTable t = read_tracks_h5(kGoodTracks);
  CHECK(t.rows() > 0);
  const int after = h5::validation_worker_pid();
  CHECK(after > 0);
  CHECK(after != before);  // the crashed worker was replaced
}

TEST_CASE("a probe that loops is stopped by its CPU-time bound and is an InputError", "[safety][worker]") {
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(h5::validate_in_worker(kGoodTracks, looping_probe, "grainflow track"),
                    Contains(kGoodTracks.string()) && Contains("libhdf5 loops on it") && Contains("CPU time"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(seconds < 15);  // 0.25 s of CPU, on a loaded machine a few seconds of wall time
  CHECK(read_tracks_h5(kGoodTracks).rows() > 0);

  h5::set_validation_policy({.probe_cpu_s = 0.05});  // a fuzz harness's bound: the message says it
  CHECK_THROWS_WITH(h5::validate_in_worker(kGoodTracks, looping_probe, "grainflow track"),
                    Contains("libhdf5 loops on it") && Contains("it may use 0.05 s"));
  h5::set_validation_policy({});
  CHECK_THROWS_WITH(h5::validate_in_worker(kGoodTracks, looping_probe, "grainflow track"),
                    Contains("it may use 0.2"));  // 0.25 s and 1 s per 4 MiB of this small file
  CHECK_THROWS_AS(h5::set_validation_policy({.probe_cpu_s = -1}), std::invalid_argument);
}

TEST_CASE("a validation worker killed from outside is forked again and the next good file reads", "[safety][worker]") {
  (void)read_tracks_h5(kGoodTracks);
  const int pid = h5::validation_worker_pid();
  REQUIRE(pid > 0);
  REQUIRE(::kill(pid, SIGKILL) == 0);
  REQUIRE(wait_until_dead(pid));
  const TrackTable t = read_tracks_h5(kGoodTracks);
  CHECK(t.rows() > 0);
  CHECK_THAT(t.config, Contains("pixel_size_mm"));  // a variable-length string attribute, read in-process now
  CHECK(h5::validation_worker_pid() != pid);
}

TEST_CASE("the worker stays after our own refusal; after libhdf5's error paths its next OK is asked again",
          "[safety][worker]") {
  (void)read_tracks_h5(kGoodTracks);
  const int first = h5::validation_worker_pid();
  const fs::path text = text_file("refused.txt");
  CHECK_THROWS_WITH(h5::validate_in_worker(text, rejecting_probe, "grainflow track"), Contains("our own check"));
  CHECK(h5::validation_worker_pid() == first);  // no libhdf5 error: the same worker answers on
  (void)read_tracks_h5(kGoodTracks);
  CHECK(h5::validation_worker_pid() == first);

  CHECK_THROWS_WITH(h5::validate_in_worker(text, libhdf5_error_probe, "grainflow track"), Contains("is not HDF5"));
  CHECK(h5::validation_worker_pid() == first);  // a rejection stands, from the same worker
  (void)read_tracks_h5(kGoodTracks);            // an OK from it is not trusted: a fresh worker confirms it
  const int confirmed = h5::validation_worker_pid();
  CHECK(confirmed != first);
  (void)read_tracks_h5(kGoodTracks);  // and the fresh one, clean, stays
  CHECK(h5::validation_worker_pid() == confirmed);
  fs::remove(text);
}

TEST_CASE("workers are forked by one zygote, not by this process; a zygote killed from outside is replaced",
          "[safety][worker]") {
  (void)read_tracks_h5(kGoodTracks);
  const int worker = h5::validation_worker_pid();
  REQUIRE(worker > 0);
  const int zygote = parent_of(worker);
  CHECK(zygote > 0);
  CHECK(zygote != ::getpid());
  CHECK(parent_of(zygote) == ::getpid());

  const fs::path text = text_file("zygote.txt");  // a libhdf5 error, then an OK: a fresh worker confirms it
  CHECK_THROWS(h5::validate_in_worker(text, libhdf5_error_probe, "grainflow track"));
  (void)read_tracks_h5(kGoodTracks);
  const int fresh = h5::validation_worker_pid();
  CHECK(fresh != worker);
  CHECK(parent_of(fresh) == zygote);  // the same zygote forked it

  REQUIRE(::kill(zygote, SIGKILL) == 0);  // its workers die with it
  REQUIRE(wait_until_dead(fresh));
  const TrackTable t = read_tracks_h5(kGoodTracks);
  CHECK(t.rows() > 0);
  const int after = h5::validation_worker_pid();
  CHECK(after != fresh);
  CHECK(parent_of(after) != zygote);
  CHECK(parent_of(parent_of(after)) == ::getpid());

  CHECK_THROWS_WITH(h5::validate_in_worker(kGoodTracks, crashing_probe, "grainflow track"),
                    Contains("signal 11"));  // the zygote reports how its worker died
  fs::remove(text);
}

TEST_CASE("a worker whose zygote dies with it is reported as such, and the next file reads", "[safety][worker]") {
  (void)read_tracks_h5(kGoodTracks);
  // Nobody is left to tell how the worker ended: the message says so instead of a made-up status.
  CHECK_THROWS_WITH(h5::validate_in_worker(kGoodTracks, zygote_killing_probe, "grainflow track"),
                    Contains("small.h5") && Contains("the validation zygote that forked it") && !Contains("status 0"));
  const TrackTable t = read_tracks_h5(kGoodTracks);
  CHECK(t.rows() > 0);
}
