// SPDX-License-Identifier: MIT
// `grainflow reproduce`: the study's plan and case folders, resume, refusals, and the quick scale end to end
// through the real CLI (the zone forms through the camera path, metrics.json follows the schema).
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include "../support/cli_run.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/sim_file.hpp"
#include "grainflow/nscd/scenario.hpp"
#include "grainflow/nscd/simulate.hpp"
#include "grainflow/pipeline/reproduce.hpp"
#include "synthetic_sim.hpp"

using namespace grainflow;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {
const fs::path kSamples = fs::path(GRAINFLOW_SOURCE_DIR) / "data_samples";

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// standard.yaml as the lead wrote the running study's case files: comment lines removed, values edited in place.
std::string hand_written_case(const std::string& mu, const std::string& seed, const std::string& speed,
                              const std::string& every) {
  std::istringstream in(read_file(kSamples / "scenarios" / "standard.yaml"));
  std::string text, line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') text += line + "\n";
  text = std::regex_replace(text, std::regex("ball_ball: 0.4"), "ball_ball: " + mu);
  text = std::regex_replace(text, std::regex("ball_wall: 0.4"), "ball_wall: " + mu);
  text = std::regex_replace(text, std::regex("seed: 1"), "seed: " + seed);
  text = std::regex_replace(text, std::regex("speed_mm_s: 15"), "speed_mm_s: " + speed);
  text = std::regex_replace(text, std::regex("every_steps: 50"), "every_steps: " + every);
  return text;
}

/// A samples directory whose quick.yaml is tiny (600 spheres, 0.8 mm of travel): for resume and refusals.
fs::path tiny_samples() {
  const fs::path dir = test::pipeline_scratch("tiny_samples");
  fs::create_directories(dir / "scenarios");
  std::ofstream(dir / "scenarios" / "quick.yaml")
      << "box:       { length_mm: 30, height_mm: 15, thickness_mm: 3 }\n"
         "punch:     { width_mm: 10, height_mm: 10, thickness_mm: 3, speed_mm_s: 15, travel_mm: 0.8 }\n"
         "particles: { diameter_mm: 1, count: 600 }\n"
         "time:      { step: 1.25e-3, settle_time: 0.5 }\n"
         "solver:    { tolerance: 1.0e-3, max_iterations: 200, overlap_recovery: 0.1 }\n"
         "packing:   { target_fraction: 0.5, settle_friction: 0 }\n"
         "materials: { ball_ball: 0.4, ball_punch: 2.0, ball_wall: 0.2, rolling: 0, punch_rolling: 1.0 }\n"
         "output:    { every_steps: 50 }\n"
         "run:       { seed: 1, threads: 1 }\n";
  return dir;
}
}  // namespace

TEST_CASE("the standard study's cases and names are the running study's", "[pipeline][plan]") {
  pipeline::StudyOptions o;
  o.scale = pipeline::Scale::standard;
  std::vector<std::string> names;
  for (const auto& c : pipeline::study_cases(o, 15, 50)) names.push_back(c.name());
  CHECK(names == std::vector<std::string>{"mu0.4_seed1_v15", "mu0.4_seed2_v15", "mu0.4_seed3_v15", "mu0.2_seed1_v15",
                                          "mu0.8_seed1_v15", "mu0.4_seed1_v60"});
  const auto cases = pipeline::study_cases(o, 15, 50);
  CHECK(cases.back().every_steps == 12);  // the same punch travel per frame at 4× the speed
  CHECK(cases.back().speed_check);
  o.scale = pipeline::Scale::quick;
  REQUIRE(pipeline::study_cases(o, 15, 50).size() == 1);
  o.speed_check = 1;
  REQUIRE(pipeline::study_cases(o, 15, 50).size() == 2);
  o.seeds = 0, o.mu = {0.4, -1};
  REQUIRE_THROWS_WITH(pipeline::study_cases(o, 15, 50), Contains("--mu -1"));
  o.mu = {0.4, 0.4};
  REQUIRE_THROWS_WITH(pipeline::study_cases(o, 15, 50), Contains("twice"));
}

TEST_CASE("a case folder is adopted when its scenario is the study's, whatever its layout, and refused otherwise",
          "[pipeline][plan]") {
  const fs::path base = kSamples / "scenarios" / "standard.yaml";
  const pipeline::ScaleSpec spec = pipeline::scale_spec(pipeline::Scale::standard);
  pipeline::StudyOptions o;
  o.scale = pipeline::Scale::standard;
  const auto cases = pipeline::study_cases(o, 15, 50);
  const fs::path root = test::pipeline_scratch("adopt");
  for (const auto& c : cases) {
    const std::string mu = c.mu == 0.4 ? "0.4" : c.mu == 0.2 ? "0.2" : "0.8";
    const fs::path dir = root / c.name();
    fs::create_directories(dir);
    std::ofstream(dir / "scenario.yaml") << hand_written_case(mu, std::to_string(c.seed), c.speed_check ? "60" : "15",
                                                              c.speed_check ? "12" : "50");
    INFO(c.name());
    REQUIRE_NOTHROW(pipeline::adopt_case_scenario(dir, pipeline::case_scenario_yaml(base, spec, c)));
  }
  // The same folder with another μ: refused, naming the folder and the differing key.
  const fs::path dir = root / cases[0].name();
  std::ofstream(dir / "scenario.yaml") << hand_written_case("0.3", "1", "15", "50");
  REQUIRE_THROWS_WITH(pipeline::adopt_case_scenario(dir, pipeline::case_scenario_yaml(base, spec, cases[0])),
                      Contains(dir.string()) && Contains("ball_ball: 0.3") && Contains("another -o"));
  // A missing folder gets the study's scenario, which then reads back as the same scenario.
  const fs::path fresh = root / "fresh";
  pipeline::adopt_case_scenario(fresh, pipeline::case_scenario_yaml(base, spec, cases[3]));
  const nscd::Scenario s = nscd::load_scenario(fresh / "scenario.yaml");
  CHECK(s.materials.ball_ball == 0.2);
  CHECK(s.materials.ball_wall == 0.2);
  CHECK(s.materials.ball_punch == 2.0);
  CHECK(s.materials.punch_rolling == 1.0);
  CHECK(s.punch.travel_mm == 6.0);

  // The same case to another travel (--travel-mm): adopted with the new travel; sim.h5 stays, the stages computed
  // from it for the old travel go.
  fs::create_directories(fresh / "rendered");
  std::ofstream(fresh / "rendered" / "run.yaml") << "old\n";
  std::ofstream(fresh / "sim_analyses.json") << "{}\n";
  std::ofstream(fresh / "sim.h5") << "kept\n";
  auto shorter = cases[3];
  shorter.travel_mm = 1.5;
  pipeline::adopt_case_scenario(fresh, pipeline::case_scenario_yaml(base, spec, shorter));
  CHECK(nscd::load_scenario(fresh / "scenario.yaml").punch.travel_mm == 1.5);
  CHECK_FALSE(fs::exists(fresh / "rendered"));
  CHECK_FALSE(fs::exists(fresh / "sim_analyses.json"));
  CHECK(read_file(fresh / "sim.h5") == "kept\n");
}

TEST_CASE("reproduce refuses bad options with exit 2 and a message naming the option", "[pipeline][cli]") {
  const fs::path out = test::pipeline_scratch("bad_options");
  const std::pair<const char*, const char*> cases[] = {
      {"--scale huge", "--scale"},
      {"--scale quick --mu 0.4,abc", "--mu"},
      {"--scale quick --mu 0,0.4", "--mu"},
      {"--scale quick --seeds 0", "--seeds"},
      {"--scale quick --speed-check --no-speed-check", "--speed-check"},
      {"--scale quick --travel-mm 0", "--travel-mm"},
      {"--scale quick --travel-mm -1", "--travel-mm"},
      {"--scale quick --travel-mm 1e9", "--travel-mm"}};
  for (const auto& [args, option] : cases) {
    const auto r = test::run_cli("reproduce " + std::string(args) + " -o '" + out.string() + "'");
    INFO(args << ": " << r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(option));
    CHECK_FALSE(fs::exists(out / "cases"));  // refused before any work
  }
  const auto r = test::run_cli("reproduce --scale quick");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--output"));
}

TEST_CASE("reproduce refuses a case folder holding another scenario before any work", "[pipeline][cli]") {
  const fs::path samples = tiny_samples(), out = test::pipeline_scratch("mismatch");
  fs::create_directories(out / "cases" / "mu0.4_seed1_v15");
  std::string yaml = read_file(samples / "scenarios" / "quick.yaml");
  yaml.replace(yaml.find("count: 600"), 10, "count: 601");
  std::ofstream(out / "cases" / "mu0.4_seed1_v15" / "scenario.yaml") << yaml;
  const auto r =
      test::run_cli("reproduce --scale quick --samples '" + samples.string() + "' -o '" + out.string() + "'");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("mu0.4_seed1_v15") && Contains("count: 601") && Contains("another scenario"));
  CHECK_FALSE(fs::exists(out / "cases" / "mu0.4_seed1_v15" / "sim.h5"));
}

TEST_CASE("reproduce continues an incomplete sim.h5 with the library's restart and skips complete stages",
          "[pipeline][resume]") {
  const fs::path samples = tiny_samples(), out = test::pipeline_scratch("resume");
  // The case's scenario, as reproduce writes it, and its simulation stopped after 3 frames (as SIGINT would).
  pipeline::StudyOptions o;
  const auto c = pipeline::study_cases(o, 15, 50).at(0);
  const fs::path dir = out / "cases" / c.name();
  pipeline::adopt_case_scenario(
      dir, pipeline::case_scenario_yaml(samples / "scenarios" / "quick.yaml", pipeline::scale_spec(o.scale), c));
  const nscd::Scenario s = nscd::load_scenario(dir / "scenario.yaml");
  nscd::SimulateOptions part;
  part.output = dir / "sim.h5";
  part.on_frame = [](long long written) {
    if (written == 3) set_interrupt_requested(true);
  };
  REQUIRE_THROWS_AS(nscd::simulate(s, part, RunOptions{true, 1}), Interrupted);
  set_interrupt_requested(false);
  REQUIRE(SimReader(dir / "sim.h5").frame_count() == 3);

  pipeline::ReproduceParams p;
  p.output_dir = out;
  p.samples_dir = samples;
  p.command_line = "test";
  const auto first = pipeline::run_reproduce(p, RunOptions{true, 1});
  CHECK(first.simulations_run == 1);
  {
    const SimReader reader(dir / "sim.h5");
    CHECK(reader.frame_count() > 3);
    CHECK(-reader.frame(reader.frame_count() - 1).punch_bottom_y_mm >= s.punch.travel_mm - 1e-6);
  }
  const std::string metrics = read_file(out / "metrics.json");
  const auto second = pipeline::run_reproduce(p, RunOptions{true, 1});
  CHECK(second.simulations_run == 0);
  CHECK(second.stages_skipped == 5);  // simulate, render, track, kinematics, 3D analyses
  CHECK(read_file(out / "metrics.json") == metrics);
}

TEST_CASE("reproduce --scale quick forms the stagnation zone through the camera path; resume redoes nothing",
          "[pipeline][quick][validation][slow_under_asan]") {
  const fs::path out = test::pipeline_scratch("quick");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = test::run_cli("reproduce --scale quick --quiet -o '" + out.string() + "'");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(r.output);
  WARN("reproduce --scale quick: " << wall_s << " s wall");
  REQUIRE(r.exit_code == 0);
  for (const char* stage : {"] simulate", "] render", "] track", "] kinematics", "] 3D analyses", "[report]"})
    CHECK_THAT(r.output, Contains(stage));
  for (const char* f : {"index.html", "metrics.json", "figures/theta.png", "figures/layers.png", "figures/vperp.png",
                        "figures/eta.png", "figures/surface.png", "figures/column.png", "cases/mu0.4_seed1_v15/sim.h5",
                        "cases/mu0.4_seed1_v15/rendered/tracks.h5", "cases/mu0.4_seed1_v15/rendered/fields.h5",
                        "cases/mu0.4_seed1_v15/sim_analyses.json"})
    CHECK(fs::exists(out / f));

  const std::string metrics_text = read_file(out / "metrics.json");
  const auto m = nlohmann::json::parse(metrics_text);
  REQUIRE(m.at("scale") == "quick");
  REQUIRE(m.at("cases").size() == 1);
  const auto& c = m["cases"][0];
  for (const char* key :
       {"name", "mu", "seed", "speed_mm_s", "travel_mm", "theta_initial_deg", "theta_steady_deg", "stationary_steady",
        "vortex_abs_x_over_D", "vortex_y_over_D", "v_perp_peak_over_vp", "floor_speed_over_vp", "theta_windows"})
    CHECK(c.contains(key));
  CHECK(c["name"] == "mu0.4_seed1_v15");
  CHECK(c["mu"] == 0.4);
  CHECK(c["seed"] == 1);
  const auto& s = m.at("summary").at("0.4");
  for (const char* key :
       {"theta_initial_deg", "theta_steady_deg", "vortex_abs_x_over_D", "vortex_y_over_D", "v_perp_peak_over_vp"}) {
    INFO(key);
    REQUIRE(s.at(key).at("mean").is_number());
    REQUIRE(s.at(key).contains("sd"));  // null with one seed
  }
  REQUIRE(m.contains("speed_check"));
  CHECK(m["speed_check"].is_null());
  CHECK(m.at("speed_check_reason").is_string());
  REQUIRE(m.at("results").size() == 9);

  // The zone forms. Measured through this same camera path (docs/BENCHMARKS.md, "reproduce --scale quick"): the
  // flat μ = 0.4 face, which forms no zone, gives θ steady 1.2° and 0.5 stationary particles per window
  // (0–1); the sticking face of quick.yaml 6.5° and 7.5 (2–10). The floors sit between the two: above what
  // a face without a zone gives, below the zone's own window-to-window scatter (±3–4° per window).
  const double theta_steady = s["theta_steady_deg"]["mean"];
  CHECK(theta_steady > 4.0);
  CHECK(double(c["stationary_steady"]) >= 5.0);

  // Resume: nothing is simulated again and metrics.json is the same file.
  const auto again = test::run_cli("reproduce --scale quick --quiet -o '" + out.string() + "'");
  INFO(again.output);
  REQUIRE(again.exit_code == 0);
  CHECK_THAT(again.output, Contains("simulate: sim.h5 complete") && Contains("0 simulations run"));
  CHECK_THAT(again.output, !Contains("simulate ..."));
  CHECK(read_file(out / "metrics.json") == metrics_text);
}

TEST_CASE(
    "--travel-mm runs a shorter travel; metrics.json has the cost per step over it and its projection to the "
    "scale's travel, summed from sim.h5's own solver records",
    "[pipeline][cost]") {
  // tiny quick.yaml, in the paper's rescaled time (31.645 units per second): settle 0.5 / 1.25e-3 = 400 steps;
  // a step moves the punch 15 mm/s × 1.25e-3 / 31.645 s = 5.925e-4 mm, so --travel-mm 0.4 is ceil(675.1) = 676
  // steps and the scale's 0.8 mm ceil(1350.2) = 1351.
  const double mm_per_step = 15 * 1.25e-3 / nscd::kPaperTimePerSecond;
  const fs::path samples = tiny_samples(), out = test::pipeline_scratch("cost");
  pipeline::ReproduceParams p;
  p.output_dir = out;
  p.samples_dir = samples;
  p.command_line = "test";
  p.study.travel_mm = 0.4;
  pipeline::run_reproduce(p, RunOptions{true, 1});
  const auto m = nlohmann::json::parse(read_file(out / "metrics.json"));
  const auto& c = m.at("cases").at(0);
  CHECK(c.at("travel_mm").get<double>() == Approx(0.4));
  const auto& cost = c.at("cost");
  CHECK(cost.at("spheres") == 600);
  CHECK(cost.at("settle").at("steps") == 400);
  CHECK(cost.at("indentation").at("steps") == 676);
  CHECK(cost.at("first_mm").at("steps") == 676);  // the travel done is shorter than a mm: all of it
  CHECK(cost.at("first_mm_travel_mm").get<double>() == Approx(676 * mm_per_step));
  CHECK(cost.at("full_travel_mm").get<double>() == Approx(0.8));
  CHECK(cost.at("full_indentation_steps") == 1351);

  // The same sums, straight from the file.
  const auto rows = read_solver_records(out / "cases" / "mu0.4_seed1_v15" / "sim.h5");
  REQUIRE(rows.size() == 1076);
  double settle_cpu = 0, indent_cpu = 0, indent_sweeps = 0;
  for (const auto& r : rows) {
    REQUIRE(std::isfinite(r.cpu_s));
    REQUIRE(r.cpu_s >= 0);
    (r.step <= 400 ? settle_cpu : indent_cpu) += r.cpu_s;
    if (r.step > 400) indent_sweeps += r.iterations;
  }
  REQUIRE(settle_cpu > 0);  // 400 steps of 600 spheres take measurable CPU
  CHECK(cost.at("settle").at("cpu_s").get<double>() == Approx(settle_cpu).epsilon(1e-12));
  CHECK(cost.at("first_mm").at("cpu_s_per_step").get<double>() == Approx(indent_cpu / 676).epsilon(1e-12));
  CHECK(cost.at("first_mm").at("sweeps_per_step").get<double>() == Approx(indent_sweeps / 676).epsilon(1e-12));
  CHECK(cost.at("projected_cpu_s").get<double>() == Approx(settle_cpu + 1351 * indent_cpu / 676).epsilon(1e-12));
  const double capped = cost.at("first_mm").at("capped_fraction").get<double>();
  CHECK((capped >= 0 && capped <= 1));
}
