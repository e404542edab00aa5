// SPDX-License-Identifier: MIT
// Real recorded sequences (data_samples/real, trackpy-examples, BSD-3): tracking runs on the files as they are,
// the feature count is stable from frame to frame and most particles are linked across most frames.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>

#include "grainflow/tracking/track.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {
const std::filesystem::path kReal = std::filesystem::path(GRAINFLOW_SOURCE_DIR) / "data_samples" / "real";

struct RealStats {
  std::size_t frames = 0, min_count = 0, max_count = 0;
  double median_count = 0;
  double long_fraction = 0;  // fraction of rows in tracks present in ≥ 80 % of the frames
};

RealStats stats_of(const TrackTable& t) {
  RealStats s;
  std::map<long long, std::size_t> per_frame;
  std::map<long long, std::size_t> per_track;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    ++per_frame[t.frame[r]];
    if (t.particle[r] >= 0) ++per_track[t.particle[r]];
  }
  std::vector<std::size_t> counts;
  for (auto& [f, n] : per_frame) counts.push_back(n);
  std::sort(counts.begin(), counts.end());
  s.frames = counts.size();
  s.min_count = counts.front();
  s.max_count = counts.back();
  s.median_count = double(counts[counts.size() / 2]);
  std::size_t long_rows = 0;
  for (auto& [p, n] : per_track)
    if (double(n) >= 0.8 * double(s.frames)) long_rows += n;
  s.long_fraction = double(long_rows) / double(t.rows());
  return s;
}

void check_stable_and_linked(const TrackTable& t, std::size_t frames, double min_features) {
  const RealStats s = stats_of(t);
  INFO("frames " << s.frames << ", features per frame " << s.min_count << ".." << s.max_count << " (median "
                 << s.median_count << "), rows in tracks covering >= 80 % of the frames: " << s.long_fraction);
  CHECK(s.frames == frames);
  CHECK(s.median_count >= min_features);
  CHECK(double(s.min_count) >= 0.95 * s.median_count);
  CHECK(double(s.max_count) <= 1.05 * s.median_count);
  CHECK(s.long_fraction >= 0.70);
}
}  // namespace

TEST_CASE("real: bulk_water (RGBA PNG, dark latex spheres in water)", "[real]") {
  auto doc = ConfigDocument::from_string(
      "camera: {pixel_size_mm: 0.000351, fps: 24}\n"  // 2.85 px per µm
      "punch: {speed_mm_s: 0}\n"
      "tracking: {diameter_px: 11, invert: true, minmass: 0.3}\n"
      "linking: {search_range_px: 5, memory: 3}\n"
      "velocity: {frame_span: 3}\n",
      "bulk_water.yaml");
  const TrackTable t = track_frames(kReal / "bulk_water", read_track_config(doc), RunOptions{true, 2});
  check_stable_and_linked(t, 10, 300);
}

TEST_CASE("real: foam (8-bit TIFF, bright bubbles bounded by dark films)", "[real]") {
  // Bubbles are about 25 px across; the ROI keeps the foam and drops the container walls and the empty bottom.
  auto doc = ConfigDocument::from_string(
      "punch: {speed_mm_s: 0}\n"
      // Bubbles are flat and about as large as the mask: their band-pass stays high on the mask's rim, as the
      // edges of a bright punch face do, so the rim rule (made for balls) is off.
      "tracking: {diameter_px: 23, separation_px: 17, max_rim_ratio: 0}\n"
      "linking: {search_range_px: 8, memory: 2}\n"
      "velocity: {frame_span: 4}\n"
      "input: {roi: [50, 0, 685, 430]}\n",
      "foam.yaml");
  const TrackTable t = track_frames(kReal / "foam", read_track_config(doc), RunOptions{true, 2});
  check_stable_and_linked(t, 9, 350);
}
