// SPDX-License-Identifier: MIT
// Real recorded frames (data_samples/real/foam, a dense 2D foam) tracked by `grainflow track`, then analysed:
// no ground truth, so the checks are what can be known — most rows valid, finite values where valid, NaN where
// flagged, and the same result for 1 and 2 threads.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "../support/cli_run.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/gradients.hpp"

using namespace grainflow;
using namespace grainflow::kinematics;
namespace fs = std::filesystem;

TEST_CASE("real foam frames: tracked, then kinematics; deterministic across thread counts", "[real][cli]") {
  const fs::path dir = fs::temp_directory_path() / ("grainflow_kin_real_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "track.yaml")
      << "tracking: {diameter_px: 23, separation_px: 17, max_rim_ratio: 0}\ninput: {roi: [50, 0, 685, 430]}\n";
  std::ofstream(dir / "kin.yaml") << "velocity: {frame_span: 2}\ngradients: {diameter_px: 23}\n";
  const std::string frames = std::string(GRAINFLOW_SOURCE_DIR) + "/data_samples/real/foam";
  auto r = test::run_cli("track --quiet " + frames + " -c " + (dir / "track.yaml").string() + " -o " +
                         (dir / "tracks.h5").string());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (int threads : {1, 2}) {
    r = test::run_cli("kinematics --quiet --threads " + std::to_string(threads) + " " + (dir / "tracks.h5").string() +
                      " -c " + (dir / "kin.yaml").string() + " -o " +
                      (dir / ("f" + std::to_string(threads) + ".h5")).string());
    REQUIRE(r.exit_code == 0);
  }
  const auto a = read_fields_h5(dir / "f1.h5"), b = read_fields_h5(dir / "f2.h5");
  REQUIRE(a.particles.rows() > 3000);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < a.particles.rows(); ++i) {
    REQUIRE(a.particles.flags[i] == b.particles.flags[i]);
    const bool gv = (a.particles.flags[i] & kGradientInvalidMask) == 0;
    valid += gv;
    if (gv) {
      REQUIRE(std::isfinite(a.particles.vorticity[i]));
      REQUIRE(a.particles.vorticity[i] == b.particles.vorticity[i]);  // bit-identical
      REQUIRE(a.particles.strain_rate_invariant[i] >= 0);
    } else {
      REQUIRE(std::isnan(a.particles.dudx[i]));
    }
    if (!(a.particles.flags[i] & kStrainInvalidMask)) REQUIRE(a.particles.eta[i] == b.particles.eta[i]);
  }
  CHECK(valid > 0.9 * static_cast<double>(a.particles.rows()));
}
