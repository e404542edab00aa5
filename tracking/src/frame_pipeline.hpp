// SPDX-License-Identifier: MIT
#pragma once
// Private: frames decoded and located on worker threads ahead of the caller, who consumes them in sequence
// order (linking is sequential). Decoding frame k + 1 overlaps locating frame k.
#include <cstddef>
#include <functional>

#include "grainflow/tracking/features.hpp"
#include "grainflow/tracking/frames.hpp"

namespace grainflow::tracking::detail {

struct PipelineHooks {
  /// Runs right after a frame is read, in sequence order, one frame at a time (stateful alignment); may be empty.
  std::function<void(Frame&)> in_order;
  /// Aligns and locates one frame; runs on any thread, several at once.
  std::function<FeatureTable(Frame&)> locate;
  /// Receives each frame and its features in sequence order, on the calling thread.
  std::function<void(Frame&, const FeatureTable&)> consume;
};

/// Runs `hooks` over every frame of `source` on `threads` threads (the caller's one of them). At most
/// `2 × threads` frames are read but not yet consumed at any time (plus one spare buffer per thread); the most
/// there were is returned. Which thread handles a frame does not change the results: `consume` sees the same
/// frames and features in the same order for any thread count. The first error (an InputError of a frame, an
/// interrupt) stops every thread and is rethrown here.
std::size_t run_frame_pipeline(FrameSource& source, int threads, const PipelineHooks& hooks);

}  // namespace grainflow::tracking::detail
