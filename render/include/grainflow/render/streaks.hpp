// SPDX-License-Identifier: MIT
#pragma once
// Streak composites: the per-pixel maximum of a run's consecutive punch-frame images. Bright balls trace their
// pathlines (the paper's streaklines) and the stagnation zone under the punch stays sharp. compare draws them
// into its report (core/run_view.hpp's StreakComposite is the hand-over).
#include <filesystem>

#include "grainflow/core/run_view.hpp"

namespace grainflow::render {

/// Per-pixel maximum of the first `count` frames (≥ 1) of `frames_dir` (PNG or TIFF, natural order), as 8-bit
/// grey (intensity · 255, rounded). Empty when the directory has no readable images. Throws InputError naming
/// a frame whose size differs from the first one's.
StreakComposite streak_composite(const std::filesystem::path& frames_dir, int count);

}  // namespace grainflow::render
