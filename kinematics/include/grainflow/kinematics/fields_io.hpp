// SPDX-License-Identifier: MIT
#pragma once
#include "grainflow/core/paper.hpp"
// fields.h5 and fields.csv: the kinematics stage's output (design.md file contract).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "grainflow/kinematics/flow_features.hpp"
#include "grainflow/kinematics/slab3d.hpp"

namespace grainflow::kinematics {

/// Per particle and frame, column-wise; rows sorted by (frame, particle). Group `/fields` of fields.h5.
struct FieldsTable {
  std::vector<long long> frame, particle;
  std::vector<double> x, y;                                             ///< position (FieldsMeta::position_unit)
  std::vector<double> u, v;                                             ///< velocity (FieldsMeta::velocity_unit)
  std::vector<double> dudx, dudy, dvdx, dvdy;                           ///< 1/s
  std::vector<double> vorticity, exx, eyy, exy, strain_rate_invariant;  ///< 1/s (see gradients.hpp Rates)
  std::vector<double> eta, d2min;    ///< accumulated strain (dimensionless; d2min in units of d²)
  std::vector<std::uint32_t> flags;  ///< PointFlag bits (stored as int32 `flags`)
  std::size_t rows() const { return x.size(); }
  /// Append a row with the given identity and position/velocity, all derived columns NaN and flags 0.
  void push_back(long long frame_index, long long particle_id, double x_pos, double y_pos, double u_vel, double v_vel);
  /// Throws std::logic_error if column lengths differ.
  void check_consistent() const;
};

/// Root attributes of fields.h5.
struct FieldsMeta {
  std::string source;                      ///< input file
  std::string position_unit = "px";        ///< px (camera) or mm (simulation)
  std::string velocity_unit = "px/frame";  ///< px/frame (camera) or mm/s (simulation)
  bool y_down = true;                      ///< image coordinates (camera) or y up (simulation)
  double diameter = 15.0;                  ///< particle diameter d in position_unit
  double pixel_size_mm = paper::kPixelSizeMm, fps = paper::kFps, punch_speed_mm_s = paper::kPunchSpeedMmS,
         punch_width_mm = paper::kPunchWidthMm;
  std::string config;  ///< YAML actually used
};

/// 3D accumulated strain of every simulated particle, last frame against the first (`/slab3d/strain3d`).
struct Strain3dTable {
  std::vector<long long> particle;
  std::vector<double> eta, d2min;    ///< NaN where flags & kStrainInvalidMask
  std::vector<std::uint32_t> flags;  ///< PointFlag strain bits
};

/// Everything `grainflow kinematics` writes.
struct Fields {
  FieldsMeta meta;
  FieldsTable particles;
  std::vector<StagnationWindow> stagnation;  ///< `/stagnation/windows`
  std::vector<ThetaAverage> theta;           ///< `/stagnation/theta`
  std::vector<VortexWindow> vortices;        ///< `/vortices`
  LayerProfiles layers;                      ///< `/layers`
  bool has_3d = false;                       ///< simulation input: the groups below are present
  VzProfile vz;                              ///< `/slab3d/vz_profile` (last frame)
  FollowedParticles surface_layer, column;   ///< `/slab3d/surface_layer`, `/slab3d/column`
  TiltedPlane plane;                         ///< `/slab3d/tilted_plane` (last frame)
  Strain3dTable strain3d;                    ///< `/slab3d/strain3d`
  /// What makes part of the result empty or doubtful, one line each, with the key to change (not stored).
  std::vector<std::string> warnings;
};

/// Column names of `/fields` and of the CSV, in order (includes gradient_valid, strain_valid, flags).
const std::vector<std::string>& field_columns();

/// Write fields.h5 atomically; InputError if the path is not writable.
void write_fields_h5(const Fields& fields, const std::filesystem::path& path);
/// Read fields.h5; InputError naming the file and the missing dataset or attribute.
Fields read_fields_h5(const std::filesystem::path& path);
/// Write the per-particle table as CSV (header = field_columns()), atomically.
void write_fields_csv(const FieldsTable& table, const std::filesystem::path& path);

}  // namespace grainflow::kinematics
