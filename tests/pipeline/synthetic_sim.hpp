// SPDX-License-Identifier: MIT
#pragma once
// sim.h5 files whose 3D analyses have a known answer, written with the real nscd writer.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "grainflow/nscd/sim_file.hpp"

namespace grainflow::test {

inline std::filesystem::path pipeline_scratch(const std::string& name) {
  namespace fs = std::filesystem;
  fs::path p = fs::temp_directory_path() / ("gf_pipeline_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

/// A box 40 × 20 × 6 mm (walled in z unless `periodic`), a 10 mm punch (D = 5 mm) at 10 mm/s, d = 1 mm.
inline std::string synthetic_scenario_yaml(bool periodic) {
  return std::string("box: { length_mm: 40, height_mm: 20, thickness_mm: 6, periodic_z: ") +
         (periodic ? "true" : "false") +
         " }\npunch: { width_mm: 10, height_mm: 10, thickness_mm: 6, speed_mm_s: 10, travel_mm: 3 }\n"
         "particles: { diameter_mm: 1, count: 100 }\n";
}

/// Spheres of d = 1 mm: per frame positions and velocities (3N each) and the punch face's y.
struct SyntheticRun {
  std::vector<std::vector<double>> position, velocity;
  std::vector<double> punch_y_mm;
  double floor_y_mm = -10.0;
  bool periodic = false;
  std::size_t count() const { return position.empty() ? 0 : position[0].size() / 3; }
};

inline void write_synthetic_sim(const SyntheticRun& run, const std::filesystem::path& path) {
  using namespace grainflow::nscd;
  const std::size_t n = run.count();
  SimInfo info;
  info.particle_count = n;
  info.radius_mm.assign(n, 0.5);
  info.box_length_mm = 40, info.box_height_mm = 20, info.box_thickness_mm = 6;
  info.punch_width_mm = 10, info.punch_height_mm = 10, info.punch_thickness_mm = 6;
  info.punch_speed_mm_s = 10;
  info.friction = 0.4;
  info.scenario_yaml = synthetic_scenario_yaml(run.periodic);
  SimParameters p;
  p.rescale = "none";
  p.floor_y_mm = run.floor_y_mm;
  p.output_every_steps = 10;
  auto w = SimWriter::create(path, info, p);
  const double force[3] = {0, 0, 0};
  for (std::size_t k = 0; k < run.position.size(); ++k) {
    SimFrame f;
    f.step = 10LL * static_cast<long long>(k);
    f.time_s = -run.punch_y_mm[k] / 10.0;
    f.punch_bottom_y_mm = run.punch_y_mm[k];
    f.position_mm = run.position[k];
    f.velocity_mm_s = run.velocity[k];
    RestartState r;
    r.step = f.step;
    r.frame_count = static_cast<long long>(k + 1);
    r.position = f.position_mm;
    r.velocity = f.velocity_mm_s;
    r.angular_velocity.assign(3 * n, 0.0);
    r.orientation.assign(4 * n, 0.0);
    r.punch_centre = {0, 5 + run.punch_y_mm[k], 3};
    r.punch_velocity = {0, -10, 0};
    r.rng_state = "1";
    w.write_frame(f, force, r);
  }
  w.close();
}

}  // namespace grainflow::test
