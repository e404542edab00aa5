// SPDX-License-Identifier: MIT
#pragma once
#include "grainflow/core/paper.hpp"
// An analytic punch-like flow and an experiment-like image sequence drawn from it: the known ground truth for
// the comparison's tests and the source of data_samples/experiment/.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "grainflow/core/progress.hpp"
#include "grainflow/core/run_view.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/tracking/image.hpp"
#include "grainflow/tracking/synthetic.hpp"

namespace grainflow::render {

/// A steady, incompressible punch-frame flow past the punch and a rigid stagnation wedge under it.
/// Stream function ψ = −v_p·x·s(d/ℓ), s the smoothstep 3t²−2t³ of the distance d to the punch ∪ wedge and ℓ the
/// transition length: the material streams upwards at v_p far away and is at rest on the punch and in the wedge,
/// whose flanks make `wedge_angle_deg` with the punch face (the paper's θ).
struct PunchFlowParams {
  double punch_width_mm = paper::kPunchWidthMm;  ///< 2D
  double wedge_angle_deg = 21.8;                 ///< θ of the stagnation zone (21.8° = tan⁻¹ 0.4)
  double transition_mm = 8.0;  ///< ℓ: distance over which the flow goes from rest to the far-field speed
  double punch_speed_mm_s = paper::kPunchSpeedMmS;  ///< v_p
};

/// Punch-frame velocity (mm/s, y upwards) at (x_mm, y_mm); zero inside the punch and the wedge.
void punch_flow_velocity(const PunchFlowParams& flow, double x_mm, double y_mm, double& u_mm_s, double& v_mm_s);
/// True inside the punch (|x| ≤ D, y ≥ 0), where no ball can be.
bool inside_punch(const PunchFlowParams& flow, double x_mm, double y_mm);

/// An experiment-like sequence of the analytic flow, in the punch frame (punch stationary in the images).
struct SyntheticRunParams {
  PunchFlowParams flow;
  tracking::BallLook look;  ///< drawn by tracking's generator, as the tracking tests' frames
  tracking::SensorParams sensor;
  int width_px = 800, height_px = 320;
  double pixel_size_mm = 0.1;
  double fps = 3.0;
  double ball_diameter_mm = 1.0;
  double area_fraction = 0.8;  ///< of the initial random dense packing
  int frames = 30;
  int frame_span = 1;  ///< velocities as central differences over ±frame_span frames
  ViewGeometry view{400.0, 100.0, 0.0};
  std::uint64_t seed = 1;
};

/// Ground-truth tracks (u, v from the analytic velocity, px/frame) and, when `with_frames`, the frames.
struct SyntheticRun {
  TrackTable tracks;
  std::vector<tracking::Image> frames;
};
SyntheticRun synthesize_run(const SyntheticRunParams& params, bool with_frames, const RunOptions& options);

/// Write a run directory: frames/frame_NNNN.png (sensor.bit_depth), tracks.h5 (the ground truth) and run.yaml (view
/// geometry), atomically.
void write_run_directory(const SyntheticRun& run, const SyntheticRunParams& params, const std::string& label,
                         const std::filesystem::path& dir);

}  // namespace grainflow::render
