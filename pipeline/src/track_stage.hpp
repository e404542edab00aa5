// SPDX-License-Identifier: MIT
#pragma once
// The tracking stage of a rendered run, as the demo and `reproduce` run it. Private to pipeline.
#include <cstddef>
#include <filesystem>

#include "grainflow/core/progress.hpp"
#include "grainflow/tracking/track.hpp"

namespace grainflow::pipeline::detail {

/// Track `frames` with the tracking config `track_yaml` (e.g. a run directory's frames/ and track.yaml, as
/// render::render_frames writes them) into `tracks_h5`, atomically. The velocity span is the config's (paper:
/// 15 frames) but at most a third of `frame_count`, so that a short run keeps velocities in its middle.
tracking::TrackSummary track_frames_into(const std::filesystem::path& frames, const std::filesystem::path& track_yaml,
                                         const std::filesystem::path& tracks_h5, std::size_t frame_count,
                                         const RunOptions& options);

}  // namespace grainflow::pipeline::detail
