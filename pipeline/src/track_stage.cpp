// SPDX-License-Identifier: MIT
#include "track_stage.hpp"

#include <algorithm>

#include "grainflow/core/config.hpp"
#include "grainflow/core/tracks.hpp"

namespace grainflow::pipeline::detail {
namespace fs = std::filesystem;

tracking::TrackSummary track_frames_into(const fs::path& frames, const fs::path& track_yaml, const fs::path& tracks_h5,
                                         std::size_t frame_count, const RunOptions& options) {
  tracking::TrackConfig tc = tracking::read_track_config(ConfigDocument::load_file(track_yaml));
  // The paper's 15-frame span needs twice as many frames to leave velocities in the middle of a short run.
  tc.velocity.frame_span = int(std::clamp<std::size_t>(frame_count / 3, 1, std::size_t(tc.velocity.frame_span)));
  tracking::TrackSummary summary;
  const TrackTable tracks = tracking::track_frames(frames, tc, options, &summary);
  write_tracks_h5(tracks, tracks_h5);
  return summary;
}

}  // namespace grainflow::pipeline::detail
