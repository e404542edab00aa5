// SPDX-License-Identifier: MIT
#pragma once
#include "grainflow/core/paper.hpp"
// Flow features of the punch problem: the stagnation zone and its angle θ, the two vortex centres beside the
// punch's bottom edges, and layer profiles of ω and ε̇S under the punch (paper Sec. 3).
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"

namespace grainflow::kinematics {

struct FieldsTable;

/// `geometry.frame`: the frame of reference of camera data.
enum class ReferenceFrame {
  punch,  ///< the punch is fixed in the image, the material streams upwards
  lab     ///< the camera is fixed and the punch moves down the image at punch.speed_mm_s
};

/// YAML block `geometry`: where the punch is in camera data.
struct GeometryParams {
  /// Midpoint of the punch's bottom face in the image (px, image coordinates) at frame `start_frame`.
  /// Empty = not given: stagnation, vortices and layers are then skipped for camera data.
  std::vector<double> punch_bottom_px;
  ReferenceFrame frame = ReferenceFrame::punch;  ///< `geometry.frame`
  long long start_frame = 0;                     ///< frame at which indentation starts (penetration Y = 0)
};
GeometryParams read_geometry_params(const ConfigDocument& doc);

/// Maps data coordinates to the paper's punch-frame coordinates: X = (x − centre_x)/D, Y = ±(y − y_b(f))/D with
/// y up (material at Y < 0), y_b(f) = bottom_y + bottom_velocity·(f − start_frame) the punch's bottom face.
struct PunchFrame {
  double centre_x = 0;                   ///< punch centre line, data units
  double bottom_y = 0;                   ///< bottom face at start_frame, data units
  double bottom_velocity_per_frame = 0;  ///< d y_b / d frame in data units (0 when data are in the punch frame)
  long long start_frame = 0;
  double half_width = 1;                            ///< D = punch width / 2, data units (> 0)
  bool y_down = true;                               ///< image coordinates (true) or physical y up (false)
  double frame_interval_s = 0.02;                   ///< time between frames
  double punch_speed_mm_s = paper::kPunchSpeedMmS;  ///< for the penetration Y in mm
  double data_per_mm = 1;                           ///< data units per mm (1 / pixel size for camera data, 1 for mm)
  double X(double x) const { return (x - centre_x) / half_width; }
  double Y(double y, long long frame) const {
    const double yb = bottom_y + bottom_velocity_per_frame * static_cast<double>(frame - start_frame);
    return (y_down ? yb - y : y - yb) / half_width;
  }
  /// Punch penetration Y in mm at `frame` (0 before start_frame).
  double penetration_mm(double frame) const;
  /// Frames per analysis window of `window_mm` of punch travel (at least 1, at most 2^30).
  long long frames_per_travel(double window_mm) const;
};

/// How θ is read from a window's stationary set (`stagnation.method`).
enum class ThetaMethod {
  /// The zone's two flanks fitted to the stationary set, each a line from its punch corner: the slope that
  /// misclassifies the fewest candidates (stationary below the flank or moving above it), so that one stray
  /// particle moves it by at most one count. θ = the mean of the two flanks' angles with the face.
  flank,
  /// The base angle of the isosceles triangle on the punch face that has the zone's area, tan θ = A / D²,
  /// A = (stationary / candidates) × the candidate region's area (centres cannot come closer to the face than
  /// d/2, so the region starts there and the strip above it is added to the zone).
  area,
  /// The paper's reading: the triangle of the three extreme stationary particles (leftmost, rightmost,
  /// lowest); its resolution is about d / (zone size) and one stray particle moves it.
  corners,
};
/// "flank", "area", "corners".
const char* theta_method_name(ThetaMethod method);

/// YAML block `stagnation`: the one definition of the stagnation zone, shared by `grainflow kinematics` and
/// `grainflow compare`. Windows and the stationarity threshold are measured in punch travel, not in frames or
/// d, so that the same keys mean the same on any punch speed, frame rate or particle size.
struct StagnationParams {
  /// Punch travel per analysis window, mm (paper: 100 frames at 0.2 mm/s and 50 fps = 0.4 mm).
  double window_mm = 0.4;
  /// θ(Y) points average this many consecutive windows (the paper averaged 10; 1 = one point per window).
  int windows = 1;
  /// Stationary: displacement relative to the punch over the window below this fraction of the punch's
  /// travel in the window, in (0, 0.5]. The far field moves by the whole travel relative to the punch; the
  /// default comes from the closed-loop study in docs/BENCHMARKS.md (θ bias against the fraction, the
  /// transition width and the window length).
  double stationary_fraction = 0.05;
  /// Candidates: particles within this many D below the punch's bottom face with |X| ≤ 1, so that
  /// stationary particles far away (the floor, the corners of the box) are not taken for the zone.
  double depth_D = 2.0;
  ThetaMethod method = ThetaMethod::flank;
};
StagnationParams read_stagnation_params(const ConfigDocument& doc);

/// One analysis window's stagnation zone, corners in data coordinates.
struct StagnationWindow {
  long long start_frame = 0, end_frame = 0;  ///< inclusive frames whose positions are compared
  double penetration_mm = 0;                 ///< Y at the window's middle
  double travel_mm = 0;                      ///< punch travel between the two frames
  double threshold = 0;                      ///< stationarity threshold used, data units
  std::size_t stationary = 0;                ///< stationary particles found (near the face, |X| ≤ 1.05)
  std::size_t candidates = 0;                ///< particles in the candidate region |X| ≤ 1, −depth_D ≤ Y ≤ 0
  /// Extreme stationary particles (the zone's outline for `corners`), data coordinates.
  double left_x = 0, left_y = 0, right_x = 0, right_y = 0, bottom_x = 0, bottom_y = 0;
  double area_D2 = 0;            ///< zone area in D² (stationary share of the candidate region's area)
  double theta_area_deg = 0;     ///< `area`
  double theta_corners_deg = 0;  ///< `corners`
  /// `flank`: each flank's angle with the face (left: x < 0), NaN without candidates on that side.
  double theta_left_deg = 0, theta_right_deg = 0;
  double theta_flank_deg = 0;
  double theta_deg = 0;  ///< the base angle `method` selects
  /// Apex of the zone's outline as `method` reads it, data coordinates: the outline is the punch's left bottom
  /// corner → apex → right bottom corner (for `corners`, the lowest stationary particle).
  double apex_x = 0, apex_y = 0;
  /// 1-σ uncertainty of theta_deg: flank, half the difference of the two flanks combined with the width of
  /// each fit's optimum; area, the binomial error of the stationary share; corners, d over the zone's size.
  double theta_sd_deg = 0;
  /// `area`/`flank`: at least 3 candidates; `corners`: at least 3 stationary particles spanning a triangle.
  bool valid = false;
};
/// θ averaged over a group of windows.
struct ThetaAverage {
  double penetration_mm = 0;  ///< mean Y of the windows
  double theta_deg = 0;
  /// The spread of the windows' θ (sample sd) when more than one, else the window's own uncertainty.
  double theta_std_deg = 0;
  std::size_t windows = 0;  ///< valid windows averaged
};

/// Stagnation zones of every window of `fields` (uses frame, particle, x, y; rows sorted by frame). `diameter`
/// in data units; `punch.data_per_mm` converts the punch travel to data units. Problems that make θ
/// meaningless (a threshold under the position noise, a window too short for the frame interval, no zone in
/// any window) are appended to `warnings` with the key to change and a value that would work. InputError when
/// no window can be formed at all.
std::vector<StagnationWindow> find_stagnation_zones(const FieldsTable& fields, const StagnationParams& params,
                                                    const PunchFrame& punch, double diameter,
                                                    std::vector<std::string>* warnings = nullptr);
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
  double left_X = 0, left_Y = 0, left_vorticity = 0;  ///< vorticity: peak of the smoothed mean ω (1/s)
  double right_X = 0, right_Y = 0, right_vorticity = 0;
  bool left_valid = false, right_valid = false;
};
/// Vortex centres per stagnation window: ω (column vorticity) of the window's frames interpolated to a grid in
/// punch-frame coordinates and averaged, smoothed, its |ω| peak near each corner refined by the |ω|-weighted
/// centroid of the peak's sign within smoothing_d.
std::vector<VortexWindow> find_vortex_centres(const FieldsTable& fields, const VortexParams& params,
                                              const StagnationParams& windows, const PunchFrame& punch, double diameter,
                                              double max_edge_d, double max_circumradius_d);

/// YAML block `layers`.
struct LayerParams {
  int count = 3;              ///< layers under the punch's bottom face (paper: three)
  double width_d = 2.0;       ///< layer thickness in d
  double bin_D = 0.1;         ///< bin width in X = x/D
  double half_range_D = 3.0;  ///< profiles over X ∈ [−half_range_D, half_range_D]
};
LayerParams read_layer_params(const ConfigDocument& doc);

/// Mean ω and ε̇S per layer and X bin, over all frames (rows with valid gradients only).
struct LayerProfiles {
  std::vector<int> layer;                                ///< 0 = adjoining the bottom face
  std::vector<double> x_over_D;                          ///< bin centre
  std::vector<double> vorticity_mean, strain_rate_mean;  ///< 1/s; NaN for empty bins
  std::vector<long long> count;
};
LayerProfiles layer_profiles(const FieldsTable& fields, const LayerParams& params, const PunchFrame& punch,
                             double diameter);

}  // namespace grainflow::kinematics
