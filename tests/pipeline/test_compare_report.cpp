// SPDX-License-Identifier: MIT
// The comparison report: zero differences for identical inputs, the θ difference's sign, bad inputs, the page in a
// headless browser, and the CLI.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "../support/cli_run.hpp"
#include "../support/scratch.hpp"
#include "../support/sim_files.hpp"
#include "grainflow/compare/report.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "grainflow/nscd/sim_file.hpp"
#include "grainflow/render/streaks.hpp"
#include "grainflow/render/synthetic_flow.hpp"

using namespace grainflow;
using namespace grainflow::compare;
using render::SyntheticRun;
using render::SyntheticRunParams;
namespace fs = std::filesystem;

namespace {

using test::scratch;

// A run directory of the analytic punch flow (frames when `frames`), cached per parameter set.
fs::path analytic_run(const std::string& name, double wedge_deg, bool frames, double pixel_size_mm = 0.1,
                      double start_penetration_mm = 0.0, std::uint64_t seed = 1) {
  fs::path dir = scratch(name);
  SyntheticRunParams p;
  p.seed = seed;
  p.flow.wedge_angle_deg = wedge_deg;
  p.frames = 20;
  p.pixel_size_mm = pixel_size_mm;
  p.view.origin_x_px = 40.0 / pixel_size_mm;
  p.view.origin_y_px = 10.0 / pixel_size_mm;
  p.width_px = int(80.0 / pixel_size_mm);
  p.height_px = int(32.0 / pixel_size_mm);
  p.view.start_penetration_mm = start_penetration_mm;
  SyntheticRun run = synthesize_run(p, frames, RunOptions{true, 1});
  write_run_directory(run, p, "analytic θ = " + std::to_string(int(wedge_deg)) + "°", dir);
  return dir;
}

// A small sim.h5: a cubic lattice (1 mm spheres, 3 layers from the glass) flowing away from under a punch that
// moves down at 20 mm/s; v_z = 0.1·v_p·sin(x) so that the |v_z| profile is not zero.
fs::path small_sim() {
  const fs::path path = scratch("small_sim.h5");
  if (fs::exists(path)) return path;
  const double vp = 20.0, dt = 0.005;
  std::vector<double> x0, y0, z0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 15; ++j)
      for (int i = -20; i <= 20; ++i) x0.push_back(i), y0.push_back(-0.5 - j), z0.push_back(0.5 + k);
  const std::size_t n = x0.size();
  nscd::SimWriter writer = nscd::SimWriter::create(
      path, test::sim_info(n, {42, 16, 3, 35, 10, 3}, vp, "# lattice test motion\n"), nscd::SimParameters{});
  std::vector<double> pos(3 * n), vel(3 * n);
  for (std::size_t i = 0; i < n; ++i) pos[3 * i] = x0[i], pos[3 * i + 1] = y0[i], pos[3 * i + 2] = z0[i];
  for (int f = 0; f < 12; ++f) {
    for (std::size_t i = 0; i < n; ++i) {
      const double x = pos[3 * i], y = pos[3 * i + 1];
      const double under = std::exp(-(x * x) / 100.0) * std::exp(y / 5.0);  // fast near the punch
      vel[3 * i] = 0.5 * vp * x / 17.5 * under, vel[3 * i + 1] = -vp * under;
      vel[3 * i + 2] = 0.1 * vp * std::sin(x);
    }
    SimFrame frame;
    frame.step = f, frame.time_s = f * dt, frame.punch_bottom_y_mm = -vp * frame.time_s;
    frame.position_mm = pos, frame.velocity_mm_s = vel;
    test::write_frame(writer, frame, vp);
    for (std::size_t i = 0; i < 3 * n; ++i)
      if (i % 3 != 2) pos[i] += dt * vel[i];  // in-plane motion only: the layers stay apart
  }
  writer.flush();
  return path;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("a report of one run against itself shows zero differences", "[compare][report]") {
  const fs::path run = analytic_run("same", 21.8, true);
  const fs::path report = scratch("same_report");
  Side e = load_side(run, "experiment"), s = load_side(run, "simulation");
  CompareParams params;
  // The streak composites come from render (compare reads no images), as pipeline::load_run_side adds them.
  e.streaks = s.streaks = render::streak_composite(e.frames_dir, params.streak_frames);
  REQUIRE(e.streaks.frames > 0);
  Metrics m = compare_runs(e, s, params, report, RunOptions{true, 1});
  REQUIRE(m.common_cells > 500);
  REQUIRE_FALSE(m.theta_difference_deg.empty());
  for (double d : m.theta_difference_deg) REQUIRE(d == 0.0);
  REQUIRE(m.mean_theta_difference_deg == 0.0);
  REQUIRE(m.rms_velocity_difference == 0.0);
  REQUIRE(m.vorticity_correlation == Approx(1.0).epsilon(1e-12));
  REQUIRE(m.strain_rate_correlation == Approx(1.0).epsilon(1e-12));
  REQUIRE(m.vortex_offset_left_d == 0.0);
  REQUIRE(m.vortex_offset_right_d == 0.0);
  REQUIRE(m.friction == Approx(0.4).epsilon(1e-3));  // tan 21.8°
  for (const char* f :
       {"index.html", "metrics.json", "streaks.png", "theta.png", "theta.svg", "vorticity.png", "vorticity.svg",
        "strain_rate.png", "strain_rate.svg", "layers.png", "layers.svg", "eta.png", "eta.svg"})
    REQUIRE(fs::file_size(report / f) > 100);
  const auto json = nlohmann::json::parse(slurp(report / "metrics.json"));
  REQUIRE(json["schema_version"] == 2);
  REQUIRE(json["rms_velocity_difference_over_vp"] == 0.0);
  REQUIRE(json["theta"]["mean_difference_deg"] == 0.0);
  REQUIRE(json["theta"]["difference_deg"].size() == m.theta_difference_deg.size());
  REQUIRE(json["theta"]["experiment_sd_deg"].size() == m.theta_experiment.size());
  // Cells with material on both sides, the rule that made them, and the configuration behind the numbers.
  REQUIRE(json["cells"]["common"] == m.common_cells);
  REQUIRE(json["cells"]["experiment"] == m.cells_experiment);
  REQUIRE(json["cells"]["min_particles_per_frame"] == 0.5);
  REQUIRE(json["stagnation"]["method"] == "flank");
  REQUIRE(json["stagnation"]["stationary_fraction"] == 0.05);
  // The noise floor: the split halves of one run agree closely but not exactly.
  REQUIRE(m.self_experiment.cells > 500);
  CHECK(m.self_experiment.rms_velocity_difference < 0.05);
  CHECK(m.self_experiment.vorticity_correlation > 0.9);
  REQUIRE(json["self_consistency"]["experiment"]["cells"] == m.self_experiment.cells);
  // The page is self-contained: every figure is a data URI, nothing points to the network.
  const std::string html = slurp(report / "index.html");
  REQUIRE(html.find("http://") == std::string::npos);
  REQUIRE(html.find("https://") == std::string::npos);
  // (std::regex overflows its stack on megabytes of base64: count by hand.)
  std::size_t count = 0;
  for (std::size_t at = html.find("<img class=\"figure\""); at != std::string::npos;
       at = html.find("<img class=\"figure\"", at + 1)) {
    const std::size_t src = html.find("src=\"data:image/", at);
    REQUIRE(src != std::string::npos);
    REQUIRE(src < html.find(">", at));  // the src of this very <img>
    ++count;
  }
  REQUIRE(count == 6);
}

TEST_CASE("a second seed of the simulation gives the seed-to-seed noise floor", "[compare][report][slow_under_asan]") {
  const fs::path a = analytic_run("seed_a", 21.8, false), b = analytic_run("seed_b", 21.8, false, 0.1, 0.0, 2);
  const Side e = load_side(a, "experiment"), s = load_side(a, "simulation"), s2 = load_side(b, "seed 2");
  const fs::path report = scratch("seeds_report");
  const Metrics m = compare_runs(e, s, CompareParams{}, report, RunOptions{true, 1}, &s2);
  REQUIRE(m.seed_to_seed_present);
  INFO("seed to seed: RMS " << m.seed_to_seed.rms_velocity_difference << " v_p, ω r "
                            << m.seed_to_seed.vorticity_correlation << ", θ " << m.seed_to_seed_theta_difference_deg
                            << " deg over " << m.seed_to_seed.cells);
  // Another packing of the same analytic flow: the fields agree closely but not exactly, θ within its resolution.
  REQUIRE(m.seed_to_seed.cells > 500);
  CHECK(m.seed_to_seed.rms_velocity_difference > 0.0);
  CHECK(m.seed_to_seed.rms_velocity_difference < 0.1);
  CHECK(m.seed_to_seed.vorticity_correlation > 0.8);
  CHECK(std::abs(m.seed_to_seed_theta_difference_deg) < 1.5);
  const auto json = nlohmann::json::parse(slurp(report / "metrics.json"));
  REQUIRE(json["self_consistency"]["simulation_seeds"]["cells"] == m.seed_to_seed.cells);
}

TEST_CASE("labels with quotes, tabs and markup give valid JSON, escaped HTML and a working plot", "[compare][report]") {
  const fs::path run = analytic_run("labels", 21.8, false);
  Side e = load_side(run, "experiment"), s = load_side(run, "simulation");
  e.label = "O'Brien \"run\"\t<b>1</b> & co";
  const fs::path report = scratch("labels_report");
  compare_runs(e, s, CompareParams{}, report, RunOptions{true, 1});
  const auto json = nlohmann::json::parse(slurp(report / "metrics.json"));
  REQUIRE(json["experiment"]["label"] == e.label);
  const std::string html = slurp(report / "index.html");
  REQUIRE(html.find("O&#39;Brien &quot;run&quot;") != std::string::npos);
  REQUIRE(html.find("&lt;b&gt;1&lt;/b&gt; &amp; co") != std::string::npos);
  // An output folder whose name has a quote and a space: gnuplot runs from an argument vector.
  const fs::path odd = scratch("o'brien report");
  compare_runs(e, s, CompareParams{}, odd, RunOptions{true, 1});
  REQUIRE(fs::file_size(odd / "theta.svg") > 100);
}

TEST_CASE("a steeper stagnation zone on the simulation side gives a larger base angle θ",
          "[compare][report][slow_under_asan]") {
  // Stand-in for μ: the analytic flow's wedge (flanks at 18° and 26° to the punch face, ground-truth tracks).
  // Each side's θ must be the built angle within 1.5° in every window, and so their difference +8°.
  const fs::path low = analytic_run("theta_low", 18.0, false), high = analytic_run("theta_high", 26.0, false);
  Metrics m = compare_runs(load_side(low, "exp"), load_side(high, "sim"), CompareParams{}, scratch("theta_report"),
                           RunOptions{true, 1});
  INFO("mean θ difference " << m.mean_theta_difference_deg);
  REQUIRE(m.theta_experiment.size() >= 3);
  for (const ThetaPoint& t : m.theta_experiment) CHECK(t.theta_deg == Approx(18.0).margin(1.5));
  for (const ThetaPoint& t : m.theta_simulation) CHECK(t.theta_deg == Approx(26.0).margin(1.5));
  REQUIRE_FALSE(m.theta_difference_deg.empty());
  REQUIRE(m.mean_theta_difference_deg == Approx(8.0).margin(2.0));
  for (double d : m.theta_difference_deg) REQUIRE(d > 0.0);
  REQUIRE(m.rms_velocity_difference > 0.01);
  REQUIRE(m.vorticity_correlation < 1.0);
}

TEST_CASE("the report's θ(Y) and vortex centres are what kinematics computes on the same tracks",
          "[compare][report][slow_under_asan]") {
  const fs::path run = analytic_run("theta_low", 18.0, false);
  const Side side = load_side(run, "exp");
  CompareParams params;
  Metrics m = compare_runs(side, side, params, scratch("kinematics_report"), RunOptions{true, 1});
  // The kinematics stage run by hand, as `grainflow kinematics` would with this geometry.
  kinematics::KinematicsParams kp;
  kp.punch.speed_mm_s = std::abs(side.tracks.punch_speed_mm_s);
  kp.punch.width_mm = side.punch_width_mm > 0 ? side.punch_width_mm : 35.0;
  kp.gradients.diameter_px = params.ball_diameter_mm / side.tracks.pixel_size_mm;
  kp.geometry.punch_bottom_px = {side.view.origin_x_px, side.view.origin_y_px};
  kp.stagnation = params.stagnation;
  const kinematics::Fields k = kinematics::compute_fields(side.tracks, kp, RunOptions{true, 1});
  REQUIRE_FALSE(k.theta.empty());
  REQUIRE(m.theta_experiment.size() == k.theta.size());
  for (std::size_t i = 0; i < k.theta.size(); ++i) {
    REQUIRE(m.theta_experiment[i].theta_deg == k.theta[i].theta_deg);
    REQUIRE(m.theta_experiment[i].penetration_mm == Approx(k.theta[i].penetration_mm + side.view.start_penetration_mm));
  }
  // Vortex centres: the mean of kinematics' valid windows, X·D and Y·D in mm.
  const double D = 0.5 * kp.punch.width_mm;
  double lx = 0, ly = 0, rx = 0, ry = 0;
  int nl = 0, nr = 0;
  for (const kinematics::VortexWindow& w : k.vortices) {
    if (w.left_valid) lx += w.left_X, ly += w.left_Y, ++nl;
    if (w.right_valid) rx += w.right_X, ry += w.right_Y, ++nr;
  }
  REQUIRE(nl > 0);
  REQUIRE(nr > 0);
  REQUIRE(m.vortex_experiment.left.found);
  REQUIRE(m.vortex_experiment.right.found);
  CHECK(m.vortex_experiment.left.x_mm == Approx(lx / nl * D));
  CHECK(m.vortex_experiment.left.y_mm == Approx(ly / nl * D));
  CHECK(m.vortex_experiment.right.x_mm == Approx(rx / nr * D));
  CHECK(m.vortex_experiment.right.y_mm == Approx(ry / nr * D));
  // The analytic flow is mirror-symmetric: so are the centres.
  CHECK(m.vortex_experiment.left.x_mm == Approx(-m.vortex_experiment.right.x_mm).margin(1.0));
  CHECK(m.vortex_experiment.left.y_mm == Approx(m.vortex_experiment.right.y_mm).margin(1.0));
  // A fields.h5 in the run directory may have been made with other stagnation keys: it is not used, so that the
  // comparison's one stagnation block decides.
  const fs::path with_fields = scratch("run_with_fields");
  fs::remove_all(with_fields);
  fs::copy(run, with_fields, fs::copy_options::recursive);
  kinematics::Fields k2 = k;
  for (kinematics::ThetaAverage& t : k2.theta) t.theta_deg += 1.0;
  kinematics::write_fields_h5(k2, with_fields / "fields.h5");
  const kinematics::Fields read =
      side_kinematics(load_side(with_fields, "exp"), params, kp.punch.width_mm, RunOptions{true, 1});
  REQUIRE(read.theta.size() == k.theta.size());
  REQUIRE(read.theta.front().theta_deg == k.theta.front().theta_deg);
}

TEST_CASE("with the simulation's sim.h5 the report shows kinematics' 3D analyses",
          "[compare][report][slow_under_asan]") {
  const fs::path run = analytic_run("good", 21.8, false);
  Side sim = load_side(run, "simulation");
  sim.sim_h5 = small_sim();
  const fs::path report = scratch("sim3d_report");
  const Metrics m = compare_runs(load_side(run, "experiment"), sim, CompareParams{}, report, RunOptions{true, 1});
  const Simulation3d& d = m.simulation_3d;
  REQUIRE(d.present);
  kinematics::KinematicsParams kp;
  const kinematics::Fields k = kinematics::compute_fields_sim(sim.sim_h5, kp, RunOptions{true, 1});
  REQUIRE(d.vz_z_mm == k.vz.z_mm);
  REQUIRE(d.vz_mean_abs_over_vp == k.vz.mean_abs_vz_over_vp);
  REQUIRE(d.vz_mean_abs_over_vp.size() == 3);
  // |v_z|/v_p = 0.1·|sin x| over x = −20 … 20 mm: mean 0.1·(2/π) roughly, in every plane.
  for (double v : d.vz_mean_abs_over_vp) REQUIRE(v == Approx(0.1 * 2 / M_PI).margin(0.01));
  REQUIRE(d.surface_particles == k.surface_layer.particle.size());
  REQUIRE(d.surface_particles > 0);
  REQUIRE(d.column_particles == k.column.particle.size());
  REQUIRE(d.column_particles > 0);
  REQUIRE(d.column_mean_dy_mm < 0.0);  // the column under the punch is pushed down
  REQUIRE(d.plane_particles == k.plane.particle.size());
  REQUIRE(d.eta_particles > 0);
  REQUIRE(d.eta_max > 0.0);
  for (const char* f :
       {"sim_vz.svg", "sim_surface.svg", "sim_column.svg", "sim_plane.svg", "sim_eta.svg", "sim_eta.png"})
    REQUIRE(fs::file_size(report / f) > 100);
  const std::string json = slurp(report / "metrics.json");
  REQUIRE(nlohmann::json::parse(json)["simulation_3d"]["vz_mean_abs_over_vp"].size() == 3);
  REQUIRE(slurp(report / "index.html").find("id=\"fig-sim_eta\"") != std::string::npos);
}

TEST_CASE("bad inputs give a clear InputError and no report", "[compare][report]") {
  const fs::path good = analytic_run("good", 21.8, false);
  const fs::path report = scratch("bad_report");
  CompareParams params;
  auto no_report = [&] { REQUIRE_FALSE(fs::exists(report)); };

  SECTION("missing run") {
    REQUIRE_THROWS_WITH(load_side(scratch("nothing_here"), "exp"), Catch::Contains("does not exist"));
  }
  SECTION("run directory without tracks.h5") {
    const fs::path dir = scratch("no_tracks");
    fs::create_directories(dir);
    REQUIRE_THROWS_WITH(load_side(dir, "exp"), Catch::Contains("has no tracks.h5"));
  }
  SECTION("tracks without run.yaml") {
    fs::path dir = scratch("no_yaml");
    fs::create_directories(dir);
    fs::copy_file(good / "tracks.h5", dir / "tracks.h5");
    REQUIRE_THROWS_WITH(load_side(dir / "tracks.h5", "exp"), Catch::Contains("run.yaml' is missing"));
  }
  SECTION("empty tracks") {
    fs::path dir = scratch("empty");
    fs::create_directories(dir);
    TrackTable empty;
    empty.punch_speed_mm_s = 0.2;
    write_tracks_h5(empty, dir / "tracks.h5");
    fs::copy_file(good / "run.yaml", dir / "run.yaml");
    REQUIRE_THROWS_WITH(load_side(dir, "exp"), Catch::Contains("has no tracked particles"));
  }
  SECTION("different scales") {
    const fs::path other = analytic_run("scale", 21.8, false, 0.12);
    REQUIRE_THROWS_WITH(compare_runs(load_side(good, "e"), load_side(other, "s"), params, report, RunOptions{true, 1}),
                        Catch::Contains("different scales") && Catch::Contains("0.12000 mm/px"));
    no_report();
  }
  SECTION("no overlapping penetration range") {
    const fs::path later = analytic_run("later", 21.8, false, 0.1, 50.0);
    REQUIRE_THROWS_WITH(compare_runs(load_side(good, "e"), load_side(later, "s"), params, report, RunOptions{true, 1}),
                        Catch::Contains("no overlapping penetration range"));
    no_report();
  }
}

TEST_CASE("every figure of the report loads in headless Chromium", "[compare][report][chromium][slow_under_asan]") {
  const fs::path run = analytic_run("browser", 21.8, true);
  const fs::path report = scratch("browser_report");
  Side sim = load_side(run, "simulation"), exp = load_side(run, "experiment");
  sim.sim_h5 = small_sim();  // the five simulation-only 3D figures too
  // The streak composites come from render (compare reads no images), as pipeline::load_run_side adds them.
  exp.streaks = sim.streaks = render::streak_composite(exp.frames_dir, CompareParams{}.streak_frames);
  compare_runs(exp, sim, CompareParams{}, report, RunOptions{true, 1});
  const fs::path profile = scratch("chromium_profile");
  fs::create_directories(profile);
  const std::string cmd =
      "timeout 180 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--virtual-time-budget=10000 --user-data-dir='" +
      profile.string() + "' --dump-dom 'file://" + (report / "index.html").string() + "' 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe);
  std::string dom;
  char buf[4096];
  while (fgets(buf, sizeof buf, pipe)) dom += buf;
  pclose(pipe);
  std::smatch loaded, total;
  REQUIRE(std::regex_search(dom, loaded, std::regex("data-figures-loaded=\"([0-9]+)\"")));
  REQUIRE(std::regex_search(dom, total, std::regex("data-figures-total=\"([0-9]+)\"")));
  REQUIRE(total[1] == "11");
  REQUIRE(loaded[1] == total[1]);
}

TEST_CASE("grainflow compare: report from the CLI, exit 2 and no report on bad input", "[compare][cli]") {
  const fs::path run = analytic_run("cli", 21.8, false);
  const fs::path report = scratch("cli_report");
  auto r = test::run_cli("compare --quiet --experiment '" + run.string() + "' --simulation '" + run.string() +
                         "' -o '" + report.string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  REQUIRE(fs::exists(report / "index.html"));
  REQUIRE(fs::exists(report / "metrics.json"));
  const fs::path bad_report = scratch("cli_bad_report");
  auto bad = test::run_cli("compare --quiet --experiment '" + run.string() + "' --simulation /nonexistent/run -o '" +
                           bad_report.string() + "'");
  INFO(bad.output);
  REQUIRE(bad.exit_code == 2);
  REQUIRE(bad.output.find("/nonexistent/run' does not exist") != std::string::npos);
  REQUIRE_FALSE(fs::exists(bad_report));
  // --sim-h5: a missing file is exit 2; a real one adds the 3D figures.
  auto no_sim = test::run_cli("compare --quiet --experiment '" + run.string() + "' --simulation '" + run.string() +
                              "' --sim-h5 /nonexistent/sim.h5 -o '" + bad_report.string() + "'");
  INFO(no_sim.output);
  REQUIRE(no_sim.exit_code == 2);
  REQUIRE(no_sim.output.find("--sim-h5 '/nonexistent/sim.h5' does not exist") != std::string::npos);
  REQUIRE_FALSE(fs::exists(bad_report));
  auto with_sim = test::run_cli("compare --quiet --experiment '" + run.string() + "' --simulation '" + run.string() +
                                "' --sim-h5 '" + small_sim().string() + "' -o '" + report.string() + "'");
  INFO(with_sim.output);
  REQUIRE(with_sim.exit_code == 0);
  REQUIRE(fs::file_size(report / "sim_vz.svg") > 100);
}
