// SPDX-License-Identifier: MIT
#pragma once
// sim.h5's writer. The layout, its reader and the types both use (SolverRecord, RestartState) are in core
// (grainflow/core/sim_file.hpp).
#include <filesystem>
#include <memory>
#include <string>

#include "grainflow/core/sim_file.hpp"

namespace grainflow::nscd {

/// Units and geometry stored as attributes of /parameters besides SimInfo.
struct SimParameters {
  std::string rescale;                                        ///< paper | none
  double length_per_mm = 1, time_per_s = 1, gravity_sim = 0;  ///< the solver's unit system
  double dt_sim = 0;                                          ///< time step in simulation units
  double floor_y_mm = 0;                                      ///< y of the floor (−bed height)
  long long output_every_steps = 1;
  long long settle_steps = 0;  ///< steps before the punch moves
  long seed = 0;
  std::string author;       ///< /h5md/author/name; empty: the user's name (resolve_author)
  bool periodic_z = false;  ///< box boundary along z (H5MD box@boundary)
};

/// The H5MD author: `configured` if not empty (scenario key output.author), else the user's full name from the
/// passwd entry (GECOS, up to its first comma), else $USER / $LOGNAME, else the login name of the uid; never
/// the program's name. Throws InputError naming the key if nothing is found.
std::string resolve_author(const std::string& configured);

/// Appends frames to sim.h5. Create a new file with `create`, continue one with `open_for_restart`. The file is
/// written in HDF5's SWMR mode from the first frame or flush on (docs/nscd.md, "Watching a run"): readers in other
/// processes see every flushed frame while it runs, and a kill -9 keeps them.
class SimWriter {
 public:
  /// Create `path` (replacing it) in the HDF5 1.10 format with the header, /parameters, empty extendable datasets
  /// and an empty /restart record (step = -1), so that SWMR writing needs no new object later.
  static SimWriter create(const std::filesystem::path& path, const SimInfo& info, const SimParameters& params);
  /// Open an existing sim.h5 for appending after its /restart state; datasets longer than the restart's
  /// counters (a crash between frame and restart record) are cut back. A file left marked "open for writing" by a
  /// killed SWMR writer is reopened all the same; a file from before SWMR is continued without it. Throws
  /// InputError if `path` has no restart state, or if a reader still holds it open (its lock).
  static SimWriter open_for_restart(const std::filesystem::path& path, RestartState& state_out);

  ~SimWriter();
  SimWriter(SimWriter&&) noexcept;
  SimWriter& operator=(SimWriter&&) noexcept;

  /// Buffer one step's statistics (written with the next frame).
  void add_solver_record(const SolverRecord& record);
  /// Replace /parameters/scenario (a continued run whose travel was changed: same_run_but_travel). Before the
  /// first write_frame or flush: SWMR writing allows no new attribute after that.
  void replace_scenario_yaml(const std::string& yaml);
  /// Append a frame (with `punch_force_N`), the buffered solver records and the restart state, then flush.
  void write_frame(const SimFrame& frame, const double punch_force_N[3], RestartState restart);
  /// Flush buffered solver records (before stopping).
  void flush();
  /// End of the run: write buffered records, close every HDF5 object and the file, fsync it and its directory;
  /// throws InputError (is the disk full?) if any of it fails. The destructor does the same, ignoring errors.
  void close();

  const std::filesystem::path& path() const;
  long long frame_count() const;

 private:
  struct Impl;
  explicit SimWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace grainflow::nscd
