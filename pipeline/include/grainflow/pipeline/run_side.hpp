// SPDX-License-Identifier: MIT
#pragma once
// One side of a comparison as the report wants it: compare reads the run's tracks and run.yaml, render stacks its
// frames into the streak composite (compare reads no images).
#include <filesystem>
#include <string>

#include "grainflow/compare/report.hpp"

namespace grainflow::pipeline {

/// compare::load_side of `run` (a run directory or a tracks.h5 with run.yaml beside it) with Side::streaks, the
/// streak composite of its first `streak_frames` frames (none when the run has no frames). Throws InputError as
/// load_side and render::streak_composite do.
compare::Side load_run_side(const std::filesystem::path& run, const std::string& default_label, int streak_frames);

}  // namespace grainflow::pipeline
