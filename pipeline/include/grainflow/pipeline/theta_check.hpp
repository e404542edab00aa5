// SPDX-License-Identifier: MIT
#pragma once
#include "grainflow/core/paper.hpp"
// The closed loop that validates θ: the library's analytic punch flow with a wedge of known base angle, drawn into
// camera frames, tracked, and analysed by the kinematics stage — the whole path a user's recording takes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "grainflow/core/progress.hpp"
#include "grainflow/kinematics/flow_features.hpp"

namespace grainflow::pipeline {

/// One closed-loop run. Geometry: a 1 mm ball diameter, a punch of `punch_width_mm`, the field of view two punch
/// widths wide and 2 D + 2 mm deep below the face, the punch travelling 0.1 mm per frame.
struct ThetaLoopParams {
  double wedge_angle_deg = 21.8;                 ///< the built θ
  double transition_d = 4.0;                     ///< ℓ of the analytic flow, in ball diameters
  int windows = 3;                               ///< windows of stagnation.window_mm in the run
  double noise = 0.015;                          ///< sensor noise, fraction of full scale
  double pixel_size_mm = 0.08;                   ///< 1 mm balls are 12.5 px
  double punch_width_mm = paper::kPunchWidthMm;  ///< the paper's
  double area_fraction = 0.8;                    ///< of the ball packing (touching balls)
  std::uint64_t seed = 1;
  /// false: the ground-truth tracks go straight to kinematics (no camera, no tracking).
  bool camera = true;
  /// The blocks a user would write for the tracker, e.g. "tracking: { diameter_px: 13 }\n" (camera, punch and
  /// velocity are added from the run's geometry).
  std::string tracking_yaml = "tracking: { diameter_px: 13 }\n";
  kinematics::StagnationParams stagnation;
  /// Also read θ at these stationary fractions from the same tracks (a study; empty = none).
  std::vector<double> other_fractions;
};

struct ThetaLoopResult {
  std::vector<kinematics::StagnationWindow> windows;                     ///< the kinematics stage's, with `stagnation`
  std::vector<std::vector<kinematics::StagnationWindow>> other_windows;  ///< per other_fractions entry
  double features_per_frame = 0;                                         ///< tracked (0 for ground truth)
  double balls_per_frame = 0;                                            ///< fully inside the view, ground truth
  std::vector<std::string> warnings;
};

/// Run the loop in `work_dir` (created; frames and tracks.h5 are left there for inspection).
ThetaLoopResult run_theta_loop(const ThetaLoopParams& params, const std::filesystem::path& work_dir,
                               const RunOptions& options);

}  // namespace grainflow::pipeline
