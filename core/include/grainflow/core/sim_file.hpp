// SPDX-License-Identifier: MIT
#pragma once
// sim.h5: the simulation's output in the H5MD layout (design.md, "File contract"). Physical units only:
// positions mm, velocities mm/s, time s, of the unscaled system, whatever units the solver ran in.
//
// It follows H5MD 1.1 and its units module (docs/nscd.md, "sim.h5"): every string attribute that H5MD defines is a
// fixed-length ASCII string, every element's `value` (and `time`) carries a `unit` attribute.
//   /h5md                      attrs version = [1, 1]; /h5md/author (name: the user, resolve_author),
//                              /h5md/creator (name, version); /h5md/modules/units (version = [1, 0])
//   /particles/grains/box      attrs dimension = 3 (scalar), boundary = [none, none, none|periodic];
//                              edges/{step,time,value}: (frames, 3, 3) edge vectors diag(L, H, T), mm
//   /particles/grains/{position,velocity}/{step,time,value}
//                              step (frames) int64, time (frames) s, value (frames, N, 3) mm | mm s-1, chunked
//   /particles/grains/radius   (N) mm
//   /observables/punch_bottom_y/{step,time,value}      y_p of the punch's bottom face, mm
//   /observables/punch_force/{step,time,value}         (frames, 3) mean force of the grains on the punch, N
//   /observables/dt/{step,time,value}                  the nominal time between frames, s (MDAnalysis's ts.dt)
//   /solver/{step,time,iterations,residual,converged,contacts,active_contacts,max_overlap_mm,
//            normal_impulse_sum,wall_s}                 one row per time step (outside /observables, whose
//                                                       children MDAnalysis reads as per-frame elements)
//   /parameters                attrs: scenario (the YAML, variable-length UTF-8), units, geometry, μ, ...
//   /restart                   the complete state at the last frame (see RestartState), overwritten per frame
//
// nscd writes it (grainflow/nscd/sim_file.hpp); this header reads it, and holds the types reader and writer share.
//
// Every frame is flushed to disk before the next step, so a run that is stopped keeps every complete frame. The
// file is written in SWMR mode (HDF5 1.10 format): while `simulate` runs, and after it was killed, a SWMR reader
// (this one, h5py's File(..., swmr=True)) reads every flushed frame; docs/nscd.md, "Watching a run".
// Files written before H5MD 1.1 conformance (variable-length strings, no units, no edges, no dt) still read and
// continue (the writer then appends only the elements the file has).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "grainflow/core/sim_frames.hpp"

namespace grainflow {

/// Reads sim.h5 frame by frame (never the whole file).
class SimReader final : public SimFrames {
 public:
  /// Throws InputError naming the file (and the missing dataset) on bad input.
  explicit SimReader(const std::filesystem::path& sim_h5);
  ~SimReader() override;
  SimReader(SimReader&&) noexcept;
  SimReader& operator=(SimReader&&) noexcept;

  const SimInfo& info() const override;
  std::size_t frame_count() const override;
  /// Frame `index` < frame_count(); throws InputError otherwise.
  SimFrame frame(std::size_t index) const override;
  /// For a run still being written (docs/nscd.md, "Watching a run"): re-reads how many frames the file holds
  /// complete now and returns the new frame_count(). The reader's view is the one of its open (or last refresh).
  std::size_t refresh();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Statistics of one time step, physical units.
struct SolverRecord {
  long long step = 0;
  double time_s = 0;
  int iterations = 0;
  double residual = 0;
  bool converged = false;
  long long contacts = 0;
  long long active_contacts = 0;
  double max_overlap_mm = 0;
  double normal_impulse_sum = 0;  ///< Σ r_n in simulation units (for a check against the weight)
  double wall_s = 0;              ///< wall-clock seconds of the step
  /// CPU seconds of the step, all threads of the process (the fair figure on a shared machine); NaN in files
  /// written before this column existed.
  double cpu_s = 0;
};

/// Everything needed to continue a run bit for bit from a saved frame: the solver's state in SIMULATION units
/// (as it was in memory, so that a restart is exact), plus the progress counters.
struct RestartState {
  long long step = 0;         ///< steps done (settling + indentation)
  double time = 0;            ///< World::time, simulation units
  double surface_y = 0;       ///< World y of the initial free surface (output y = 0), simulation units
  long long frame_count = 0;  ///< frames written including this one
  long long solver_rows = 0;  ///< rows of /solver written
  std::vector<double> position, velocity, angular_velocity;  ///< 3N each
  std::vector<double> orientation;                           ///< 4N, (w, x, y, z)
  std::vector<double> punch_centre, punch_velocity;          ///< 3 each
  std::vector<std::uint64_t> cache_key;                      ///< warm start: contact keys
  std::vector<double> cache_impulse;                         ///< 3 per key
  std::string rng_state;  ///< std::mt19937_64 state (operator<<), for any later stochastic stage
};

/// Read the /restart state of `path` (for tests and tools); throws InputError if absent.
RestartState read_restart_state(const std::filesystem::path& path);
/// Read /solver (for reports and tests).
std::vector<SolverRecord> read_solver_records(const std::filesystem::path& path);

/// /parameters/floor_y_mm of a sim.h5: the y of the floor (−bed height), mm; throws InputError if absent.
double read_floor_y_mm(const std::filesystem::path& path);

}  // namespace grainflow
