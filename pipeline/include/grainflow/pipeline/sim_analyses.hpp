// SPDX-License-Identifier: MIT
#pragma once
// The study's 3D analyses, straight from sim.h5 (no camera): what the paper measured in its simulation only
// (R7–R9) and what a camera cannot see. Definitions in docs/reproduce.md, "3D analyses". Physical mm and s,
// sim.h5's coordinates: x along the punch width (0 at its centre line), y up (0 at the initial free surface),
// z from the glass.
#include <filesystem>
#include <vector>

#include "grainflow/core/sim_file.hpp"

namespace grainflow::pipeline {

/// Parameters of the 3D analyses (docs/reproduce.md).
struct SimAnalysisParams {
  /// The steady part: frames whose punch penetration is at least this fraction of the run's final penetration
  /// (the last third, as θ steady).
  double steady_from_fraction = 2.0 / 3.0;
  double z_bin_d = 1.0;  ///< v⊥ profile: plane (bin) thickness along z, in d
  /// v⊥ profile: the flowing region, spheres with |x| ≤ region_half_width_D·D and y above the punch face
  /// minus region_depth_D·D (the region the camera path analyses; the static far field would dilute v⊥).
  double region_half_width_D = 2.0;
  double region_depth_D = 2.0;
  double surface_bin_d = 1.0;        ///< free-surface profile: x bin width, in d
  double column_half_width_d = 0.5;  ///< column: |x − x_column| < this · d in the first frame
  double column_x_D = 0.0;           ///< column position x / D (0 = under the punch's centre line)
  double column_slab_d = 1.0;        ///< column: |z − T/2| < this · d / 2 (one sphere thick)
  double floor_band_d = 2.0;         ///< floor flow: spheres whose centre is within this · d of the floor
};

/// ⟨|v_z|⟩ / v_p per z-plane (R7).
struct VPerpProfile {
  std::vector<double> z_mm;                 ///< plane centres
  std::vector<double> mean_abs_vz_over_vp;  ///< NaN for a plane without spheres
  std::vector<long long> samples;           ///< sphere-frames averaged per plane
  double peak_over_vp = 0, peak_z_mm = 0;
  std::size_t frames = 0;  ///< steady frames averaged
  /// The same per plane from frame-to-frame displacements, ⟨|z(k) − z(k−1)|⟩ / (t(k) − t(k−1)) / v_p over the
  /// steady frames k (a periodic slab's z unwrapped): what tracking the spheres would give. A sphere that
  /// rattles in place has a large instantaneous |v_z| and no displacement; the two profiles measure how much of
  /// the instantaneous one is rattling. Reported, not judged.
  std::vector<double> frame_abs_dz_dt_over_vp;
  double frame_peak_over_vp = 0, frame_peak_z_mm = 0;
};

/// A free-surface profile: the highest sphere top y + r per x bin (R8).
struct SurfaceProfile {
  std::vector<double> x_mm;
  std::vector<double> start_y_mm, end_y_mm;  ///< first and last frame; NaN for an empty bin
  /// Largest rise end − start beside the punch (|x| > D), mm: the pile-up.
  double pileup_mm = 0;
  double pileup_x_mm = 0;
};

/// A vertical column of spheres marked in the first frame, followed to the last (R8).
struct ColumnTrace {
  std::vector<double> start_x_mm, start_y_mm, end_x_mm, end_y_mm;  ///< ordered by start y, top first
  /// Least-squares line x = a + b·y through the end positions: tilt = atan b from the vertical, degrees
  /// (positive: the column's top leans towards +x).
  double end_tilt_deg = 0;
  double start_tilt_deg = 0;
  /// Largest |Δx| of a column sphere, first to last frame, and the start depth (y) where it is.
  double max_lateral_mm = 0, max_lateral_y_mm = 0;
};

/// Flow along the container floor (R9).
struct FloorFlow {
  double floor_y_mm = 0;          ///< /parameters floor_y_mm
  double mean_speed_over_vp = 0;  ///< mean |v| of the spheres within floor_band_d·d of the floor, steady frames
  /// Net flow: mean |r(last) − r(first steady frame)| / Δt of the spheres in the band at the first steady frame
  /// (the instantaneous |v| above includes the rattling of spheres that go nowhere). NaN for one steady frame.
  double net_speed_over_vp = 0;
  long long samples = 0;  ///< sphere-frames averaged
};

/// All four, from one pass over sim.h5.
struct SimAnalyses {
  double punch_speed_mm_s = 0, punch_width_mm = 0, diameter_mm = 0, final_penetration_mm = 0;
  bool periodic_z = false;  ///< from the scenario: no front and back faces
  double thickness_mm = 0;
  VPerpProfile v_perp;
  SurfaceProfile surface;
  ColumnTrace column;
  FloorFlow floor;
};

/// Run the analyses on `sim_h5`; InputError naming the file when it has fewer than two frames, no steady frame,
/// no sphere in the column or the floor band (an analysis that would be empty is never silent).
SimAnalyses analyse_sim(const std::filesystem::path& sim_h5, const SimAnalysisParams& params = {});

/// Write `a` as JSON (atomically) / read it back (InputError naming the file and key).
void write_sim_analyses(const SimAnalyses& a, const std::filesystem::path& json_path);
SimAnalyses read_sim_analyses(const std::filesystem::path& json_path);

}  // namespace grainflow::pipeline
