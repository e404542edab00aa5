// SPDX-License-Identifier: MIT
// Pinned behaviour: tracking the experiment sample gives the committed golden tracks (scripts/make_goldens.sh
// regenerates them when a change of results is intended), at one and at two threads.
#include <cmath>

#include <catch2/catch.hpp>

#include "grainflow/core/config.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/tracking/track.hpp"

using namespace grainflow;

TEST_CASE("tracking the experiment sample reproduces data_samples/golden/tracks.csv", "[golden]") {
  const std::filesystem::path samples = std::filesystem::path(GRAINFLOW_SOURCE_DIR) / "data_samples";
  const TrackTable golden = read_tracks_csv(samples / "golden" / "tracks.csv");
  REQUIRE(golden.rows() > 1000);  // about 220 balls in the region, over 10 frames
  const tracking::TrackConfig config =
      tracking::read_track_config(ConfigDocument::load_file(samples / "golden" / "track.yaml"));
  const int threads = GENERATE(1, 2);
  INFO("threads: " << threads);
  RunOptions run;
  run.threads = threads;
  run.quiet = true;
  const TrackTable t = tracking::track_frames(samples / "experiment" / "frames", config, run, nullptr);
  REQUIRE(t.rows() == golden.rows());
  // 1e-5 px: the CSV keeps 10 significant digits (1e-7 px here), and GCC 12 against clang 14 (the sanitizer
  // build) differ by up to 1.3e-6 px (velocities) even with -ffp-contract=off; real changes of the tracker move
  // positions by far more (its accuracy is 0.02 px).
  std::size_t identity_mismatches = 0, position_mismatches = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.frame[i] != golden.frame[i] || t.particle[i] != golden.particle[i]) ++identity_mismatches;
    double d = std::max(std::abs(t.x[i] - golden.x[i]), std::abs(t.y[i] - golden.y[i]));
    // Velocities are NaN at the ends of a track, in both.
    for (const auto& [a, b] : {std::pair{t.u[i], golden.u[i]}, std::pair{t.v[i], golden.v[i]}})
      d = std::max(d, std::isnan(a) && std::isnan(b) ? 0.0 : std::abs(a - b));
    worst = std::max(worst, d);
    if (!(d <= 1e-5)) ++position_mismatches;
  }
  INFO("worst position difference " << worst << " px");
  CHECK(identity_mismatches == 0);
  CHECK(position_mismatches == 0);
}
