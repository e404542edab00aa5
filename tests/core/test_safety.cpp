// SPDX-License-Identifier: MIT
// Outputs that cannot destroy data (issue 12, point 1) and readers that validate before they allocate (point 2).
#include <catch2/catch.hpp>

#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "../support/cli_run.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/tracks.hpp"

using namespace grainflow;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {
fs::path fresh_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("grainflow_safety_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TrackTable table_of(std::size_t rows, unsigned seed) {
  TrackTable t;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1000.0);
  for (std::size_t i = 0; i < rows; ++i)
    t.push_back(static_cast<long long>(i / 100), static_cast<long long>(i % 100), u(rng), u(rng));
  for (auto& m : t.mass) m = u(rng);
  t.pixel_size_mm = 0.06;
  t.fps = 50;
  t.punch_speed_mm_s = 0.2;
  t.config = "camera: {fps: 50}\n";
  return t;
}

/// Entries of `dir` whose names start with '.' and contain ".tmp-": temporaries.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp-") != std::string::npos) out.push_back(n);
  }
  return out;
}

/// A pid that certainly does not run any more.
pid_t dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

/// A tmpfs of `kib` KiB mounted at `dir`, unmounted on destruction; `ok` is false where the runner cannot mount.
struct TinyFilesystem {
  fs::path dir;
  bool ok = false;
  TinyFilesystem(const fs::path& where, int kib) : dir(where) {
    fs::create_directories(dir);
    const std::string opts = "size=" + std::to_string(kib) + "k";
    ok = mount("tmpfs", dir.c_str(), "tmpfs", 0, opts.c_str()) == 0;
  }
  ~TinyFilesystem() {
    if (ok) umount2(dir.c_str(), MNT_DETACH);
  }
};
}  // namespace

TEST_CASE("-o refuses '.', '..', the current directory, its parents and trailing-slash forms", "[safety]") {
  const fs::path dir = fresh_dir("forms");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  std::ofstream("keep.txt") << "user data";
  for (const char* p : {".", "..", "./", "sub/", "/"})
    for (const std::string kind : {"", "report"}) {
      INFO(p << " kind " << kind);
      CHECK_THROWS_AS(AtomicOutput(p, kind), InputError);
    }
  CHECK_THROWS_WITH(AtomicOutput(dir.string(), "report"), Contains("current directory"));
  CHECK_THROWS_WITH(AtomicOutput(dir.parent_path().string(), "render"), Contains("current directory"));
  CHECK_THROWS_WITH(AtomicOutput("out/", "report"), Contains("ends with '/'"));
  fs::current_path(cwd);
  CHECK(fs::exists(dir / "keep.txt"));
}

TEST_CASE("an existing directory that grainflow did not write is never replaced", "[safety]") {
  const fs::path dir = fresh_dir("user_dir");
  const fs::path out = dir / "report";
  fs::create_directories(out);
  std::ofstream(out / "thesis.tex") << "my thesis";
  CHECK_THROWS_WITH(AtomicOutput(out, "report"), Contains("was not written by grainflow"));
  CHECK(fs::exists(out / "thesis.tex"));
  // A file output over a directory is refused as well.
  CHECK_THROWS_WITH(AtomicOutput(out), Contains("is an existing directory"));
  // Another kind of grainflow output is not replaced either.
  {
    AtomicOutput render(dir / "frames_dir", "render");
    render.commit();
  }
  CHECK_THROWS_WITH(AtomicOutput(dir / "frames_dir", "report"), Contains("holds a grainflow render output"));
  CHECK(temporaries(dir).empty());
}

TEST_CASE("a previous grainflow directory output of the same kind is replaced atomically", "[safety]") {
  const fs::path dir = fresh_dir("replace");
  const fs::path out = dir / "report";
  for (int run = 0; run < 2; ++run) {
    AtomicOutput o(out, "report");
    std::ofstream(o.temp_path() / "index.html") << "run " << run;
    o.commit();
  }
  std::ifstream in(out / "index.html");
  std::string text;
  std::getline(in, text);
  CHECK(text == "run 1");
  CHECK(fs::exists(out / AtomicOutput::kMarker));
  CHECK(temporaries(dir).empty());
}

TEST_CASE("temporaries of killed runs are removed by the next run; live ones are kept", "[safety]") {
  const fs::path dir = fresh_dir("stale");
  const pid_t dead = dead_pid();
  const fs::path stale_file = dir / (".tracks.h5.tmp-" + std::to_string(dead));
  const fs::path stale_dir = dir / (".rendered.tmp-" + std::to_string(dead));
  const fs::path live = dir / (".tracks.h5.tmp-" + std::to_string(getppid()));
  std::ofstream(stale_file) << "half a file";
  fs::create_directories(stale_dir / "frames");
  std::ofstream(live) << "another run's";
  std::ofstream(dir / ".tracks.h5.tmp-notapid") << "not ours";
  { AtomicOutput probe(dir / "tracks.h5"); }
  { AtomicOutput probe(dir / "rendered", "render"); }
  CHECK_FALSE(fs::exists(stale_file));
  CHECK_FALSE(fs::exists(stale_dir));
  CHECK(fs::exists(live));
  CHECK(fs::exists(dir / ".tracks.h5.tmp-notapid"));
}

TEST_CASE("a full disk fails the write, keeps the previous file and leaves no temporary", "[safety][fullfs]") {
  const fs::path base = fresh_dir("fullfs");
  TinyFilesystem tiny(base / "mnt", 320);
  if (!tiny.ok) {
    WARN("skipped: cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN)");
    return;
  }
  const fs::path out = tiny.dir / "tracks.h5";
  const TrackTable good = table_of(500, 1);
  write_tracks_h5(good, out);
  const auto size_before = fs::file_size(out);
  // ~300,000 rows of random doubles do not compress below a few MB: far more than the 320 KiB left.
  CHECK_THROWS_WITH(write_tracks_h5(table_of(300000, 2), out), Contains("disk full"));
  CHECK(fs::file_size(out) == size_before);
  const TrackTable back = read_tracks_h5(out);
  CHECK(back.rows() == good.rows());
  CHECK(back.x == good.x);
  CHECK(temporaries(tiny.dir).empty());
  // A directory output on the full disk: the previous one stays, nothing is left beside it.
  {
    AtomicOutput first(tiny.dir / "report", "report");
    std::ofstream(first.temp_path() / "index.html") << "good";
    first.commit();
  }
  CHECK_THROWS_AS(
      [&] {
        AtomicOutput second(tiny.dir / "report", "report");
        std::ofstream big(second.temp_path() / "figure.png", std::ios::binary);
        const std::string block(1 << 16, 'x');
        for (int i = 0; i < 64 && big; ++i) big.write(block.data(), block.size());
        big.close();
        if (!big) throw InputError("disk full while writing the figure");
        second.commit();
      }(),
      InputError);
  CHECK(fs::exists(tiny.dir / "report" / "index.html"));
  CHECK_FALSE(fs::exists(tiny.dir / "report" / "figure.png"));
  CHECK(temporaries(tiny.dir).empty());
}

TEST_CASE("grainflow kinematics and track on a full disk exit 2 and keep the previous output",
          "[safety][fullfs][cli]") {
  const fs::path base = fresh_dir("fullfs_cli");
  TinyFilesystem tiny(base / "mnt", 200);
  if (!tiny.ok) {
    WARN("skipped: cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN)");
    return;
  }
  // A trackpy CSV big enough that its fields.h5 cannot fit in 200 KiB.
  const fs::path csv = base / "tracks.csv";
  {
    std::ofstream f(csv);
    f << "frame,particle,x,y\n";
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> j(-0.2, 0.2);
    for (int fr = 0; fr < 40; ++fr)
      for (int p = 0; p < 400; ++p)
        f << fr << ',' << p << ',' << 20.0 * (p % 20) + 10 + j(rng) << ',' << 20.0 * (p / 20) + 10 + fr * 0.1 + j(rng)
          << '\n';
  }
  const fs::path out = tiny.dir / "fields.h5";
  std::ofstream(out) << "previous output";
  const auto r = test::run_cli("kinematics '" + csv.string() + "' -o '" + out.string() + "' --quiet");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("disk full"));
  std::ifstream in(out);
  std::string text;
  std::getline(in, text);
  CHECK(text == "previous output");
  CHECK(temporaries(tiny.dir).empty());
}

// ---- crafted files ---------------------------------------------------------------------------------------

namespace {
/// A valid tracks.h5 whose dataset `name` under /tracks is then replaced by `make(group)`.
template <class F>
fs::path crafted_tracks(const fs::path& dir, const std::string& file, const std::string& name, F make) {
  const fs::path p = dir / file;
  write_tracks_h5(table_of(300, 4), p);
  H5::H5File f(p.string(), H5F_ACC_RDWR);
  H5::Group g = f.openGroup("/tracks");
  if (!name.empty()) g.unlink(name);
  make(f, g);
  return p;
}
}  // namespace

TEST_CASE("crafted tracks.h5 files are rejected with the dataset's name, before any allocation", "[safety][crafted]") {
  const fs::path dir = fresh_dir("crafted_tracks");
  const auto dbl = H5::PredType::NATIVE_DOUBLE;

  auto p = crafted_tracks(dir, "x2d.h5", "x", [&](H5::H5File&, H5::Group& g) {
    hsize_t dims[2] = {300, 2};
    g.createDataSet("x", dbl, H5::DataSpace(2, dims));
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("/tracks/x") && Contains("must be 1-D"));

  p = crafted_tracks(dir, "huge.h5", "y", [&](H5::H5File&, H5::Group& g) {
    hsize_t dims[1] = {hsize_t(1) << 33}, chunk[1] = {1 << 16};
    H5::DSetCreatPropList props;
    props.setChunk(1, chunk);
    g.createDataSet("y", dbl, H5::DataSpace(1, dims), props);  // no chunk written: a tiny file claiming 64 GB
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("/tracks/y") && Contains("corrupt or truncated"));

  p = crafted_tracks(dir, "strings.h5", "mass", [&](H5::H5File&, H5::Group& g) {
    hsize_t dims[1] = {300};
    g.createDataSet("mass", H5::StrType(H5::PredType::C_S1, 8), H5::DataSpace(1, dims));
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("/tracks/mass") && Contains("must hold numbers"));

  p = crafted_tracks(dir, "frame1e300.h5", "frame", [&](H5::H5File&, H5::Group& g) {
    std::vector<double> v(300, 1e300);
    hsize_t dims[1] = {300};
    g.createDataSet("frame", dbl, H5::DataSpace(1, dims)).write(v.data(), dbl);
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("column 'frame'"));

  p = crafted_tracks(dir, "xinf.h5", "x", [&](H5::H5File&, H5::Group& g) {
    std::vector<double> v(300, 1.0);
    v[17] = std::numeric_limits<double>::infinity();
    hsize_t dims[1] = {300};
    g.createDataSet("x", dbl, H5::DataSpace(1, dims)).write(v.data(), dbl);
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("column 'x', row 17"));

  p = crafted_tracks(dir, "attr_array.h5", "", [&](H5::H5File& f, H5::Group&) {
    f.removeAttr("fps");
    hsize_t n = 1000;
    std::vector<double> v(n, 50.0);
    f.createAttribute("fps", dbl, H5::DataSpace(1, &n)).write(dbl, v.data());
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("attribute 'fps'") && Contains("exactly one value"));

  p = crafted_tracks(dir, "config_array.h5", "", [&](H5::H5File& f, H5::Group&) {
    f.removeAttr("config");
    H5::StrType vlen(H5::PredType::C_S1, H5T_VARIABLE);
    hsize_t n = 3;
    const char* items[3] = {"a", "b", "c"};
    f.createAttribute("config", vlen, H5::DataSpace(1, &n)).write(vlen, items);
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("attribute 'config'") && Contains("a single string"));

  p = crafted_tracks(dir, "config_number.h5", "", [&](H5::H5File& f, H5::Group&) {
    f.removeAttr("config");
    double v = 1;
    f.createAttribute("config", dbl, H5::DataSpace(H5S_SCALAR)).write(dbl, &v);
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("attribute 'config'") && Contains("must be a string"));

  // The CLI maps all of these to exit 2, never a crash or 1.
  const auto r =
      test::run_cli("kinematics '" + (dir / "huge.h5").string() + "' -o '" + (dir / "f.h5").string() + "' --quiet");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("/tracks/y"));
}

TEST_CASE("a trackpy CSV with absurd frame numbers or positions is exit-2 input, not undefined behaviour",
          "[safety][crafted]") {
  const fs::path dir = fresh_dir("crafted_csv");
  auto csv = [&](const std::string& name, const std::string& row) {
    const fs::path p = dir / name;
    std::ofstream(p) << "frame,particle,x,y\n0,1,1,2\n" << row << "\n";
    return p;
  };
  CHECK_THROWS_WITH(read_tracks_csv(csv("f.csv", "1e300,1,1,2")), Contains("line 3, column 'frame'"));
  CHECK_THROWS_WITH(read_tracks_csv(csv("p.csv", "1,1e300,1,2")), Contains("line 3, column 'particle'"));
  CHECK_THROWS_WITH(read_tracks_csv(csv("h.csv", "1,2.5,1,2")), Contains("whole number"));
  CHECK_THROWS_WITH(read_tracks_csv(csv("x.csv", "1,1,1e300,2")), Contains("column 'x'"));
  CHECK_THROWS_WITH(read_tracks_csv(csv("n.csv", "-3,1,1,2")), Contains("column 'frame'"));
}

// Inputs found by the fuzzers (fuzz/, scripts/fuzz.sh): each stays here, and in the fuzz corpus through
// tests/data/fuzz/<target>/, once its cause is fixed.
TEST_CASE("fuzz finding: a corrupt global heap behind a variable-length string attribute fails within a time bound",
          "[safety][crafted][fuzz]") {
  // Found by fuzz_tracks_h5: the collection of tracks.h5's `config` attribute zeroed; libhdf5's H5HG_read then
  // loops for ever inside H5Aread. The reader's probe in the validation worker runs out of its CPU time
  // (core/src/validation_worker.cpp): the file named, exit 2.
  const fs::path input = fs::path(GRAINFLOW_SOURCE_DIR) / "tests/data/fuzz/tracks_h5/vlstring_hhg_read_hang.h5";
  const fs::path dir = fresh_dir("fuzz_hhg");
  const auto start = std::chrono::steady_clock::now();
  const auto r = test::run_cli("kinematics '" + input.string() + "' -o '" + (dir / "f.h5").string() + "' --quiet", 60);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO(r.output);
  CHECK(r.exit_code == 2);  // 137: killed by the test's bound, the reader hung
  CHECK_THAT(r.output, Contains(input.filename().string()) && Contains("libhdf5 loops on it") &&
                           Contains("rewrite it with grainflow track"));
  CHECK(seconds < 30);
  CHECK_FALSE(fs::exists(dir / "f.h5"));
}

TEST_CASE("fuzz finding: a dataset whose element type claims 4 GB per value is refused before libhdf5 reads it",
          "[safety][crafted][fuzz]") {
  // Found by fuzz_tracks_h5: /tracks/particle's datatype became a 34,359,738,360-bit integer over 189 rows
  // stored in 1,512 bytes; H5Dread then sized its conversion buffer at 811 GB (out of memory, or a timeout
  // while it zeroed the first gigabytes).
  const fs::path input = fs::path(GRAINFLOW_SOURCE_DIR) / "tests/data/fuzz/tracks_h5/element_size_4gb_oom.h5";
  CHECK_THROWS_WITH(read_tracks_h5(input), Contains("/tracks/particle") && Contains("4294967295 bytes") &&
                                               Contains("integers of 1 to 8 bytes"));
  const fs::path dir = fresh_dir("fuzz_oom");
  const auto r = test::run_cli("kinematics '" + input.string() + "' -o '" + (dir / "f.h5").string() + "' --quiet", 60);
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("/tracks/particle"));
}

TEST_CASE("a dataset that claims more values than it stores is refused before it is read", "[safety][crafted]") {
  // Contiguous, never written: libhdf5 would return 2^20 fill values from a dataset that stores nothing.
  const fs::path dir = fresh_dir("crafted_unwritten");
  const fs::path p = crafted_tracks(dir, "unwritten.h5", "u", [&](H5::H5File&, H5::Group& g) {
    hsize_t dims[1] = {hsize_t(1) << 20};
    g.createDataSet("u", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, dims));
  });
  CHECK_THROWS_WITH(read_tracks_h5(p), Contains("/tracks/u") && Contains("stores only 0 bytes"));
}

TEST_CASE("variable-length string attributes of earlier files still read, after the probe", "[safety][fuzz]") {
  // Every writer of grainflow ≤ 0.1 wrote variable-length strings; the fuzz seed is such a file.
  const TrackTable t = read_tracks_h5(fs::path(GRAINFLOW_SOURCE_DIR) / "fuzz/corpus/tracks_h5/small.h5");
  CHECK_THAT(t.config, Contains("pixel_size_mm"));
  CHECK(t.rows() > 0);
}
