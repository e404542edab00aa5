// SPDX-License-Identifier: MIT
// The demo, as CI runs it: `grainflow demo --short` through the real CLI, then the report and its numbers.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "../support/cli_run.hpp"
#include "../support/scratch.hpp"
#include "grainflow/core/config.hpp"

using namespace grainflow;
namespace fs = std::filesystem;

TEST_CASE("grainflow demo --short runs the whole chain and writes a sane report", "[compare][demo][slow_under_asan]") {
  const fs::path out = test::scratch("demo");
  auto r = test::run_cli("demo --short --quiet -o '" + out.string() + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (const char* stage : {"[1/5]", "[2/5]", "[3/5]", "[5/5]", "report: "})
    REQUIRE(r.output.find(stage) != std::string::npos);
  for (const char* f : {"experiment/tracks.h5", "experiment/fields.h5", "simulation/sim.h5",
                        "simulation/rendered/tracks.h5", "simulation/rendered/fields.h5", "report/index.html",
                        "report/metrics.json", "report/streaks.png", "report/theta.svg",
                        // render's run.yaml names the sim.h5: the simulation-only 3D figures are there
                        "report/sim_vz.svg", "report/sim_surface.svg", "report/sim_column.svg", "report/sim_plane.svg",
                        "report/sim_eta.svg"})
    REQUIRE(fs::exists(out / f));
  std::ifstream in(out / "report" / "metrics.json");
  const auto m = nlohmann::json::parse(in);
  const double rms = m["rms_velocity_difference_over_vp"], cells = m["common_cells"];
  INFO("RMS " << rms << " v_p over " << cells << " cells; " << m["theta"].dump());
  REQUIRE(cells > 100);
  // The experiment sample was built with a wedge of tan⁻¹ 0.4 = 21.8°: the demo must read it back in every window.
  REQUIRE(m["theta"]["experiment_deg"].size() >= 3);  // 3 mm of travel, θ points of two 0.5 mm windows
  for (const auto& t : m["theta"]["experiment_deg"]) CHECK(double(t) == Approx(21.8).margin(1.5));
  REQUIRE(m["stagnation"]["window_mm"] == 0.5);
  // The simulation (data_samples/scenarios/quick.yaml, μ = 0.4) forms a stagnation zone: θ > 10° past the first
  // millimetre of travel.
  std::size_t past_first_mm = 0;
  for (std::size_t i = 0; i < m["theta"]["simulation_deg"].size(); ++i) {
    if (double(m["theta"]["simulation_Y_mm"][i]) <= 1.0) continue;
    ++past_first_mm;
    CHECK(double(m["theta"]["simulation_deg"][i]) > 10.0);
  }
  REQUIRE(past_first_mm >= 1);
  // Material with material: the cells, their rule and each side's noise floor are reported.
  REQUIRE(m["cells"]["common"] == cells);
  REQUIRE(double(m["self_consistency"]["experiment"]["rms_velocity_difference_over_vp"]) < 0.05);
  REQUIRE(rms >= 0.0);
  REQUIRE(rms < 3.0);
  REQUIRE_FALSE(m["simulation_3d"]["vz_mean_abs_over_vp"].empty());
  for (const auto& v : m["simulation_3d"]["vz_mean_abs_over_vp"]) REQUIRE(double(v) >= 0.0);
}
