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

/// Any side compare takes: a run directory or tracks.h5 (tracked images, load_run_side with
/// params.streak_frames), or a simulation file itself (sim.h5, a LAMMPS/LIGGGHTS H5MD file or dump read with
/// params.foreign), seen without rendering (compare::side_from_simulation). Throws InputError naming `path`.
compare::Side load_any_side(const std::filesystem::path& path, const compare::CompareParams& params,
                            const std::string& label);

/// The inputs of `grainflow compare`.
struct ComparePaths {
  std::filesystem::path experiment;  ///< any side load_any_side takes
  std::filesystem::path simulation;  ///< any side load_any_side takes
  std::filesystem::path sim_h5;      ///< empty: run.yaml's sim_h5 of the simulation side, if any
  std::filesystem::path seed2;       ///< empty: no seed-to-seed noise floor; else a run directory or tracks.h5
};

/// Loads both sides (and the second seed) and writes the comparison report to `report_dir`
/// (compare::compare_runs). Throws InputError naming the path that cannot be used.
compare::Metrics compare_paths(const ComparePaths& paths, const compare::CompareParams& params,
                               const std::filesystem::path& report_dir, const RunOptions& options);

}  // namespace grainflow::pipeline
