// SPDX-License-Identifier: MIT
// A running simulation can be watched (issue 13, point 6): `grainflow simulate` writes sim.h5 in SWMR mode, so that
// core's SimReader, opened while the run goes on, sees its frame count grow with refresh(), every frame it sees
// equal to the same frame of the finished file; a kill -9 mid-run leaves every flushed frame readable, and
// --restart then finishes the run bit for bit. The known answer is a complete run of the same scenario (a run at
// one thread is deterministic: tests/nscd/test_determinism.cpp).
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>
#include <vector>

#include "../support/cli_run.hpp"
#include "../support/scratch.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/sim_file.hpp"

using namespace grainflow;
namespace fs = std::filesystem;

namespace {

/// `grainflow simulate yaml -o sim --threads 1`, started in the background; its pid.
pid_t start_simulate(const fs::path& yaml, const fs::path& sim) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(126);
    execl(GRAINFLOW_CLI, GRAINFLOW_CLI, "simulate", yaml.c_str(), "-o", sim.c_str(), "--overwrite", "--quiet",
          "--threads", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

/// The scenario of this test: about 300 frames in a few seconds.
const fs::path kYaml = fs::path(GRAINFLOW_SOURCE_DIR) / "data_samples" / "scenarios" / "watch.yaml";

/// The known answer: the scenario run to its end, uninterrupted, in `dir`/reference.h5.
SimReader reference_run(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path reference = dir / "reference.h5";
  REQUIRE(
      test::run_cli("simulate " + kYaml.string() + " -o " + reference.string() + " --quiet --threads 1").exit_code ==
      0);
  SimReader full(reference);
  REQUIRE(full.frame_count() > 100);
  return full;
}

bool still_running(pid_t pid, int& status) { return waitpid(pid, &status, WNOHANG) == 0; }

/// Every value of frame `k` of `a` equals frame `k` of `b`.
void require_same_frame(const SimReader& a, const SimReader& b, std::size_t k) {
  INFO("frame " << k);
  const SimFrame fa = a.frame(k), fb = b.frame(k);
  REQUIRE(fa.step == fb.step);
  REQUIRE(fa.time_s == fb.time_s);
  REQUIRE(fa.punch_bottom_y_mm == fb.punch_bottom_y_mm);
  REQUIRE(fa.position_mm == fb.position_mm);
  REQUIRE(fa.velocity_mm_s == fb.velocity_mm_s);
}

/// SimReader of `sim` once the running writer has created it and written its first frame (nullopt if the run
/// ends first). Before that the file does not exist or has no complete frame yet.
std::optional<SimReader> open_when_ready(const fs::path& sim, pid_t pid, int& status) {
  for (;;) {
    const bool running = still_running(pid, status);
    if (fs::exists(sim)) {
      try {
        SimReader reader(sim);
        if (reader.frame_count() > 0) return reader;
      } catch (const InputError&) {
        // Created but not yet in SWMR mode (the header is still being written): try again.
      }
    }
    if (!running) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

/// `simulate` of the scenario started into `sim` (its pid), and a reader of the running file.
std::optional<SimReader> start_watched(const fs::path& sim, pid_t& pid, int& status) {
  pid = start_simulate(kYaml, sim);
  std::optional<SimReader> watch = open_when_ready(sim, pid, status);
  REQUIRE(watch);
  return watch;
}

/// Refreshes `watch` every `interval` while the run `pid` goes on, handing each frame count to `go_on`, until
/// `go_on` returns false or the run ends; returns the last count.
template <class F>
std::size_t watch_run(SimReader& watch, pid_t pid, int& status, std::chrono::milliseconds interval, F go_on) {
  std::size_t n = watch.frame_count();
  while (go_on(n) && still_running(pid, status)) {
    std::this_thread::sleep_for(interval);
    n = watch.refresh();
  }
  return n;
}

}  // namespace

TEST_CASE("a running simulate is read by SimReader: the frame count grows, every frame as in the final file",
          "[watch][cli][slow_under_asan]") {
  const fs::path dir = test::scratch("watch"), sim = dir / "sim.h5";
  const SimReader full = reference_run(dir);

  int status = 0;
  pid_t pid = 0;
  std::optional<SimReader> watch = start_watched(sim, pid, status);
  std::vector<std::size_t> seen_while_running;
  std::size_t checked = 0;
  watch_run(*watch, pid, status, std::chrono::milliseconds(20), [&](std::size_t n) {
    REQUIRE(n <= full.frame_count());
    if (seen_while_running.empty() || n > seen_while_running.back()) seen_while_running.push_back(n);
    for (; checked < n; ++checked) require_same_frame(*watch, full, checked);
    return true;
  });
  REQUIRE((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  INFO("frame counts seen while the run went on: " << seen_while_running.size());
  // Growth observed more than once, never a shrink (refresh() keeps the count monotone by construction; the
  // comparison above with the final frames is the check that a count was real).
  CHECK(seen_while_running.size() >= 3);
  CHECK(seen_while_running.front() < full.frame_count());

  // After the run: the same reader sees the rest, and a fresh one the whole file.
  REQUIRE(watch->refresh() == full.frame_count());
  for (; checked < full.frame_count(); ++checked) require_same_frame(*watch, full, checked);
  const SimReader after(sim);
  REQUIRE(after.frame_count() == full.frame_count());
}

TEST_CASE("kill -9 in the middle of simulate: every flushed frame reads back, --restart finishes it bit for bit",
          "[watch][kill][cli][slow_under_asan]") {
  const fs::path dir = test::scratch("watch_kill"), sim = dir / "sim.h5";
  const SimReader full = reference_run(dir);

  int status = 0;
  pid_t pid = 0;
  std::optional<SimReader> watch = start_watched(sim, pid, status);
  // Kill once about a third of the frames are on disk, as a watcher saw them.
  const std::size_t seen = watch_run(*watch, pid, status, std::chrono::milliseconds(5),
                                     [&](std::size_t n) { return n < full.frame_count() / 3; });
  REQUIRE(kill(pid, SIGKILL) == 0);
  REQUIRE(waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFSIGNALED(status));
  watch.reset();

  {
    // A full read of the killed file: at least every frame the watcher saw, each equal to the complete run's.
    const SimReader killed(sim);
    INFO("the watcher saw " << seen << " frames; the killed file holds " << killed.frame_count());
    REQUIRE(killed.frame_count() >= seen);
    REQUIRE(killed.frame_count() < full.frame_count());
    for (std::size_t k = 0; k < killed.frame_count(); ++k) require_same_frame(killed, full, k);
    const RestartState state = read_restart_state(sim);
    CHECK(static_cast<std::size_t>(state.frame_count) <= killed.frame_count());
    CHECK(static_cast<std::size_t>(state.frame_count) + 1 >= killed.frame_count());
    // An open reader holds a shared lock: the restart is refused with what to do.
    const test::CliResult refused =
        test::run_cli("simulate " + kYaml.string() + " -o " + sim.string() + " --restart --quiet --threads 1");
    CHECK(refused.exit_code == 2);
    CHECK_THAT(refused.output, Catch::Contains("still holding it open? Close it, then restart"));
  }

  // The killed file is still marked "open for writing" (SWMR): --restart reopens it all the same and finishes
  // the run with the frames a run that was never stopped writes.
  REQUIRE(test::run_cli("simulate " + kYaml.string() + " -o " + sim.string() + " --restart --quiet --threads 1")
              .exit_code == 0);
  const SimReader finished(sim);
  REQUIRE(finished.frame_count() == full.frame_count());
  for (std::size_t k = 0; k < full.frame_count(); ++k) require_same_frame(finished, full, k);
}
