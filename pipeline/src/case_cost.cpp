// SPDX-License-Identifier: MIT
#include "case_cost.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "grainflow/core/numeric.hpp"
#include "grainflow/core/sim_file.hpp"

namespace grainflow::pipeline::detail {

namespace {

StepCost sum_steps(const std::vector<SolverRecord>& rows, std::size_t begin, std::size_t end, int max_sweeps) {
  StepCost c;
  double sweeps = 0, capped = 0, contacts = 0, active = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const SolverRecord& r = rows[i];
    c.cpu_s += r.cpu_s, c.wall_s += r.wall_s;  // NaN (a file without CPU times) stays NaN
    sweeps += r.iterations, capped += r.iterations >= max_sweeps;
    contacts += double(r.contacts), active += double(r.active_contacts);
  }
  c.steps = static_cast<long long>(end - begin);
  const double n = c.steps > 0 ? double(c.steps) : kNaN;
  c.cpu_s_per_step = c.cpu_s / n, c.wall_s_per_step = c.wall_s / n;
  c.sweeps_per_step = sweeps / n, c.capped_fraction = capped / n;
  c.contacts_per_step = contacts / n, c.active_contacts_per_step = active / n;
  return c;
}
}  // namespace

CaseCost case_cost(const std::filesystem::path& sim_h5, const nscd::Scenario& s, double full_travel_mm) {
  const std::vector<SolverRecord> rows = read_solver_records(sim_h5);
  const long long settle_steps = s.settle_steps();
  const double step_s = s.time.step / s.unit_system().time_per_s;
  const double travel_per_step_mm = s.punch.speed_mm_s * step_s;
  const int max_sweeps = s.solver.max_iterations;

  // Rows are steps 1, 2, ... in order: the first settle_steps settle the bed, the rest indent.
  std::size_t settle_end = 0;
  while (settle_end < rows.size() && rows[settle_end].step <= settle_steps) ++settle_end;
  std::size_t window_end = settle_end;
  while (window_end < rows.size() &&
         double(rows[window_end].step - settle_steps) * travel_per_step_mm <= kCostWindowMm + 1e-9)
    ++window_end;

  CaseCost c;
  c.spheres = s.sphere_count();
  c.settle = sum_steps(rows, 0, settle_end, max_sweeps);
  c.indentation = sum_steps(rows, settle_end, rows.size(), max_sweeps);
  c.first_mm = sum_steps(rows, settle_end, window_end, max_sweeps);
  c.first_mm_travel_mm = double(c.first_mm.steps) * travel_per_step_mm;
  c.travel_done_mm = double(c.indentation.steps) * travel_per_step_mm;
  c.full_travel_mm = full_travel_mm;
  c.full_indentation_steps = static_cast<long long>(std::ceil(full_travel_mm / travel_per_step_mm - 1e-9));
  // A scenario without settling contributes none; one whose settling rows are missing cannot be projected.
  const double settle_scale = settle_steps == 0    ? 0.0
                              : c.settle.steps > 0 ? double(settle_steps) / double(c.settle.steps)
                                                   : kNaN;
  c.projected_cpu_s = c.settle.cpu_s * settle_scale + double(c.full_indentation_steps) * c.first_mm.cpu_s_per_step;
  c.projected_wall_s = c.settle.wall_s * settle_scale + double(c.full_indentation_steps) * c.first_mm.wall_s_per_step;
  return c;
}

}  // namespace grainflow::pipeline::detail
