// SPDX-License-Identifier: MIT
// The simulation's files open in the tools our users have (design.md, "File contract"): MDAnalysis reads
// sim.h5 as H5MD, ASE's extended-XYZ reader (the format OVITO reads) reads --xyz, and the XDMF 3 sidecar that
// ParaView opens resolves into sim.h5. Each reader runs as a real child process (tests/nscd/interop/*.py) on
// files written by the real `grainflow simulate`; what it prints is compared with grainflow's own SimReader.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../support/cli_run.hpp"
#include "../support/nscd_scenarios.hpp"
#include "grainflow/nscd/sim_file.hpp"

using namespace grainflow;
using namespace grainflow::nscd;
namespace fs = std::filesystem;

namespace {

const std::string kTiny = test::micro_scenario_yaml(11);

const std::vector<std::size_t> kSample = {0, 77, 149};  // particles whose values the readers print

/// One printed record: its key and the whitespace-separated fields after it.
struct Record {
  std::string key;
  std::vector<std::string> fields;
  double num(std::size_t i) const { return std::stod(fields.at(i)); }
};

struct ReaderOutput {
  int exit_code = -1;
  std::string text;
  std::vector<Record> records;
  /// All records with `key`.
  std::vector<Record> all(const std::string& key) const {
    std::vector<Record> out;
    for (const Record& r : records)
      if (r.key == key) out.push_back(r);
    return out;
  }
  /// The record with `key` whose first fields equal `prefix` (e.g. frame and particle); fails if absent.
  Record find(const std::string& key, const std::vector<std::size_t>& prefix) const {
    for (const Record& r : records) {
      if (r.key != key || r.fields.size() < prefix.size()) continue;
      bool match = true;
      for (std::size_t j = 0; j < prefix.size(); ++j) match = match && r.fields[j] == std::to_string(prefix[j]);
      if (match) return r;
    }
    FAIL("reader printed no '" << key << "' record for " << prefix.size() << " given indices");
    return {};
  }
  std::size_t count(const std::string& key) const {  // the single number of `key N`
    const auto v = all(key);
    REQUIRE(v.size() == 1);
    return static_cast<std::size_t>(std::stoull(v.front().fields.at(0)));
  }
};

/// Run tests/nscd/interop/<script> on `file` with the sample indices; stdout and stderr are captured.
ReaderOutput run_reader(const std::string& script, const fs::path& file) {
  // Debian's interpreter: python3-mdanalysis & co. install there (a pyenv python3 on PATH would not see them).
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string cmd =
      python + " '" + std::string(GRAINFLOW_SOURCE_DIR) + "/tests/nscd/interop/" + script + "' '" + file.string() + "'";
  for (std::size_t i : kSample) cmd += " " + std::to_string(i);
  cmd += " 2>&1";
  ReaderOutput out;
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) out.text += buf.data();
  const int status = pclose(pipe);
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream lines(out.text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    Record r;
    words >> r.key;
    for (std::string w; words >> w;) r.fields.push_back(w);
    if (!r.key.empty()) out.records.push_back(r);
  }
  return out;
}

/// sim.h5 with --xyz and --xdmf from the real CLI, made once for all cases of this file.
struct Files {
  fs::path sim, xyz, xdmf;
};
const Files& files() {
  static const Files f = [] {
    const fs::path dir = fs::temp_directory_path() / ("grainflow_interop_" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "tiny.yaml") << kTiny;
    Files out{dir / "sim.h5", dir / "sim.xyz", dir / "sim.xdmf"};
    const auto r = test::run_cli("simulate '" + (dir / "tiny.yaml").string() + "' -o '" + out.sim.string() +
                                 "' --quiet --xyz '" + out.xyz.string() + "' --xdmf");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return out;
  }();
  return f;
}

/// The reader ran cleanly and saw as many frames and particles as SimReader.
void check_counts(const ReaderOutput& out, const SimReader& reader) {
  REQUIRE(out.exit_code == 0);
  CHECK(out.all("error").empty());
  CHECK(out.count("frames") == reader.frame_count());
  CHECK(out.count("particles") == reader.info().particle_count);
}

/// Σ x, Σ y, Σ z over the particles (the readers print the same sums).
template <class T>
std::array<double, 3> position_sum(const std::vector<T>& xyz) {
  std::array<double, 3> sum{};
  for (std::size_t j = 0; j < xyz.size(); ++j) sum[j % 3] += static_cast<double>(xyz[j]);
  return sum;
}

double as_float32(double v) { return static_cast<double>(static_cast<float>(v)); }

/// |a − b| within `rel` of b's magnitude (or of 1 mm, mm/s near zero): for 9-digit text columns.
bool close(double a, double b, double rel) { return std::abs(a - b) <= rel * (1.0 + std::abs(b)); }

}  // namespace

TEST_CASE("MDAnalysis opens sim.h5 as H5MD and reads grainflow's positions unchanged", "[interop]") {
  const Files& f = files();
  const SimReader reader(f.sim);
  const ReaderOutput out = run_reader("read_h5md_mdanalysis.py", f.sim);
  INFO(out.text.substr(0, 3000));
  REQUIRE(out.exit_code == 0);
  CHECK(out.all("error").empty());

  // sim.h5 states mm (H5MD units module), a unit MDAnalysis 2.4 refuses by name; with the two names registered
  // (docs/nscd.md's recipe) and convert_units=False it reports the file's units and converts nothing.
  const auto refused = out.all("default_open");
  REQUIRE(refused.size() == 1);
  CHECK(refused.front().fields.at(0) == "refused");
  const Record units = out.all("units").at(0);
  CHECK(units.fields == std::vector<std::string>{"s", "mm", "mm/s"});

  const std::size_t frames = reader.frame_count(), n = reader.info().particle_count;
  REQUIRE(frames >= 8);
  CHECK(out.count("frames") == frames);
  CHECK(out.count("particles") == n);
  // dt: the time between frames in s (MDAnalysis's default would be 1 ps).
  CHECK(out.all("dt").at(0).num(0) == Approx(reader.frame(2).time_s - reader.frame(1).time_s).epsilon(1e-9));
  for (std::size_t k = 0; k < frames; ++k) {
    INFO("frame " << k);
    const SimFrame fr = reader.frame(k);
    const Record box = out.find("box", {k});  // float32 lengths, right angles
    CHECK(box.num(1) == as_float32(reader.info().box_length_mm));
    CHECK(box.num(2) == as_float32(reader.info().box_height_mm));
    CHECK(box.num(3) == as_float32(reader.info().box_thickness_mm));
    for (int c = 4; c < 7; ++c) CHECK(box.num(c) == 90.0);
    // MDAnalysis holds coordinates as float32: the values must be exactly ours rounded to float.
    const std::array<double, 3> sum = position_sum(std::vector<float>(fr.position_mm.begin(), fr.position_mm.end()));
    const Record fl = out.find("frame", {k});
    CHECK(fl.num(1) == Approx(fr.time_s).epsilon(1e-12));
    for (int c = 0; c < 3; ++c) CHECK(fl.num(2 + c) == Approx(sum[c]).epsilon(1e-12).margin(1e-9));
    CHECK(out.find("punch", {k}).num(1) == fr.punch_bottom_y_mm);  // /observables, per frame, float64
    for (std::size_t i : kSample) {
      const Record p = out.find("pos", {k, i}), v = out.find("vel", {k, i});
      for (int c = 0; c < 3; ++c) {
        CHECK(p.num(2 + c) == as_float32(fr.position_mm[3 * i + c]));
        CHECK(v.num(2 + c) == as_float32(fr.velocity_mm_s[3 * i + c]));
      }
    }
  }
}

TEST_CASE("ASE's extended-XYZ reader (OVITO's format) opens the --xyz trajectory", "[interop]") {
  const Files& f = files();
  const SimReader reader(f.sim);
  const ReaderOutput out = run_reader("read_extxyz_ase.py", f.xyz);
  INFO(out.text.substr(0, 3000));
  check_counts(out, reader);
  const std::size_t frames = reader.frame_count(), n = reader.info().particle_count;
  for (std::size_t k = 0; k < frames; ++k) {
    INFO("frame " << k);
    const SimFrame fr = reader.frame(k);
    const Record cell = out.find("cell", {k});
    CHECK(cell.num(1) == reader.info().box_length_mm);
    CHECK(cell.num(2) == reader.info().box_height_mm);
    CHECK(cell.num(3) == reader.info().box_thickness_mm);
    CHECK(out.find("step", {k}).num(1) == static_cast<double>(fr.step));
    const Record fl = out.find("frame", {k});
    CHECK(fl.num(1) == fr.time_s);  // written with 17 digits
    const std::array<double, 3> sum = position_sum(fr.position_mm);
    for (int c = 0; c < 3; ++c) CHECK(close(fl.num(2 + c), sum[c], 1e-8 * static_cast<double>(n)));
    for (std::size_t i : kSample) {
      const Record p = out.find("pos", {k, i}), v = out.find("vel", {k, i});
      for (int c = 0; c < 3; ++c) {
        CHECK(close(p.num(2 + c), fr.position_mm[3 * i + c], 1e-8));
        CHECK(close(v.num(2 + c), fr.velocity_mm_s[3 * i + c], 1e-8));
      }
      CHECK(close(out.find("radius", {k, i}).num(2), reader.info().radius_mm[i], 1e-8));
      CHECK(out.find("id", {k, i}).num(2) == static_cast<double>(i));
    }
  }
}

TEST_CASE("the XDMF 3 sidecar resolves into sim.h5 for every frame, and meshio reads it", "[interop]") {
  const Files& f = files();
  const SimReader reader(f.sim);
  const ReaderOutput out = run_reader("read_xdmf_h5py.py", f.xdmf);
  INFO(out.text.substr(0, 3000));
  check_counts(out, reader);
  const std::size_t frames = reader.frame_count(), n = reader.info().particle_count;
  for (std::size_t k = 0; k < frames; ++k) {
    INFO("frame " << k);
    const SimFrame fr = reader.frame(k);
    const Record fl = out.find("frame", {k});
    CHECK(fl.num(1) == fr.time_s);
    const std::array<double, 3> sum = position_sum(fr.position_mm);
    for (int c = 0; c < 3; ++c) CHECK(fl.num(2 + c) == Approx(sum[c]).epsilon(1e-12).margin(1e-9));
    // The view of frame k must be frame k itself: values are the stored doubles, bit for bit.
    for (std::size_t i : kSample) {
      const Record p = out.find("pos", {k, i}), v = out.find("vel", {k, i});
      for (int c = 0; c < 3; ++c) {
        CHECK(p.num(2 + c) == fr.position_mm[3 * i + c]);
        CHECK(v.num(2 + c) == fr.velocity_mm_s[3 * i + c]);
      }
      CHECK(out.find("radius", {k, i}).num(2) == reader.info().radius_mm[i]);
    }
  }
  // meshio (Debian python3-meshio) reads the same frames: its positions of every frame are sim.h5's.
  const auto meshio = out.all("meshio");
  REQUIRE(meshio.size() == 1);
  if (meshio.front().fields.at(0) == "missing") {
    WARN("meshio is not installed (Debian: python3-meshio): its check is skipped");
    return;
  }
  REQUIRE(meshio.front().fields.at(0) == "ok");
  CHECK(meshio.front().num(1) == static_cast<double>(frames));
  for (std::size_t k = 0; k < frames; ++k) {
    INFO("meshio, frame " << k);
    const SimFrame fr = reader.frame(k);
    CHECK(out.find("meshio_frame", {k}).num(1) == fr.time_s);
    for (std::size_t i : kSample) {
      const Record p = out.find("meshio_pos", {k, i}), v = out.find("meshio_vel", {k, i});
      for (int c = 0; c < 3; ++c) {
        CHECK(p.num(2 + c) == fr.position_mm[3 * i + c]);
        CHECK(v.num(2 + c) == fr.velocity_mm_s[3 * i + c]);
      }
    }
  }
}
