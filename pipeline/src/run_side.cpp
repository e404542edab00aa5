// SPDX-License-Identifier: MIT
#include "grainflow/pipeline/run_side.hpp"

#include <optional>

#include "grainflow/core/errors.hpp"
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

compare::Metrics compare_paths(const ComparePaths& paths, const compare::CompareParams& params,
                               const std::filesystem::path& report_dir, const RunOptions& options) {
  const compare::Side e = load_any_side(paths.experiment, params, "experiment");
  compare::Side s = load_any_side(paths.simulation, params, "simulation");
  if (!paths.sim_h5.empty()) {
    if (!std::filesystem::is_regular_file(paths.sim_h5))
      throw InputError("--sim-h5 '" + paths.sim_h5.string() + "' does not exist; give the simulation's sim.h5");
    s.sim_h5 = paths.sim_h5;
  }
  std::optional<compare::Side> s2;
  if (!paths.seed2.empty()) s2 = compare::load_side(paths.seed2, "simulation, second seed");
  return compare::compare_runs(e, s, params, report_dir, options, s2 ? &*s2 : nullptr);
}

}  // namespace grainflow::pipeline
