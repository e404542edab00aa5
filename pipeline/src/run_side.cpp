// SPDX-License-Identifier: MIT
#include "grainflow/pipeline/run_side.hpp"

#include "grainflow/render/streaks.hpp"

namespace grainflow::pipeline {

compare::Side load_run_side(const std::filesystem::path& run, const std::string& default_label, int streak_frames) {
  compare::Side side = compare::load_side(run, default_label);
  if (!side.frames_dir.empty()) side.streaks = render::streak_composite(side.frames_dir, streak_frames);
  return side;
}

}  // namespace grainflow::pipeline
