// SPDX-License-Identifier: MIT
// sim.h5: a finished simulation is never truncated by a new run; crafted files are exit-2 input naming the
// dataset, never an overflow (issue 12, points 1, 2 and 4).
#include <catch2/catch.hpp>

#include <H5Cpp.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "../support/cli_run.hpp"
#include "../support/nscd_scenarios.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/nscd/scenario.hpp"
#include "grainflow/nscd/sim_file.hpp"
#include "grainflow/nscd/simulate.hpp"

using namespace grainflow;
using namespace grainflow::nscd;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("grainflow_simsafety_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A finished micro simulation at dir/sim.h5 (and its scenario at dir/micro.yaml).
fs::path finished_sim(const fs::path& dir) {
  std::ofstream(dir / "micro.yaml") << test::micro_scenario_yaml(5);
  SimulateOptions o;
  o.output = dir / "sim.h5";
  simulate(scenario_from_string(test::micro_scenario_yaml(5), (dir / "micro.yaml").string()), o, RunOptions{true, 1});
  return o.output;
}

/// Replace dataset `path` of `file` by a double dataset of `dims` filled with `value`.
void replace_dataset(const fs::path& file, const std::string& path, std::vector<hsize_t> dims, double value) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  f.unlink(path);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<double> v(n, value);
  H5::DataSet ds = f.createDataSet(path, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(int(dims.size()), dims.data()));
  ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}
}  // namespace

TEST_CASE("a new simulation refuses to replace a finished sim.h5 unless --overwrite", "[simulate][safety][cli]") {
  const fs::path dir = temp_dir("refuse");
  const fs::path sim = finished_sim(dir);
  const std::string before = bytes_of(sim);
  const std::string cmd = "simulate '" + (dir / "micro.yaml").string() + "' -o '" + sim.string() + "' --quiet";
  auto r = test::run_cli(cmd);
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("already exists") && Contains("--overwrite"));
  CHECK(bytes_of(sim) == before);
  SimulateOptions o;
  o.output = sim;
  CHECK_THROWS_WITH(simulate(scenario_from_string(test::micro_scenario_yaml(5), "m.yaml"), o, RunOptions{true, 1}),
                    Contains("already exists"));
  CHECK(bytes_of(sim) == before);
  r = test::run_cli(cmd + " --overwrite");
  CHECK(r.exit_code == 0);
  CHECK(SimReader(sim).frame_count() >= 8);
  // A directory as -o is refused before any work, too.
  r = test::run_cli("simulate '" + (dir / "micro.yaml").string() + "' -o '" + dir.string() + "' --quiet");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("is a directory"));
}

TEST_CASE("crafted sim.h5 files are rejected naming the dataset", "[sim_file][safety][crafted]") {
  const fs::path dir = temp_dir("crafted");
  const fs::path good = finished_sim(dir);
  std::size_t frames = 0, n = 0;
  {
    SimReader r(good);
    frames = r.frame_count();
    n = r.info().particle_count;
  }
  auto copy = [&](const std::string& name) {
    const fs::path p = dir / name;
    fs::copy_file(good, p, fs::copy_options::overwrite_existing);
    return p;
  };

  auto p = copy("velocity_rows.h5");  // render wrote past a heap buffer on this one
  replace_dataset(p, "/particles/grains/velocity/value", {frames, n + 7, 3}, 0.0);
  CHECK_THROWS_WITH(SimReader(p), Contains("/particles/grains/velocity/value") && Contains("inconsistent"));
  p = copy("velocity_cols.h5");
  replace_dataset(p, "/particles/grains/velocity/value", {frames, n, 2}, 0.0);
  CHECK_THROWS_WITH(SimReader(p), Contains("/particles/grains/velocity/value"));
  p = copy("position_2d.h5");
  replace_dataset(p, "/particles/grains/position/value", {frames, 3 * n}, 0.0);
  CHECK_THROWS_WITH(SimReader(p), Contains("/particles/grains/position/value") && Contains("3-D"));
  p = copy("radius_nan.h5");
  replace_dataset(p, "/particles/grains/radius", {n}, std::nan(""));
  CHECK_THROWS_WITH(SimReader(p), Contains("/particles/grains/radius"));
  p = copy("position_inf.h5");
  replace_dataset(p, "/particles/grains/position/value", {frames, n, 3}, 1e300);
  {
    SimReader r(p);
    CHECK_THROWS_WITH(r.frame(0), Contains("position/value of frame 0"));
  }
  p = copy("restart_short.h5");  // simulate --restart overflowed a heap buffer on this one
  replace_dataset(p, "/restart/velocity", {5}, 0.0);
  CHECK_THROWS_WITH(read_restart_state(p), Contains("/restart/velocity"));
  const std::string before = bytes_of(p);
  auto r = test::run_cli("simulate '" + (dir / "micro.yaml").string() + "' -o '" + p.string() + "' --restart --quiet");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("/restart/velocity"));
  CHECK(bytes_of(p) == before);  // refused before the file was opened for writing
  p = copy("orientation_short.h5");
  replace_dataset(p, "/restart/orientation", {4}, 1.0);
  CHECK_THROWS_WITH(read_restart_state(p), Contains("/restart/orientation"));

  // render on a crafted file: exit 2 naming the dataset, no crash.
  r = test::run_cli("render '" + (dir / "velocity_rows.h5").string() + "' -o '" + (dir / "out").string() + "' --quiet");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("velocity/value"));
  CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("the SIGINT message of simulate says what is on disk", "[simulate][safety][cli]") {
  const fs::path dir = temp_dir("sigint");
  std::string yaml = test::micro_scenario_yaml(5);
  yaml.replace(yaml.find("settle_time: 0.1"), 16, "settle_time: 2.0");  // long settling: no frame for a while
  std::ofstream(dir / "slow.yaml") << yaml;
  const fs::path out = dir / "sim.h5";
  int status = 0;
  fs::remove(out);
  std::fflush(nullptr);  // or the child flushes the parent's buffered output again
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string log = (dir / "log.txt").string();
    if (!freopen(log.c_str(), "w", stderr)) _exit(126);
    execl(GRAINFLOW_CLI, GRAINFLOW_CLI, "simulate", (dir / "slow.yaml").c_str(), "-o", out.c_str(), "--quiet",
          "--threads", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  // A signal before main() installed its handler would kill the process outright: wait until grainflow (not the
  // forked test process, which has Catch's handlers) catches SIGINT.
  const std::string status_file = "/proc/" + std::to_string(pid) + "/status";
  const fs::path exe = "/proc/" + std::to_string(pid) + "/exe";
  for (int i = 0; i < 1000; ++i) {
    std::error_code ec;
    if (!fs::equivalent(fs::read_symlink(exe, ec), GRAINFLOW_CLI, ec)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    std::ifstream st(status_file);
    std::string line;
    bool caught = false;
    while (std::getline(st, line))
      if (line.rfind("SigCgt:", 0) == 0) caught = (std::stoull(line.substr(7), nullptr, 16) & 2ull) != 0;
    if (caught) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);
  waitpid(pid, &status, 0);
  const std::string log = bytes_of(dir / "log.txt");
  INFO(log);
  INFO("signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0));
  REQUIRE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 0) {
    WARN("the run finished before SIGINT arrived");
    return;
  }
  CHECK(WEXITSTATUS(status) == 130);
  if (fs::exists(out)) {
    SimReader r(out);
    CHECK_THAT(log, Contains("keeps its " + std::to_string(r.frame_count()) + " complete frames"));
  } else {
    CHECK_THAT(log, Contains("nothing was written"));
  }
}

TEST_CASE("simulate on a full disk exits 2 with the reason, without crashing at exit",
          "[simulate][safety][fullfs][cli]") {
  const fs::path dir = temp_dir("fullfs");
  const fs::path mnt = dir / "mnt";
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=100k") != 0) {
    WARN("skipped: cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN)");
    return;
  }
  std::ofstream(dir / "micro.yaml") << test::micro_scenario_yaml(5);
  const auto r = test::run_cli("simulate '" + (dir / "micro.yaml").string() + "' -o '" + (mnt / "sim.h5").string() +
                               "' --quiet --threads 1");
  const auto render =
      test::run_cli("render '" + (mnt / "sim.h5").string() + "' -o '" + (mnt / "r").string() + "' --quiet");
  std::size_t leftovers = 0;
  for (const auto& e : fs::directory_iterator(mnt))
    leftovers += e.path().filename().string().find(".tmp-") != std::string::npos;
  umount2(mnt.c_str(), MNT_DETACH);
  INFO(r.output);
  CHECK(r.exit_code == 2);  // was a segfault in libhdf5's exit handler
  CHECK_THAT(r.output, Contains("disk full"));
  INFO(render.output);
  CHECK(render.exit_code == 2);
  CHECK_THAT(render.output, Contains("disk full"));
  CHECK(leftovers == 0);
}
