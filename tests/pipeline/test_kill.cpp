// SPDX-License-Identifier: MIT
// Interruption safety (issue 12, point 6): SIGKILL at random moments of track, kinematics, render, compare and
// simulate never leaves a corrupt file in place of a good one. GRAINFLOW_TEST_FLUSH_SLEEP_MS makes the
// writers sleep inside their flush (after half the bytes, before the rename), so that kills land there too.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "../support/nscd_scenarios.hpp"
#include "../support/scratch.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/sim_file.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/render/synthetic_flow.hpp"

using namespace grainflow;
namespace fs = std::filesystem;

namespace {

/// Run grainflow with `args` (and the flush pause); SIGKILL it after `kill_ms` unless it ended. Returns the
/// run's wall time in ms and sets `killed`.
double run_maybe_kill(const std::vector<std::string>& args, double kill_ms, bool& killed) {
  const auto t0 = std::chrono::steady_clock::now();
  std::fflush(nullptr);  // or the child flushes the parent's buffered output again
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    setenv("GRAINFLOW_TEST_FLUSH_SLEEP_MS", "150", 1);
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(126);
    std::vector<char*> argv{const_cast<char*>(GRAINFLOW_CLI)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(GRAINFLOW_CLI, argv.data());
    _exit(127);
  }
  int status = 0;
  killed = false;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (ms >= kill_ms) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      killed = WIFSIGNALED(status);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!killed) REQUIRE((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::size_t temporaries(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
  return n;
}

/// Run `args` once to completion (the good output, checked by `check`), then `kills` times killed at a random
/// moment of a run, checking after each that the output is still the good one; then once more to completion,
/// which must clean the temporaries the kills left.
template <class Check>
void kill_test(const char* what, const std::vector<std::string>& args, const fs::path& dir, Check check,
               int kills = 6) {
  bool killed = false;
  const double full_ms = run_maybe_kill(args, 1e9, killed);
  check();
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> when(0.0, 1.2 * full_ms);
  int landed = 0;
  for (int k = 0; k < kills; ++k) {
    run_maybe_kill(args, when(rng), killed);
    landed += killed;
    INFO(what << ": after kill " << k);
    check();
  }
  INFO(what << ": " << landed << " of " << kills << " runs were killed before they ended");
  CHECK(landed >= 1);
  run_maybe_kill(args, 1e9, killed);
  check();
  CHECK(temporaries(dir) == 0);
}

}  // namespace

TEST_CASE("SIGKILL at random moments never leaves a corrupt output in place of a good one",
          "[kill][safety][cli][slow_under_asan]") {
  const fs::path dir = test::scratch("kill");
  fs::create_directories(dir);
  // An experiment-like run directory (frames, run.yaml, track.yaml) from the analytic flow.
  render::SyntheticRunParams p;
  p.frames = 16;
  p.pixel_size_mm = 0.2;
  p.width_px = 300;
  p.height_px = 140;
  p.view.origin_x_px = 150;
  p.view.origin_y_px = 40;
  const fs::path run = dir / "run";
  render::write_run_directory(render::synthesize_run(p, true, RunOptions{true, 1}), p, "kill test", run);

  const fs::path tracks = run / "tracks.h5";
  std::size_t rows = 0;
  kill_test("track",
            {"track", (run / "frames").string(), "-c", (run / "track.yaml").string(), "-o", tracks.string(), "--quiet",
             "--threads", "1"},
            run, [&] {
              const TrackTable t = read_tracks_h5(tracks);
              if (rows == 0) rows = t.rows();
              REQUIRE(rows > 0);
              REQUIRE(t.rows() == rows);
            });

  const fs::path fields = dir / "fields.h5";
  std::string good_fields;
  kill_test("kinematics", {"kinematics", tracks.string(), "-o", fields.string(), "--quiet", "--threads", "1"}, dir,
            [&] {
              const kinematics::Fields f = kinematics::read_fields_h5(fields);
              REQUIRE(f.particles.rows() == rows);
            });

  const fs::path report = dir / "report";
  std::string good_metrics;
  kill_test(
      "compare",
      {"compare", "--experiment", run.string(), "--simulation", run.string(), "-o", report.string(), "--quiet",
       "--threads", "1"},
      dir,
      [&] {
        REQUIRE(fs::exists(report / "index.html"));
        REQUIRE(fs::exists(report / AtomicOutput::kMarker));
        const std::string m = bytes_of(report / "metrics.json");
        if (good_metrics.empty()) good_metrics = m;
        REQUIRE(m == good_metrics);
      },
      4);

  // simulate writes sim.h5 in place by design: after a kill, every frame it holds is complete, and --restart
  // finishes the run.
  const fs::path yaml = dir / "micro.yaml", sim = dir / "sim.h5";
  std::ofstream(yaml) << test::micro_scenario_yaml(5);
  bool killed = false;
  const double sim_ms =
      run_maybe_kill({"simulate", yaml.string(), "-o", sim.string(), "--quiet", "--threads", "1"}, 1e9, killed);
  const std::size_t all_frames = SimReader(sim).frame_count();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> when(0.3 * sim_ms, 1.1 * sim_ms);
  for (int k = 0; k < 3; ++k) {
    run_maybe_kill({"simulate", yaml.string(), "-o", sim.string(), "--overwrite", "--quiet", "--threads", "1"},
                   when(rng), killed);
    INFO("simulate, kill " << k << (killed ? " (killed)" : " (finished)"));
    if (!fs::exists(sim)) continue;  // killed before its first frame: nothing written
    try {
      const SimReader r(sim);
      for (std::size_t f = 0; f < r.frame_count(); ++f) REQUIRE(r.frame(f).position_mm.size() == 450);
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(killed);  // only a run killed while it created the file leaves one that does not open
    }
    // A restart record is written after its frame: a run killed before the first one is started anew.
    bool restartable = false;
    try {
      (void)read_restart_state(sim);
      restartable = true;
    } catch (const InputError&) {
    }
    run_maybe_kill({"simulate", yaml.string(), "-o", sim.string(), restartable ? "--restart" : "--overwrite", "--quiet",
                    "--threads", "1"},
                   1e9, killed);
    CHECK(SimReader(sim).frame_count() == all_frames);
  }

  const fs::path rendered = dir / "rendered";
  std::size_t frames = 0;
  kill_test("render", {"render", sim.string(), "-o", rendered.string(), "--quiet", "--threads", "1"}, dir, [&] {
    REQUIRE(fs::exists(rendered / AtomicOutput::kMarker));
    REQUIRE(fs::exists(rendered / "run.yaml"));
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(rendered / "frames")) n += fs::file_size(e.path()) > 0;
    if (frames == 0) frames = n;
    REQUIRE(n == frames);
  });
}
