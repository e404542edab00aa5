// SPDX-License-Identifier: MIT
// The demo, as CI runs it: `grainflow demo --short` through the real CLI, then the report and its numbers.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "../support/cli_run.hpp"
#include "grainflow/core/config.hpp"
#include "scratch.hpp"

using namespace grainflow;
namespace fs = std::filesystem;

TEST_CASE("grainflow demo --short runs the whole chain and writes a sane report", "[compare][demo]") {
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
                        "report/sim_vz.svg", "report/sim_surface.svg", "report/sim_column.svg",
                        "report/sim_plane.svg", "report/sim_eta.svg"})
    REQUIRE(fs::exists(out / f));
  std::ifstream in(out / "report" / "metrics.json");
  std::stringstream ss;
  ss << in.rdbuf();
  ConfigDocument doc = ConfigDocument::from_string(ss.str(), "metrics.json");
  double rms = -1, corr = -2, cells = 0, mean_theta = 1e9;
  doc.block("theta").get("mean_difference_deg", mean_theta);
  // Top-level scalars are not blocks: look them up in the text.
  auto number_after = [&](const std::string& key) {
    const std::string text = ss.str();
    const std::size_t at = text.find("\"" + key + "\": ");
    REQUIRE(at != std::string::npos);
    return std::stod(text.substr(at + key.size() + 4));
  };
  rms = number_after("rms_velocity_difference_over_vp");
  corr = number_after("vorticity_correlation");
  cells = number_after("common_cells");
  INFO("mean θ difference " << mean_theta << " deg, RMS " << rms << " v_p, ω correlation " << corr);
  REQUIRE(cells > 100);
  REQUIRE(std::isfinite(mean_theta));
  REQUIRE(std::abs(mean_theta) < 45.0);
  REQUIRE(rms >= 0.0);
  REQUIRE(rms < 3.0);
  REQUIRE(corr >= -1.0);
  REQUIRE(corr <= 1.0);
  std::vector<double> vz;
  doc.block("simulation_3d").get("vz_mean_abs_over_vp", vz);
  REQUIRE_FALSE(vz.empty());
  for (double v : vz) REQUIRE(v >= 0.0);
}
