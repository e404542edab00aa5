// SPDX-License-Identifier: MIT
#pragma once
// Small sim.h5 files for tests, written through nscd's real writer from prescribed motions: 1 mm spheres, μ 0.4,
// and a restart state that is the frame itself (the tests read frames, not restarts).
#include <cstddef>
#include <string>

#include "grainflow/nscd/sim_file.hpp"

namespace grainflow::test {

/// Box and punch of a test run, mm.
struct SimGeometry {
  double box_length_mm = 0, box_height_mm = 0, box_thickness_mm = 0;
  double punch_width_mm = 0, punch_height_mm = 0, punch_thickness_mm = 0;
};

/// SimInfo of `n` spheres of radius 0.5 mm, μ = 0.4, the punch at `punch_speed_mm_s`, `scenario_yaml` stored.
inline SimInfo sim_info(std::size_t n, const SimGeometry& g, double punch_speed_mm_s,
                        const std::string& scenario_yaml) {
  SimInfo info;
  info.particle_count = n;
  info.radius_mm.assign(n, 0.5);
  info.box_length_mm = g.box_length_mm, info.box_height_mm = g.box_height_mm,
  info.box_thickness_mm = g.box_thickness_mm;
  info.punch_width_mm = g.punch_width_mm, info.punch_height_mm = g.punch_height_mm;
  info.punch_thickness_mm = g.punch_thickness_mm;
  info.punch_speed_mm_s = punch_speed_mm_s;
  info.friction = 0.4;
  info.scenario_yaml = scenario_yaml;
  return info;
}

/// Append `frame` (no force on the punch) with the restart state the frame itself gives.
inline void write_frame(nscd::SimWriter& writer, const SimFrame& frame, double punch_speed_mm_s) {
  const std::size_t n = frame.position_mm.size() / 3;
  RestartState restart;
  restart.step = frame.step, restart.time = frame.time_s;
  restart.position = frame.position_mm, restart.velocity = frame.velocity_mm_s;
  restart.angular_velocity.assign(3 * n, 0.0), restart.orientation.assign(4 * n, 0.0);
  restart.punch_centre = {0, 0, 0}, restart.punch_velocity = {0, -punch_speed_mm_s, 0};
  const double force[3] = {0, 0, 0};
  writer.write_frame(frame, force, restart);
}

}  // namespace grainflow::test
