// SPDX-License-Identifier: MIT
#include "grainflow/pipeline/run_side.hpp"

#include "grainflow/core/sim_frames.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "grainflow/render/streaks.hpp"

namespace grainflow::pipeline {

compare::Side load_run_side(const std::filesystem::path& run, const std::string& default_label, int streak_frames) {
  compare::Side side = compare::load_side(run, default_label);
  if (!side.frames_dir.empty()) side.streaks = render::streak_composite(side.frames_dir, streak_frames);
  return side;
}

compare::Side load_any_side(const std::filesystem::path& path, const compare::CompareParams& params,
                            const std::string& label) {
  if (detect_sim_file(path) == SimFileKind::none) return load_run_side(path, label, params.streak_frames);
  kinematics::KinematicsParams kp;
  kp.foreign = params.foreign;
  kp.foreign_given = params.foreign_given;
  return compare::side_from_simulation(*kinematics::open_simulation(path, kp), path, label);
}

}  // namespace grainflow::pipeline
