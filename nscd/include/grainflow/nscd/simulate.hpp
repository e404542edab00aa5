// SPDX-License-Identifier: MIT
#pragma once
// The punch-indentation run: scenario → packing → settling under gravity → punch driven at constant velocity
// into the free surface → sim.h5 (sim_file.hpp).
#include <filesystem>
#include <functional>

#include "grainflow/core/progress.hpp"
#include "grainflow/nscd/scenario.hpp"

namespace grainflow::nscd {

struct SimulateOptions {
  std::filesystem::path output;  ///< sim.h5
  /// Continue the run recorded in `output` from its last frame (same scenario required). The result equals
  /// that of an uninterrupted run bit for bit.
  bool restart = false;
  /// Replace an existing `output`. Without it (and without `restart`) an existing file is refused before any
  /// work, so that a new run never truncates a finished simulation.
  bool overwrite = false;
  /// Called after each frame is on disk with the number of frames in the file (tests use it to stop a run).
  std::function<void(long long frames)> on_frame;
};

/// What a run did.
struct SimulateSummary {
  std::size_t particles = 0;
  long long steps = 0;              ///< steps done in this call
  long long frames = 0;             ///< frames in the file
  double packing_fraction = 0;      ///< bulk solid fraction of the initial packing (0 on restart)
  double coordination = 0;          ///< mean contacts per sphere (geometric, gap < 2 % d) of the packing
  double q6 = 0;                    ///< bond order of the packing (FCC: 0.575)
  double settled_coordination = 0;  ///< 2 × active contacts / N at the end of settling (0 on restart past it)
  double mean_iterations = 0;       ///< solver sweeps per step
  double max_overlap_mm = 0;        ///< largest interpenetration seen
  double wall_s = 0;
};

/// Largest overlap tolerated before a run is stopped as unstable, in diameters.
inline constexpr double kOverlapStopFraction = 0.05;

/// Run `scenario`. The sphere centres are packed (packing.hpp) in x ∈ [−L/2, L/2], z ∈ [0, T] above a floor,
/// settled for `time.settle_time`; then the free surface y_s is taken as the highest sphere top under the
/// punch plus one step's travel v_p h (so that the first mid-point does not overlap), coordinates are shifted
/// so that y_s = 0, and the punch (bottom face at 0) moves down at
/// `punch.speed_mm_s` (re-imposed every step) for `punch.travel_mm`. The first frame is written at the start of
/// indentation, then one every `output.every_steps` steps and at the end; each frame is flushed with a restart
/// record. Drives a ProgressBar over steps and polls check_interrupted() every step (Interrupted leaves the
/// complete frames in the file). A NaN state or an overlap above kOverlapStopFraction·d stops the run with an
/// InputError saying to lower `time.step`, keeping what was written.
SimulateSummary simulate(const Scenario& scenario, const SimulateOptions& options, const RunOptions& run = {});

}  // namespace grainflow::nscd
