// SPDX-License-Identifier: MIT
#pragma once
// The kinematics stage in one call: tracks (or simulated particles) in, fields.h5 content out.
#include <filesystem>
#include <memory>
#include <string>

#include "grainflow/core/config.hpp"
#include "grainflow/core/params.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/core/sim_frames.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/core/velocity.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/flow_features.hpp"
#include "grainflow/kinematics/gradients.hpp"
#include "grainflow/kinematics/grid.hpp"
#include "grainflow/kinematics/slab3d.hpp"
#include "grainflow/kinematics/strain.hpp"

namespace grainflow::kinematics {

/// Every block the stage reads (one struct per YAML block).
struct KinematicsParams {
  CameraParams camera;
  PunchParams punch;
  VelocityParams velocity;  ///< core's `velocity` block: for tracks without u, v (e.g. a trackpy CSV)
  GradientParams gradients;
  StrainParams strain;
  GeometryParams geometry;
  StagnationParams stagnation;
  VortexParams vortices;
  LayerParams layers;
  GridParams grid;
  Slab3dParams slab3d;
  ForeignSimParams foreign;    ///< block `foreign`: how a LAMMPS/LIGGGHTS file maps onto our conventions
  bool foreign_given = false;  ///< the config has a `foreign` block (a foreign file needs one)
  bool camera_given = false;   ///< the config has a `camera` block (a CSV carries no pixel size or fps)
  std::string effective_yaml;  ///< the configuration actually used (stored in fields.h5)
};
/// Read all blocks of `doc` (and reject blocks the stage does not know).
KinematicsParams read_kinematics_params(const ConfigDocument& doc);

/// Gradients, rates and accumulated strain of every tracked particle and frame, plus the flow features.
/// Camera data: positions px, image coordinates; u, v px/frame (computed from positions with
/// velocity.frame_span when every u is NaN, e.g. a trackpy CSV). pixel_size_mm, fps and the punch speed are
/// the table's (tracks.h5 attributes; `read_tracks_any` fills them from the config for a CSV); the punch width
/// comes from params.punch. Rates are converted to 1/s with the table's fps.
/// Throws InputError for an empty table; degenerate frames are flagged, not fatal.
Fields compute_fields(const TrackTable& tracks, const KinematicsParams& params, const RunOptions& run);

/// The punch frame of camera data: block `geometry` and the punch width and speed (the tracks' speed when they
/// have one) in the tracks' pixels and frames. InputError without geometry.punch_bottom_px.
PunchFrame camera_punch_frame(const KinematicsParams& params, const TrackTable& tracks);

/// The same for a simulation's sim.h5 (3D): the mid-plane slab is analysed like a camera view (positions mm,
/// y up) and the 3D analyses are added. InputError naming the file on bad input.
Fields compute_fields_sim(const std::filesystem::path& sim_h5, const KinematicsParams& params, const RunOptions& run);
/// The same on any simulation's frames (grainflow's sim.h5 or a foreign file, core/sim_frames.hpp); `source`
/// names it in fields.h5 and in messages.
Fields compute_fields_frames(const SimFrames& sim, const std::string& source, const KinematicsParams& params,
                             const RunOptions& run);
/// A simulation file as kinematics and compare open it: grainflow's sim.h5, or a foreign H5MD file or dump with
/// params.foreign (InputError if the config has no `foreign` block, or for a file that is no simulation).
std::unique_ptr<SimFrames> open_simulation(const std::filesystem::path& path, const KinematicsParams& params);

/// Read TRACKS as `grainflow kinematics` does: tracks.h5 (HDF5 signature) or a trackpy CSV, whose
/// pixel_size_mm, fps and punch speed are taken from `params` (a CSV has no attributes).
/// A CSV read with the default camera (no `camera` block) appends a warning to `warnings`.
TrackTable read_tracks_any(const std::filesystem::path& path, const KinematicsParams& params,
                           std::vector<std::string>* warnings = nullptr);
/// The stage on a file, as `grainflow kinematics TRACKS` runs it: a sim.h5 (is_sim_h5) through
/// compute_fields_sim, else tracks.h5 or a trackpy CSV through read_tracks_any and compute_fields, the reader's
/// warnings first in fields.warnings and meta.source = `path`.
Fields compute_fields_file(const std::filesystem::path& path, const KinematicsParams& params, const RunOptions& run);
/// One line for the terminal: rows, frames, rows with valid gradients, windows with a zone and θ's range.
std::string summary_line(const Fields& fields);

/// True if `path` is an HDF5 file with the H5MD particle group of a simulation (sim.h5).
bool is_sim_h5(const std::filesystem::path& path);
/// True if `path` is a simulation kinematics reads: sim.h5, another code's H5MD or a LAMMPS/LIGGGHTS dump.
bool is_simulation(const std::filesystem::path& path);

}  // namespace grainflow::kinematics
