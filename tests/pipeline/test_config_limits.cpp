// SPDX-License-Identifier: MIT
// Every numeric key has a finite range that the config reader enforces, naming the key (issue 12, point 3),
// and config files that are too large, malformed or given twice are exit-2 input (point 4).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>

#include "../support/cli_run.hpp"
#include "../support/nscd_scenarios.hpp"
#include "grainflow/compare/report.hpp"
#include "grainflow/core/config.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "grainflow/nscd/scenario.hpp"
#include "grainflow/render/render.hpp"
#include "grainflow/tracking/track.hpp"

using namespace grainflow;
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

namespace {
struct Reader {
  const char* name;
  std::string base;  ///< YAML the key is added to (a complete, valid document)
  std::function<void(const ConfigDocument&)> read;
  std::vector<std::pair<std::string, std::string>> keys;  ///< block (maybe "a.b"), key
};

/// `base` with `block.key: value` added (a nested "render.look" block becomes render: { look: {...} }).
std::string with_key(const std::string& base, const std::string& block, const std::string& key,
                     const std::string& value) {
  const auto dot = block.find('.');
  if (dot == std::string::npos) return base + block + ": { " + key + ": " + value + " }\n";
  return base + block.substr(0, dot) + ": { " + block.substr(dot + 1) + ": { " + key + ": " + value + " } }\n";
}

std::vector<Reader> readers() {
  const auto tracking = [](const ConfigDocument& d) { tracking::read_track_config(d); };
  const auto kin = [](const ConfigDocument& d) { kinematics::read_kinematics_params(d); };
  const auto scenario = [](const ConfigDocument& d) { nscd::read_scenario(d); };
  const auto rend = [](const ConfigDocument& d) { render::read_render_params(d, CameraSpec{}); };
  const auto comp = [](const ConfigDocument& d) { compare::read_compare_params(d); };
  // Scenario keys are tested on a scenario without their block (the micro scenario defines some blocks).
  return {
      {"track",
       "",
       tracking,
       {{"camera", "pixel_size_mm"},
        {"camera", "fps"},
        {"punch", "speed_mm_s"},
        {"punch", "width_mm"},
        {"tracking", "diameter_px"},
        {"tracking", "minmass"},
        {"tracking", "separation_px"},
        {"tracking", "refine_radius_px"},
        {"tracking", "noise_size_px"},
        {"linking", "search_range_px"},
        {"linking", "memory"},
        {"linking", "max_subnet_size"},
        {"linking", "adaptive_stop_px"},
        {"linking", "predictor_radius_px"},
        {"velocity", "frame_span"},
        {"input", "first"},
        {"input", "last"},
        {"input", "step"}}},
      {"kinematics",
       "",
       kin,
       {{"gradients", "diameter_px"},
        {"gradients", "max_edge_d"},
        {"gradients", "max_circumradius_d"},
        {"strain", "cutoff_d"},
        {"strain", "lag_frames"},
        {"strain", "min_neighbours"},
        {"geometry", "start_frame"},
        {"stagnation", "threshold_d"},
        {"stagnation", "depth_D"},
        {"vortices", "search_radius_D"},
        {"vortices", "smoothing_d"},
        {"vortices", "grid_spacing_d"},
        {"layers", "count"},
        {"layers", "width_d"},
        {"layers", "bin_D"},
        {"layers", "half_range_D"},
        {"grid", "spacing_d"},
        {"slab3d", "slab_width_d"},
        {"slab3d", "z_bin_d"},
        {"slab3d", "surface_layer_d"},
        {"slab3d", "column_half_width_d"},
        {"slab3d", "plane_angle_deg"},
        {"slab3d", "plane_width_d"}}},
      {"scenario",
       "box: { length_mm: 20, height_mm: 20, thickness_mm: 4 }\nparticles: { count: 20 }\n"
       "punch: { width_mm: 5, height_mm: 5, thickness_mm: 4, travel_mm: 1 }\n",
       scenario,
       {{"materials", "ball_ball"},
        {"materials", "ball_punch"},
        {"materials", "ball_wall"},
        {"gravity", "g_m_s2"},
        {"time", "step"},
        {"time", "settle_time"},
        {"solver", "tolerance"},
        {"solver", "max_iterations"},
        {"solver", "overlap_recovery"},
        {"solver", "relaxation"},
        {"packing", "target_fraction"},
        {"packing", "max_sweeps"},
        {"packing", "settle_friction"},
        {"output", "every_steps"},
        {"camera", "pixel_size_mm"},
        {"camera", "fps"},
        {"camera", "slab_center_mm"},
        {"camera", "slab_thickness_mm"},
        {"run", "seed"},
        {"run", "threads"}}},
      {"render",
       "",
       rend,
       {{"camera", "slab_thickness_mm"},
        {"camera", "pixel_size_mm"},
        {"camera", "fps"},
        {"camera", "slab_center_mm"},
        {"render", "seed"},
        {"render.look", "highlight"},
        {"render.look", "highlight_sigma"},
        {"render.look", "ball"},
        {"render.look", "rim_darkening"},
        {"render.look", "background"},
        {"render.look", "vignetting"},
        {"render.look", "noise"},
        {"render.look", "bit_depth"},
        {"render.look", "blur_px"}}},
      {"compare",
       "",
       comp,
       {{"compare", "grid_mm"},
        {"compare", "min_samples"},
        {"compare", "window_mm"},
        {"compare", "stationary_d"},
        {"compare", "streak_frames"},
        {"compare", "ball_diameter_mm"},
        {"compare", "punch_width_mm"},
        {"compare", "friction"}}},
  };
}
}  // namespace

TEST_CASE("infinite, NaN and huge values of every numeric key are refused, naming the key", "[config][limits]") {
  for (const Reader& r : readers()) {
    REQUIRE_NOTHROW(r.read(ConfigDocument::from_string(r.base, "base.yaml")));
    for (const auto& [block, key] : r.keys)
      for (const char* value : {".inf", "-.inf", ".nan", "1e300", "-1e300"}) {
        const std::string yaml = with_key(r.base, block, key, value);
        INFO(r.name << ": " << yaml);
        const std::string leaf = block.substr(block.rfind('.') + 1);
        REQUIRE_THROWS_WITH(r.read(ConfigDocument::from_string(yaml, "cfg.yaml")),
                            Contains(leaf + "." + key) || Contains(key));
        REQUIRE_THROWS_AS(r.read(ConfigDocument::from_string(yaml, "cfg.yaml")), ConfigError);
      }
  }
}

TEST_CASE("list-valued keys hold finite numbers in range", "[config][limits]") {
  CHECK_THROWS_WITH(
      render::read_render_params(ConfigDocument::from_string("camera: { field_of_view_mm: [1e300, 5] }\n", "r.yaml"),
                                 CameraSpec{}),
      Contains("camera.field_of_view_mm"));
  CHECK_THROWS_WITH(render::read_render_params(
                        ConfigDocument::from_string("camera: { center_mm: [.inf, 0] }\n", "r.yaml"), CameraSpec{}),
                    Contains("camera.center_mm"));
  CHECK_THROWS_WITH(
      tracking::read_track_config(ConfigDocument::from_string("input: { roi: [2147483647, 0, 1, 1] }\n", "t.yaml")),
      Contains("input.roi"));
}

TEST_CASE("a speed or step that makes more than 1e9 steps is refused before anything runs", "[config][limits]") {
  std::string slow = test::micro_scenario_yaml(5), tiny_step = slow;
  slow.replace(slow.find("speed_mm_s: 15"), 14, "speed_mm_s: 1e-6");  // in range, but > 1e9 steps
  slow.replace(slow.find("step: 2.0e-3"), 12, "step: 1e-6");
  CHECK_THROWS_WITH(nscd::scenario_from_string(slow, "s.yaml"), Contains("punch.speed_mm_s") && Contains("1e9"));
  tiny_step.replace(tiny_step.find("step: 2.0e-3"), 12, "step: 1e-300");
  CHECK_THROWS_WITH(nscd::scenario_from_string(tiny_step, "s.yaml"), Contains("time.step"));
}

TEST_CASE("config files: size cap, directories, non-scalar keys and duplicate blocks are errors", "[config]") {
  const fs::path dir = fs::temp_directory_path() / ("grainflow_cfg_limits_" + std::to_string(getpid()));
  fs::create_directories(dir);
  {
    // 50 MB would take minutes and gigabytes in yaml-cpp: refused after reading 1 MiB.
    std::ofstream big(dir / "big.yaml");
    big << "tracking:\n  list: [";
    const std::string chunk(4096, '1');
    for (int i = 0; i < 1024; ++i) big << chunk << ",";
    big << "1]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(ConfigDocument::load_file(dir / "big.yaml"), Contains("larger than"));
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 5.0);
  CHECK_THROWS_WITH(ConfigDocument::load_file(dir), Contains("is a directory"));
  CHECK_THROWS_WITH(ConfigDocument::from_string("{a: 1}: 2\n", "m.yaml"),
                    Contains("m.yaml:1") && Contains("plain name"));
  CHECK_THROWS_WITH(ConfigDocument::from_string("tracking: { diameter_px: 15 }\ntracking: { minmass: 3 }\n", "d.yaml"),
                    Contains("d.yaml:2") && Contains("'tracking' is given twice"));
  CHECK_THROWS_WITH(ConfigDocument::from_string("tracking: { minmass: 1, minmass: 2 }\n", "k.yaml"),
                    Contains("'minmass' is given twice"));

  // Through the CLI: exit 2 and the file named, never 1.
  std::ofstream(dir / "mapkey.yaml") << "tracking:\n  {a: 1}: 2\n";
  for (const std::string cfg : {(dir / "big.yaml").string(), dir.string(), (dir / "mapkey.yaml").string()}) {
    const auto r = test::run_cli("kinematics /nonexistent.csv -c '" + cfg + "' -o '" + (dir / "f.h5").string() + "'");
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Contains(cfg));
  }
}

TEST_CASE("--threads is bounded and --roi cannot overflow", "[config][limits][cli]") {
  auto r = test::run_cli("kinematics /nonexistent.csv -o /tmp/x.h5 --threads 100000");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--threads"));
  r = test::run_cli("track /nonexistent -o /tmp/x.h5 --roi 2147483647,0,1,1");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Contains("--roi"));
}
