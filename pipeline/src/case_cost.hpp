// SPDX-License-Identifier: MIT
#pragma once
// What a case's simulation cost, read from sim.h5's per-step solver records, and its projection to the full
// travel of the scale's scenario (issue 10, point 4: the paper scale's cost per step and the projected run).
#include <filesystem>

#include "grainflow/nscd/scenario.hpp"

namespace grainflow::pipeline::detail {

/// Means over a run of steps; NaN where the file did not record the figure (CPU before it had a column).
struct StepCost {
  long long steps = 0;
  double cpu_s = 0, wall_s = 0;  ///< totals
  double cpu_s_per_step = 0, wall_s_per_step = 0;
  double sweeps_per_step = 0;
  double capped_fraction = 0;  ///< steps whose solve stopped at solver.max_iterations
  double contacts_per_step = 0, active_contacts_per_step = 0;
};

struct CaseCost {
  long long spheres = 0;
  StepCost settle;       ///< the steps before indentation (those in the file)
  StepCost indentation;  ///< every indentation step in the file
  /// The first kCostWindowMm of travel (the paper scale's measurement: the bed's landing is over by then, it
  /// happens while settling), or all of the travel done when it is shorter.
  StepCost first_mm;
  double first_mm_travel_mm = 0;  ///< the travel that `first_mm` covers
  double travel_done_mm = 0;
  double full_travel_mm = 0;  ///< the scale's scenario's travel, the projection's target
  long long full_indentation_steps = 0;
  /// settle's measured CPU (projected to all its steps when the file holds only some) + the full travel's steps ×
  /// first_mm's CPU per step. Wall the same with wall times.
  double projected_cpu_s = 0, projected_wall_s = 0;
};

/// Travel over which the cost per step is measured, mm.
inline constexpr double kCostWindowMm = 1.0;

/// The cost of `sim_h5`, run from `scenario` (its settle steps, step and punch speed), projected to
/// `full_travel_mm` of travel at the same speed and step. InputError naming the file if it cannot be read.
CaseCost case_cost(const std::filesystem::path& sim_h5, const nscd::Scenario& scenario, double full_travel_mm);

}  // namespace grainflow::pipeline::detail
