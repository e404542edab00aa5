// SPDX-License-Identifier: MIT
#pragma once
// A particle simulation read frame by frame, whatever wrote it: grainflow's own sim.h5 (SimReader, sim_file.hpp), the
// H5MD file of another code (LAMMPS `dump h5md`: /particles/all/{position,velocity}), or a LAMMPS / LIGGGHTS
// `dump custom` text file (id x y z vx vy vz radius, columns in any order, named by the ITEM: ATOMS header).
// Every reader gives grainflow's conventions (design.md): mm, mm/s, s; x along the punch width (0 at its centre
// line), y up (0 at the initial free surface), z from the glass; a foreign file gets there through the mapping of
// block `foreign` (ForeignSimParams, docs/kinematics.md "Foreign simulations").
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace grainflow {

class ConfigDocument;

/// What a simulation describes: the run's geometry, all in physical mm, mm/s.
struct SimInfo {
  std::size_t particle_count = 0;
  std::vector<double> radius_mm;                                           ///< per particle
  double box_length_mm = 0, box_height_mm = 0, box_thickness_mm = 0;       ///< x, y, z extents
  double punch_width_mm = 0, punch_height_mm = 0, punch_thickness_mm = 0;  ///< 2D, Lp, Tp
  double punch_speed_mm_s = 0;
  double friction = 0;        ///< μ (ball–ball) for reports
  std::string scenario_yaml;  ///< the scenario actually used (grainflow's sim.h5; empty for a foreign file)
};

/// One output frame. Coordinates: x along the punch width (0 at its centre line), y up (0 at the initial free
/// surface), z from the glass (0) into the material.
struct SimFrame {
  long long step = 0;
  double time_s = 0;
  double punch_bottom_y_mm = 0;       ///< y_p at this frame
  std::vector<double> position_mm;    ///< 3N, xyz interleaved
  std::vector<double> velocity_mm_s;  ///< 3N
};

/// Frame-by-frame access to a simulation (the one interface kinematics and compare read simulations through).
class SimFrames {
 public:
  virtual ~SimFrames() = default;
  virtual const SimInfo& info() const = 0;
  virtual std::size_t frame_count() const = 0;
  /// Frame `index` < frame_count(); throws InputError otherwise or on bad data.
  virtual SimFrame frame(std::size_t index) const = 0;
};

/// Where a foreign simulation says the punch is.
enum class PunchSource {
  speed,   ///< a constant speed from a start: y_p(t) = punch_start_y_mm − punch_speed_mm_s (t − punch_start_time_s)
  type,    ///< the particles of `punch_type` are the punch: y_p = min(y − r) over them; they leave the grains
  column,  ///< a dump column (`punch_column`, the file's length unit) holds y_p, the same on every row of a frame
};

/// Block `foreign` of the kinematics (and compare) config: how a LAMMPS/LIGGGHTS file maps onto grainflow's
/// conventions. Units are the file's: an H5MD `unit` attribute wins where there is one.
struct ForeignSimParams {
  double length_mm_per_unit = 1;   ///< `length_unit`: m | cm | mm | um (LIGGGHTS `units si`: m)
  double time_s_per_unit = 1;      ///< `time_unit`: s | ms | us
  bool length_unit_given = false;  ///< false: the H5MD `unit` attribute is required (a dump has none: error)
  double timestep = 0;             ///< `timestep`: time of one TIMESTEP of a dump, in time_unit (dumps have no time)
  PunchSource punch = PunchSource::speed;  ///< `punch`: speed | type | column
  double punch_speed_mm_s = 0;             ///< `punch_speed_mm_s` (speed): downward, > 0
  double punch_start_y_mm = 0;             ///< `punch_start_y_mm` (speed): y_p at punch_start_time_s, after origin_mm
  double punch_start_time_s = 0;           ///< `punch_start_time_s` (speed)
  int punch_type = 0;         ///< `punch_type` (type): the dump's `type` column value of the punch's particles
  std::string punch_column;   ///< `punch_column` (column): name of the dump column holding y_p
  double punch_width_mm = 0;  ///< `punch_width_mm`: 2D; 0 with punch: type = measured from its particles
  double radius_mm = 0;       ///< `radius_mm`: every particle's radius when the file has none
  std::vector<double> origin_mm = {0, 0, 0};  ///< `origin_mm`: file point (converted to mm) that becomes (0, 0, 0)
};

/// Read block `foreign` of `doc` (unknown keys and bad choices are ConfigErrors naming file, line and key).
ForeignSimParams read_foreign_sim_params(const ConfigDocument& doc);

/// What a file is, by its content: grainflow's sim.h5 (/particles/grains), another code's H5MD (/h5md and
/// /particles/<group>), a LAMMPS-style dump (first line "ITEM: TIMESTEP"), or none of these.
enum class SimFileKind { grainflow_sim, foreign_h5md, lammps_dump, none };
SimFileKind detect_sim_file(const std::filesystem::path& path);

/// Open a foreign simulation (foreign_h5md or lammps_dump) with `params`; InputError naming the file, and for a
/// dump the line and column (or the config key) at fault. A dump is read once, whole (it is text: a few MB).
std::unique_ptr<SimFrames> open_foreign_sim(const std::filesystem::path& path, const ForeignSimParams& params);

}  // namespace grainflow
