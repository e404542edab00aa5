// SPDX-License-Identifier: MIT
#pragma once
// Flow features of the punch problem: the stagnation zone and its angle θ, the two vortex centres beside the
// punch's bottom edges, and layer profiles of ω and ε̇S under the punch (paper Sec. 3).
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"

namespace grainflow::kinematics {

struct FieldsTable;

/// YAML block `geometry`: where the punch is in camera data.
struct GeometryParams {
  /// Midpoint of the punch's bottom face in the image (px, image coordinates) at frame `start_frame`.
  /// Empty = not given: stagnation, vortices and layers are then skipped for camera data.
  std::vector<double> punch_bottom_px;
  /// `punch`: the frames are in the punch's frame (punch fixed in the image, material streaming upwards);
  /// `lab`: the camera is fixed and the punch moves down the image at punch.speed_mm_s.
  std::string frame = "punch";
  long long start_frame = 0;  ///< frame at which indentation starts (penetration Y = 0)
};
GeometryParams read_geometry_params(const ConfigDocument& doc);

/// Maps data coordinates to the paper's punch-frame coordinates: X = (x − centre_x)/D, Y = ±(y − y_b(f))/D with
/// y up (material at Y < 0), y_b(f) = bottom_y + bottom_velocity·(f − start_frame) the punch's bottom face.
struct PunchFrame {
  double centre_x = 0;                 ///< punch centre line, data units
  double bottom_y = 0;                 ///< bottom face at start_frame, data units
  double bottom_velocity_per_frame = 0;///< d y_b / d frame in data units (0 when data are in the punch frame)
  long long start_frame = 0;
  double half_width = 1;               ///< D = punch width / 2, data units (> 0)
  bool y_down = true;                  ///< image coordinates (true) or physical y up (false)
  double frame_interval_s = 0.02;      ///< time between frames
  double punch_speed_mm_s = 0.2;       ///< for the penetration Y in mm
  double X(double x) const { return (x - centre_x) / half_width; }
  double Y(double y, long long frame) const {
    const double yb = bottom_y + bottom_velocity_per_frame * static_cast<double>(frame - start_frame);
    return (y_down ? yb - y : y - yb) / half_width;
  }
  /// Punch penetration Y in mm at `frame` (0 before start_frame).
  double penetration_mm(double frame) const;
};

/// YAML block `stagnation`.
struct StagnationParams {
  int window_frames = 100;   ///< frames per analysis window (paper: 100)
  int windows = 10;          ///< θ is averaged over groups of this many consecutive windows (paper: 10)
  double threshold_d = 0.5;  ///< stationary: displacement relative to the punch over the window < threshold_d·d
  /// Only particles within this many D below the punch's bottom face and |X| ≤ 1 + margin are candidates, so
  /// that stationary particles far away (the floor, the corners of the box) are not taken for the zone.
  double depth_D = 2.0;
  /// How θ is read from the stationary particles:
  /// - `area` (default): the base angle of the isosceles triangle on the punch face that has the zone's area,
  ///   tan θ = A / D², A = (stationary / candidates) × the candidate region's area. Every stationary particle
  ///   counts, so θ is stable in small systems and is 0 when nothing sticks to the punch.
  /// - `corners`: the paper's reading, from the three extreme stationary particles (leftmost, rightmost,
  ///   lowest); its resolution is about d / (zone size) and one stray particle moves it.
  std::string method = "area";
};
StagnationParams read_stagnation_params(const ConfigDocument& doc);

/// One analysis window's stagnation zone, corners in data coordinates.
struct StagnationWindow {
  long long start_frame = 0, end_frame = 0;  ///< inclusive frames whose positions are compared
  double penetration_mm = 0;                 ///< Y at the window's middle
  std::size_t stationary = 0;                ///< stationary particles found
  std::size_t candidates = 0;                ///< particles in the candidate region |X| ≤ 1, −depth_D ≤ Y ≤ 0
  /// Extreme stationary particles (the zone's outline), data coordinates.
  double left_x = 0, left_y = 0, right_x = 0, right_y = 0, bottom_x = 0, bottom_y = 0;
  double area_D2 = 0;            ///< zone area in D² (stationary share of the candidate region's area)
  double theta_area_deg = 0;     ///< atan(area_D2): base angle of the equal-area triangle on the punch face
  double theta_corners_deg = 0;  ///< mean angle of the flanks (lowest particle → upper corners) with the face
  double theta_deg = 0;          ///< the base angle `method` selects
  /// `area`: at least 3 candidates; `corners`: at least 3 stationary particles spanning a triangle.
  bool valid = false;
};
/// θ averaged over a group of windows.
struct ThetaAverage {
  double penetration_mm = 0;  ///< mean Y of the windows
  double theta_deg = 0, theta_std_deg = 0;
  std::size_t windows = 0;    ///< valid windows averaged
};

/// Stagnation zone per window of `fields` (uses frame, particle, x, y; rows sorted by frame).
/// `diameter` in data units.
std::vector<StagnationWindow> find_stagnation_zones(const FieldsTable& fields, const StagnationParams& params,
                                                    const PunchFrame& punch, double diameter);
/// Group consecutive windows by `params.windows` and average θ over the valid ones.
std::vector<ThetaAverage> average_theta(const std::vector<StagnationWindow>& windows, const StagnationParams& params);

/// YAML block `vortices`.
struct VortexParams {
  double search_radius_D = 1.0;  ///< look for each centre within this many D of the punch's bottom corner
  double smoothing_d = 2.0;      ///< ω averaged over discs of this radius before the peak search
  double grid_spacing_d = 0.5;   ///< spacing of the grid ω is interpolated to
};
VortexParams read_vortex_params(const ConfigDocument& doc);

/// The two circulation centres of one window, in the paper's punch-frame coordinates (X = x/D, Y = y/D).
struct VortexWindow {
  long long start_frame = 0, end_frame = 0;
  double penetration_mm = 0;
  double left_X = 0, left_Y = 0, left_vorticity = 0;    ///< vorticity: peak of the smoothed mean ω (1/s)
  double right_X = 0, right_Y = 0, right_vorticity = 0;
  bool left_valid = false, right_valid = false;
};
/// Vortex centres per stagnation window: ω (column vorticity) of the window's frames interpolated to a grid in
/// punch-frame coordinates and averaged, smoothed, its |ω| peak near each corner refined by the |ω|-weighted
/// centroid of the peak's sign within smoothing_d.
std::vector<VortexWindow> find_vortex_centres(const FieldsTable& fields, const VortexParams& params,
                                              const StagnationParams& windows, const PunchFrame& punch,
                                              double diameter, double max_edge_d, double max_circumradius_d);

/// YAML block `layers`.
struct LayerParams {
  int count = 3;             ///< layers under the punch's bottom face (paper: three)
  double width_d = 2.0;      ///< layer thickness in d
  double bin_D = 0.1;        ///< bin width in X = x/D
  double half_range_D = 3.0; ///< profiles over X ∈ [−half_range_D, half_range_D]
};
LayerParams read_layer_params(const ConfigDocument& doc);

/// Mean ω and ε̇S per layer and X bin, over all frames (rows with valid gradients only).
struct LayerProfiles {
  std::vector<int> layer;              ///< 0 = adjoining the bottom face
  std::vector<double> x_over_D;        ///< bin centre
  std::vector<double> vorticity_mean, strain_rate_mean;  ///< 1/s; NaN for empty bins
  std::vector<long long> count;
};
LayerProfiles layer_profiles(const FieldsTable& fields, const LayerParams& params, const PunchFrame& punch,
                             double diameter);

}  // namespace grainflow::kinematics
