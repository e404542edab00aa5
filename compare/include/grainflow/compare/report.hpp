// SPDX-License-Identifier: MIT
#pragma once
#include "grainflow/core/paper.hpp"
// Experiment vs simulation: the side-by-side report (report/index.html, figures, metrics.json).
#include <filesystem>
#include <string>
#include <vector>

#include "grainflow/compare/fields.hpp"
#include "grainflow/core/config.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/core/run_view.hpp"
#include "grainflow/core/sim_frames.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/kinematics/fields_io.hpp"

namespace grainflow::compare {

/// YAML block `compare`.
struct CompareParams {
  double grid_mm = 1.0;  ///< cell of the common grid the fields are compared on (mm; 1 = one d)
  /// A grid cell is compared only where both sides have material: at least this many particles per frame on
  /// average (a 1 mm cell of touching 1 mm balls holds about 1; sparse spurious features far fewer).
  double min_particles_per_frame = 0.5;
  int streak_frames = 100;        ///< consecutive frames stacked in the streak composites (paper: 100); the
                                  ///< caller makes them (Side::streaks)
  double ball_diameter_mm = 1.0;  ///< d, the unit of the vortex-centre offset
  double punch_width_mm = 0.0;    ///< 2D; 0 = from the runs' run.yaml, else 35
  double friction = 0.0;          ///< μ for the tan⁻¹ μ line; 0 = from the simulation's run.yaml
  /// Block `stagnation`: the kinematics stage's own block and reader, so that compare and kinematics cannot
  /// disagree on what is stationary (windows of punch travel, threshold a fraction of it).
  kinematics::StagnationParams stagnation;
  /// Block `foreign` (kinematics' reader): the mapping of a LAMMPS/LIGGGHTS simulation given as --simulation.
  ForeignSimParams foreign;
  bool foreign_given = false;
  std::string effective_yaml;  ///< the configuration actually used (recorded in metrics.json)
};

/// Read blocks `compare`, `stagnation` and (if present) `foreign`; validates ranges.
CompareParams read_compare_params(const ConfigDocument& doc);

/// One side of the comparison, loaded from a run directory or a tracks.h5 file.
///
/// A run directory holds `tracks.h5` (required), `frames/` (optional: punch-frame images for the streak
/// composites) and `run.yaml` (block `run`: origin_x_px, origin_y_px — the pixel of the punch bottom face's
/// midpoint —, start_penetration_mm, punch_width_mm, friction, label, and `frames`: a frames directory elsewhere,
/// relative to run.yaml). A bare tracks.h5 needs a run.yaml beside it.
struct Side {
  std::string label;
  std::filesystem::path source;
  TrackTable tracks;
  ViewGeometry view;
  std::filesystem::path frames_dir;  ///< empty when the run has no frames
  /// The streak composite of the frames, for the report (render::streak_composite(frames_dir,
  /// CompareParams::streak_frames), which the caller adds: compare reads no images); empty = no streak figure.
  StreakComposite streaks;
  double punch_width_mm = 0.0;  ///< 0 when not stated
  double friction = 0.0;        ///< 0 when not stated
  /// The simulation's sim.h5 (run.yaml `sim_h5`, written by `grainflow render`, or `compare --sim-h5`): empty =
  /// none; the report then has no simulation-only 3D figures.
  std::filesystem::path sim_h5;
};

/// Load one side; throws InputError naming the missing file, key or empty table and how to fix it.
Side load_side(const std::filesystem::path& run, const std::string& default_label);

/// Pixel size of the view side_from_simulation makes (the paper camera's), mm.
inline constexpr double kSimulationViewPixelMm = paper::kPixelSizeMm;

/// The side of a simulation read without rendering (a foreign one has no images): the spheres within one
/// diameter of the glass (z < d) as tracks in a punch-frame view of kSimulationViewPixelMm per pixel, with the
/// simulation's exact velocities (u, v in px/frame, y down) and frame interval; sim_h5 = `source` for the 3D
/// figures. InputError if fewer than two frames or no sphere at the glass.
Side side_from_simulation(const SimFrames& sim, const std::filesystem::path& source, const std::string& label);

/// θ at one punch penetration Y.
struct ThetaPoint {
  double penetration_mm = 0.0;
  double theta_deg = 0.0;     ///< NaN when the window had no stagnation zone data
  double theta_sd_deg = 0.0;  ///< 1 σ (kinematics::ThetaAverage::theta_std_deg)
};

/// Field differences of two analyses on the common grid's cells where both have material.
struct FieldMetrics {
  std::size_t cells = 0;
  double rms_velocity_difference = 0.0;                               ///< RMS |v_a/v_p,a − v_b/v_p,b|
  double vorticity_correlation = 0.0, strain_rate_correlation = 0.0;  ///< Pearson r
};

/// Numbers of the simulation-only 3D analyses (kinematics::compute_fields_sim on the simulation's sim.h5).
struct Simulation3d {
  bool present = false;
  std::string sim_h5;
  std::vector<double> vz_z_mm, vz_mean_abs_over_vp;  ///< mean |v_z|/v_p against z (last frame)
  std::size_t surface_particles = 0, column_particles = 0, plane_particles = 0, eta_particles = 0;
  double surface_mean_dy_mm = 0.0;  ///< mean y displacement of the free-surface layer, first → last frame
  double column_mean_dy_mm = 0.0;   ///< mean y displacement of the column under the punch
  double plane_max_abs_v_parallel_over_vp = 0.0;  ///< max |v∥|/v_p on the tilted plane (last frame)
  double eta_mean = 0.0, eta_max = 0.0;           ///< mid-plane slab accumulated strain η at the last frame
};

/// The numbers of a comparison (also written to metrics.json).
struct Metrics {
  std::vector<ThetaPoint> theta_experiment, theta_simulation;
  /// At each experiment window inside the common range: θ_sim (interpolated in Y) − θ_exp.
  std::vector<double> theta_difference_deg;
  std::vector<double> theta_difference_penetration_mm;  ///< the Y of each entry of theta_difference_deg
  double mean_theta_difference_deg = 0.0;
  VortexCentres vortex_experiment, vortex_simulation;
  double vortex_offset_left_d = 0.0, vortex_offset_right_d = 0.0;  ///< NaN when a side has no centre
  double rms_velocity_difference = 0.0;                            ///< RMS |v_sim − v_exp| over common cells / v_p
  double vorticity_correlation = 0.0;                              ///< Pearson r over common cells
  double strain_rate_correlation = 0.0;                            ///< Pearson r of ε̇S over common cells
  std::size_t common_cells = 0;
  std::size_t cells_experiment = 0, cells_simulation = 0;  ///< grid cells with material on each side
  /// The noise floor of the field metrics: each side's even frames against its odd frames (split halves).
  FieldMetrics self_experiment, self_simulation;
  /// The simulation against a second seed of it (compare --simulation-seed2): fields and the mean θ difference
  /// over the windows both have; `seed_to_seed_present` false without one.
  bool seed_to_seed_present = false;
  FieldMetrics seed_to_seed;
  double seed_to_seed_theta_difference_deg = 0.0;
  double common_penetration_from_mm = 0.0, common_penetration_to_mm = 0.0;
  double punch_speed_experiment_mm_s = 0.0, punch_speed_simulation_mm_s = 0.0;
  double friction = 0.0;
  Simulation3d simulation_3d;  ///< present when the simulation side has a sim.h5
};

/// Compare `experiment` with `simulation` and write the report directory `report_dir` atomically (nothing is
/// left there on error). Throws InputError for mismatched inputs: different pixel sizes, no overlapping
/// penetration range, no common grid cells.
/// `simulation_seed2`: the same simulation with another seed (optional): its differences from `simulation`
/// are the seed-to-seed noise floor of every metric (Metrics::seed_to_seed).
Metrics compare_runs(const Side& experiment, const Side& simulation, const CompareParams& params,
                     const std::filesystem::path& report_dir, const RunOptions& options,
                     const Side* simulation_seed2 = nullptr);

/// The kinematics stage's fields of one side, from which the report takes θ(Y), the stagnation zone and the
/// vortex centres: kinematics::compute_fields on the side's tracks with block `geometry` from run.yaml
/// (punch_bottom_px = origin, punch frame, start_frame 0), the `stagnation` block of `params`, d =
/// ball_diameter_mm. Always recomputed, never taken from a fields.h5 in the run directory, whose stagnation
/// keys could differ from the comparison's.
kinematics::Fields side_kinematics(const Side& side, const CompareParams& params, double punch_width_mm,
                                   const RunOptions& options);

/// Pearson correlation of the entries where both are finite; NaN for fewer than 3 pairs or no variance.
double correlation(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace grainflow::compare
