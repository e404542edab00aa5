// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../support/cli_run.hpp"
#include "../support/nscd_scenarios.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/export.hpp"
#include "grainflow/nscd/scenario.hpp"
#include "grainflow/nscd/sim_file.hpp"
#include "grainflow/nscd/simulate.hpp"

using namespace grainflow;
using namespace grainflow::nscd;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {
const std::string kMicro = test::micro_scenario_yaml(5);

fs::path temp_dir() {
  fs::path dir = fs::temp_directory_path() / ("grainflow_simulate_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

void require_same_frames(const fs::path& a, const fs::path& b, std::size_t frames) {
  SimReader ra(a), rb(b);
  REQUIRE(ra.frame_count() >= frames);
  REQUIRE(rb.frame_count() >= frames);
  for (std::size_t k = 0; k < frames; ++k) {
    const SimFrame fa = ra.frame(k), fb = rb.frame(k);
    INFO("frame " << k);
    REQUIRE(fa.step == fb.step);
    REQUIRE(fa.time_s == fb.time_s);
    REQUIRE(fa.punch_bottom_y_mm == fb.punch_bottom_y_mm);
    REQUIRE(fa.position_mm == fb.position_mm);  // bitwise
    REQUIRE(fa.velocity_mm_s == fb.velocity_mm_s);
  }
}
}  // namespace

TEST_CASE("a stopped run keeps its complete frames and a restart equals the uninterrupted run",
          "[simulate][slow_under_asan]") {
  const fs::path dir = temp_dir();
  const Scenario s = scenario_from_string(kMicro, "micro.yaml");
  SimulateOptions full;
  full.output = dir / "full.h5";
  const SimulateSummary a = simulate(s, full, RunOptions{true, 0});
  const long long frames = a.frames;
  REQUIRE(frames >= 8);

  // Stop after 4 frames, as SIGINT would (the handler raises the same flag).
  SimulateOptions part;
  part.output = dir / "part.h5";
  part.on_frame = [](long long written) {
    if (written == 4) set_interrupt_requested(true);
  };
  REQUIRE_THROWS_AS(simulate(s, part, RunOptions{true, 0}), Interrupted);
  set_interrupt_requested(false);
  {
    SimReader stopped(part.output);
    CHECK(stopped.frame_count() == 4);
  }
  require_same_frames(full.output, part.output, 4);

  SimulateOptions cont;
  cont.output = part.output;
  cont.restart = true;
  const SimulateSummary b = simulate(s, cont, RunOptions{true, 0});
  CHECK(b.frames == frames);
  require_same_frames(full.output, part.output, static_cast<std::size_t>(frames));
  const auto ra = read_solver_records(full.output), rb = read_solver_records(part.output);
  REQUIRE(ra.size() == rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    REQUIRE(ra[i].step == rb[i].step);
    REQUIRE(ra[i].iterations == rb[i].iterations);
    REQUIRE(ra[i].residual == rb[i].residual);
  }
  // The steps continue without a gap: one record per step, settling included.
  CHECK(ra.front().step == 1);
  CHECK(ra.back().step == static_cast<long long>(ra.size()));
}

TEST_CASE("a restart with another scenario is refused", "[simulate]") {
  const fs::path dir = temp_dir();
  const Scenario s = scenario_from_string(kMicro, "micro.yaml");
  SimulateOptions opt;
  opt.output = dir / "other.h5";
  opt.on_frame = [](long long written) {
    if (written == 1) set_interrupt_requested(true);
  };
  REQUIRE_THROWS_AS(simulate(s, opt, RunOptions{true, 0}), Interrupted);
  set_interrupt_requested(false);
  Scenario changed = scenario_from_string(kMicro + "materials: { ball_ball: 0.2 }\n", "changed.yaml");
  opt.restart = true;
  opt.on_frame = nullptr;
  REQUIRE_THROWS_WITH(simulate(changed, opt, RunOptions{true, 0}), Contains("written with a different scenario"));
}

TEST_CASE("a time step that blows up stops the run with a diagnostic", "[simulate]") {
  const fs::path dir = temp_dir();
  std::string yaml = kMicro;
  yaml.replace(yaml.find("step: 2.0e-3"), 12, "step: 0.2");
  const Scenario s = scenario_from_string(yaml, "big_step.yaml");
  SimulateOptions opt;
  opt.output = dir / "blow.h5";
  REQUIRE_THROWS_WITH(simulate(s, opt, RunOptions{true, 0}), Contains("lower time.step"));
}

TEST_CASE("grainflow simulate writes sim.h5, extended XYZ and XDMF", "[simulate][cli]") {
  const fs::path dir = temp_dir();
  const fs::path yaml = dir / "micro.yaml";
  std::ofstream(yaml) << kMicro;
  const fs::path out = dir / "cli.h5", xyz = dir / "cli.xyz";
  const auto r = test::run_cli("simulate '" + yaml.string() + "' -o '" + out.string() + "' --quiet --xyz '" +
                               xyz.string() + "' --xdmf");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  SimReader reader(out);
  const std::size_t frames = reader.frame_count();
  REQUIRE(frames >= 8);
  CHECK(reader.info().particle_count == 150);
  CHECK(reader.info().punch_width_mm == 4);
  CHECK_THAT(reader.info().scenario_yaml, Contains("count: 150"));

  // Extended XYZ: one block of N + 2 lines per frame, positions as in sim.h5.
  std::ifstream in(xyz);
  std::string line;
  std::size_t lines = 0;
  std::getline(in, line);
  CHECK(line == "150");
  std::getline(in, line);
  CHECK_THAT(line, Contains("Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1"));
  CHECK_THAT(line, Contains("Lattice=\"12 0 0 0 10 0 0 0 2\""));
  std::getline(in, line);
  std::istringstream first(line);
  long id;
  double x, y, z;
  first >> id >> x >> y >> z;
  const SimFrame f0 = reader.frame(0);
  CHECK(id == 0);
  CHECK(x == Approx(f0.position_mm[0]).epsilon(1e-8));
  CHECK(y == Approx(f0.position_mm[1]).epsilon(1e-8));
  lines = 3;
  while (std::getline(in, line)) ++lines;
  CHECK(lines == frames * 152);

  std::ifstream xd(dir / "cli.xdmf");
  std::stringstream xs;
  xs << xd.rdbuf();
  // XDMF 3: whole datasets of cli.h5, per-frame views under /xdmf (meshio reads no HyperSlab).
  CHECK_THAT(xs.str(), Contains("<Xdmf Version=\"3.0\">"));
  CHECK_THAT(xs.str(), Contains("cli.h5:/xdmf/frame_000000/position"));
  CHECK_THAT(xs.str(), Contains("cli.h5:/particles/grains/radius"));
  CHECK_THAT(xs.str(), Contains("CollectionType=\"Temporal\""));
  std::size_t grids = 0;
  for (std::size_t p = xs.str().find("<Time "); p != std::string::npos; p = xs.str().find("<Time ", p + 1)) ++grids;
  CHECK(grids == frames);
}

TEST_CASE("grainflow simulate reports bad input with exit code 2", "[simulate][cli]") {
  const fs::path dir = temp_dir();
  const fs::path yaml = dir / "bad.yaml";
  std::ofstream(yaml) << "particles: { count: 100, diameter_mm: -1 }\n";
  auto r = test::run_cli("simulate '" + yaml.string() + "' -o '" + (dir / "bad.h5").string() + "' --quiet");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("particles.diameter_mm: must be > 0"));
  const fs::path good = dir / "good.yaml";
  std::ofstream(good) << kMicro;
  r = test::run_cli("simulate '" + good.string() + "' -o '" + (dir / "missing.h5").string() + "' --restart --quiet");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("missing.h5"));
  r = test::run_cli("simulate '" + good.string() + "' -o /nonexistent/dir/sim.h5 --quiet");
  CHECK(r.exit_code == 2);
}

TEST_CASE("SIGINT stops grainflow simulate with its complete frames on disk; --restart finishes the run",
          "[simulate][cli][slow_under_asan]") {
  const fs::path dir = temp_dir();
  std::string slow = kMicro;
  // ~1,100 steps at a tight tolerance, so that the run is still going when the signal comes.
  slow.replace(slow.find("travel_mm: 0.5"), 14, "travel_mm: 1.0");
  slow.replace(slow.find("tolerance: 1.0e-3, max_iterations: 100"), 38, "tolerance: 1.0e-4, max_iterations: 300");
  const fs::path yaml = dir / "slow.yaml", out = dir / "signal.h5";
  std::ofstream(yaml) << slow;
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    execl(GRAINFLOW_CLI, GRAINFLOW_CLI, "simulate", yaml.c_str(), "-o", out.c_str(), "--quiet", "--threads", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the file (first frame at the start of indentation), then a little longer, then interrupt.
  for (int i = 0; i < 600 && !fs::exists(out); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  std::size_t kept = 0;
  {
    SimReader reader(out);
    kept = reader.frame_count();
    for (std::size_t k = 0; k < kept; ++k) CHECK(reader.frame(k).position_mm.size() == 450);
  }
  if (code == 0) {
    WARN("the run finished before SIGINT arrived; only the restart of a complete file is checked");
  } else {
    CHECK(code == 130);
    CHECK(kept >= 1);
  }
  const auto r = test::run_cli("simulate '" + yaml.string() + "' -o '" + out.string() + "' --restart --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  SimReader done(out);
  CHECK(done.frame_count() >= kept);
  const Scenario s = scenario_from_string(slow, "slow.yaml");
  const long long last_step = s.settle_steps() + s.indentation_steps();
  CHECK(done.frame(done.frame_count() - 1).step == last_step);
}

TEST_CASE("packing.settle_friction settles the bed with its own friction; the materials' apply from indentation on",
          "[simulate][slow_under_asan]") {
  const fs::path dir = temp_dir();
  // The micro scenario with longer settling (frictionless spheres need time to compact) and a chosen friction.
  auto run = [&](const std::string& name, const std::string& materials, const std::string& packing) {
    std::string yaml = kMicro;
    yaml.replace(yaml.find("settle_time: 0.1"), 16, "settle_time: 0.5");
    // A compacted frictional bed resists the punch far more: the solver needs more sweeps to keep overlaps small.
    yaml.replace(yaml.find("max_iterations: 100"), 19, "max_iterations: 300, overlap_recovery: 0.1");
    yaml.replace(yaml.find("packing:   { target_fraction: 0.45 }"), 36,
                 "packing:   { target_fraction: 0.45" + packing + " }");
    yaml += "materials: " + materials + "\n";
    SimulateOptions opt;
    opt.output = dir / (name + ".h5");
    simulate(scenario_from_string(yaml, name + ".yaml"), opt, RunOptions{true, 1});
    return SimReader(opt.output);
  };
  auto bed_height = [](const SimFrame& f) {  // lowest to highest centre, mm
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 1; i < f.position_mm.size(); i += 3)
      lo = std::min(lo, f.position_mm[i]), hi = std::max(hi, f.position_mm[i]);
    return hi - lo;
  };
  const std::string rough = "{ ball_ball: 0.8, ball_punch: 0.8, ball_wall: 0.8 }";
  const std::string smooth = "{ ball_ball: 0.1, ball_punch: 0.1, ball_wall: 0.1 }";
  const SimReader frictional = run("frictional", rough, "");
  const SimReader compacted_rough = run("compacted_rough", rough, ", settle_friction: 0");
  const SimReader compacted_smooth = run("compacted_smooth", smooth, ", settle_friction: 0");
  const double h_frictional = bed_height(frictional.frame(0)), h_compacted = bed_height(compacted_rough.frame(0));
  INFO("settled bed: mu 0.8 " << h_frictional << " mm, frictionless " << h_compacted << " mm");
  CHECK(h_compacted < h_frictional - 0.1);  // frictionless settling packs denser
  // Settling did not depend on the materials: the first frames are bitwise equal ...
  REQUIRE(compacted_rough.frame(0).position_mm == compacted_smooth.frame(0).position_mm);
  // ... and the indentation did.
  const std::size_t last = compacted_rough.frame_count() - 1;
  REQUIRE(last == compacted_smooth.frame_count() - 1);
  CHECK(compacted_rough.frame(last).position_mm != compacted_smooth.frame(last).position_mm);
  fs::remove_all(dir);
}

TEST_CASE("packing.settle_friction rejects a value that is not a number", "[simulate][scenario]") {
  std::string yaml = kMicro;
  yaml.replace(yaml.find("target_fraction: 0.45"), 21, "target_fraction: 0.45, settle_friction: nan");
  REQUIRE_THROWS_WITH(scenario_from_string(yaml, "bad.yaml"), Contains("settle_friction"));
}

TEST_CASE("solver.partitioned gives the same run on 1 and 2 threads, and another sweep order than the plain solve",
          "[simulate]") {
  const fs::path dir = temp_dir();
  auto run = [&](const std::string& name, const std::string& solver_keys, int threads) {
    std::string yaml = kMicro;
    const std::string plain = "max_iterations: 100";
    yaml.replace(yaml.find(plain), plain.size(), plain + solver_keys);
    SimulateOptions opt;
    opt.output = dir / (name + ".h5");
    simulate(scenario_from_string(yaml, name + ".yaml"), opt, RunOptions{true, threads});
    return opt.output;
  };
  const fs::path one = run("part1", ", partitioned: true, domains: 3", 1);
  const fs::path two = run("part2", ", partitioned: true, domains: 3", 2);
  const fs::path plain = run("plain", "", 1);
  const std::size_t frames = SimReader(one).frame_count();
  require_same_frames(one, two, frames);
  const SimReader a(one), b(plain);
  CHECK(a.frame(frames - 1).position_mm != b.frame(frames - 1).position_mm);  // the key reached the solver
  std::string one_slab = kMicro;
  one_slab.replace(one_slab.find("max_iterations: 100"), 19, "max_iterations: 100, domains: 1");
  REQUIRE_THROWS_WITH(scenario_from_string(one_slab, "d.yaml"), Contains("domains"));
  fs::remove_all(dir);
}

TEST_CASE("a finished run continued with a longer punch.travel_mm ends as the longer run does, bit for bit",
          "[simulate]") {
  const fs::path dir = temp_dir();
  std::string longer_yaml = kMicro;
  longer_yaml.replace(longer_yaml.find("travel_mm: 0.5"), 14, "travel_mm: 0.8");
  const Scenario shorter = scenario_from_string(kMicro, "micro.yaml");
  const Scenario longer = scenario_from_string(longer_yaml, "longer.yaml");
  CHECK(same_run_but_travel(shorter.yaml, longer.yaml));
  CHECK_FALSE(same_run_but_travel(shorter.yaml,
                                  scenario_from_string(kMicro + "materials: { ball_ball: 0.2 }\n", "mu.yaml").yaml));
  SimulateOptions whole, continued;
  whole.output = dir / "whole.h5";
  continued.output = dir / "continued.h5";
  simulate(longer, whole, RunOptions{true, 1});
  simulate(shorter, continued, RunOptions{true, 1});
  continued.restart = true;
  const SimulateSummary more = simulate(longer, continued, RunOptions{true, 1});
  CHECK(more.steps == longer.indentation_steps() - shorter.indentation_steps());
  const SimReader a(whole.output), b(continued.output);
  CHECK(b.info().scenario_yaml == longer.yaml);  // the file now says what it holds
  const SimFrame fa = a.frame(a.frame_count() - 1), fb = b.frame(b.frame_count() - 1);
  REQUIRE(fa.step == fb.step);
  CHECK(fa.position_mm == fb.position_mm);  // bitwise
  CHECK(fa.velocity_mm_s == fb.velocity_mm_s);
  // The continued file has one frame more: the shorter run's last one, off the every_steps grid.
  CHECK(b.frame_count() == a.frame_count() + 1);
  fs::remove_all(dir);
}
