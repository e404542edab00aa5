// SPDX-License-Identifier: MIT
// Settling a bed under gravity over a given simulated time with grainflow's NSCD, for the side-by-side run
// with LIGGGHTS in tools/bench_nscd_vs_liggghts.sh (which is the way to call it):
//
//   bench_nscd_settle pack N bed.data        random packing (nscd make_packing, seed 11) of N spheres d = 1 in an
//                                            open box (N ≤ 5,000: 20×20 d footprint, else 40×25 d), written as a
//                                            LIGGGHTS data file (atom_style granular, density 1)
//   bench_nscd_settle run bed.data T [key=value ...]
//                                            settle the bed of the data file for T time units (d = 1, ρ = 1,
//                                            g = 10, μ = 0.4 everywhere); keys: h (1e-2), tolerance (1e-4),
//                                            max_iterations (1000), order (height|key), symmetric (0|1),
//                                            relaxation (1), recovery (0), local_margin (1), sink (0), threads (1),
//                                            trace (0: 1 prints one line per step on stderr)
//
// `run` prints one `key value` line per figure: CPU seconds (process CPU time, all threads), steps, sweeps per
// step, capped steps, CPU ns per contact-iteration of the solve, the largest interpenetration over the run,
// the final floor force and wall forces against the bed weight, the final rms, 99th-percentile and max speed
// (in √(g d)) and
// the bed's top height and mean centre height.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "grainflow/core/text.hpp"
#include "grainflow/nscd/packing.hpp"
#include "grainflow/nscd/stepper.hpp"

using namespace grainflow::nscd;

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Box {
  double x, y, z;
};

Box box_for(std::size_t count) {
  const double fx = count <= 5000 ? 20 : 40, fz = count <= 5000 ? 20 : 25;
  // Twice the height the spheres fill at 0.58, so that the LIGGGHTS domain holds the bed with room above.
  const double height = static_cast<double>(count) * std::numbers::pi / 6 / 0.58 / (fx * fz);
  return {fx, 2 * height, fz};
}

int pack(std::size_t count, const std::string& path) {
  const Box box = box_for(count);
  PackingParams p;
  p.count = count;
  p.diameter = 1;
  p.lower = {0, 0, 0};
  p.upper = {box.x, 0.5 * box.y, box.z};
  p.seed = 11;
  const Packing packing = make_packing(p, {true, 2});
  std::ofstream out(path);
  out.precision(17);
  out << "LIGGGHTS data file: grainflow nscd make_packing, seed 11, bulk fraction " << packing.packing_fraction
      << "\n\n"
      << count << " atoms\n1 atom types\n\n"
      << "0 " << box.x << " xlo xhi\n0 " << box.y << " ylo yhi\n0 " << box.z << " zlo zhi\n\nAtoms\n\n";
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3& q = packing.position[i];
    out << i + 1 << " 1 1 1 " << q.x << ' ' << q.y << ' ' << q.z << '\n';
  }
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
  std::cout << "packing_fraction " << packing.packing_fraction << "\ncoordination " << packing.coordination
            << "\nmax_overlap_d " << packing.max_overlap << '\n';
  return 0;
}

/// The centres and box of a LIGGGHTS data file written by pack().
std::vector<Vec3> read_bed(const std::string& path, Box& box) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::vector<Vec3> centres;
  bool atoms = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    if (!atoms) {
      double lo = 0, hi = 0;
      std::string a, b;
      if (line.find("xlo") != std::string::npos && (ls >> lo >> hi)) box.x = hi;
      if (line.find("ylo") != std::string::npos && (ls >> lo >> hi)) box.y = hi;
      if (line.find("zlo") != std::string::npos && (ls >> lo >> hi)) box.z = hi;
      if (grainflow::trim(line) == "Atoms") atoms = true;
      continue;
    }
    long id = 0, type = 0;
    double diameter = 0, density = 0;
    Vec3 q;
    if (ls >> id >> type >> diameter >> density >> q.x >> q.y >> q.z) centres.push_back(q);
  }
  if (centres.empty()) throw std::runtime_error(path + ": no atoms");
  return centres;
}

int run(const std::string& path, double duration, const std::vector<std::string>& options) {
  StepParams params;
  params.dt = 1e-2;
  params.tolerance = 1e-4;
  params.max_iterations = 1000;
  params.sweep_order = SweepOrder::height;
  int threads = 1;
  bool trace = false;  // one line per step on stderr
  double mu = 0.4;
  for (const std::string& o : options) {
    const auto eq = o.find('=');
    if (eq == std::string::npos) throw std::runtime_error("option '" + o + "' is not key=value");
    const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    if (key == "h")
      params.dt = std::stod(value);
    else if (key == "tolerance")
      params.tolerance = std::stod(value);
    else if (key == "max_iterations")
      params.max_iterations = std::stoi(value);
    else if (key == "order")
      params.sweep_order = value == "key" ? SweepOrder::key : SweepOrder::height;
    else if (key == "symmetric")
      params.symmetric_sweeps = value != "0";
    else if (key == "relaxation")
      params.relaxation = std::stod(value);
    else if (key == "recovery")
      params.overlap_recovery = std::stod(value);
    else if (key == "threads")
      threads = std::stoi(value);
    else if (key == "trace")
      trace = value != "0";
    else if (key == "mu")
      mu = std::stod(value);
    else if (key == "sink")
      params.sink_tolerance = std::stod(value);
    else if (key == "local_margin")
      params.local_margin = value != "0";
    else
      throw std::runtime_error("unknown option '" + key + "'");
  }
  params.parallel_solver = threads > 1;
  Box box{};
  const std::vector<Vec3> centres = read_bed(path, box);
  World world;
  world.gravity = {0, -10, 0};
  world.set_friction(0, 0, mu);
  world.add_plane({0, 0, 0}, {0, 1, 0});  // floor: plane 0
  world.add_plane({0, 0, 0}, {1, 0, 0});
  world.add_plane({box.x, 0, 0}, {-1, 0, 0});
  world.add_plane({0, 0, 0}, {0, 0, 1});
  world.add_plane({0, 0, box.z}, {0, 0, -1});
  for (const Vec3& q : centres) world.add_sphere(q, 0.5, 1.0);
  const double weight = static_cast<double>(world.size()) * world.mass[0] * 10.0;

  const auto steps = static_cast<long>(std::llround(duration / params.dt));
  Stepper stepper;
  const grainflow::RunOptions run_options{true, threads};
  double sweeps = 0, contact_iterations = 0, solve_wall_s = 0, step_wall_s = 0, max_overlap = 0, capped = 0,
         contacts = 0;
  const double cpu0 = cpu_seconds();
  for (long k = 0; k < steps; ++k) {
    const StepStats st = stepper.step(world, params, run_options);
    sweeps += st.iterations;
    contact_iterations += static_cast<double>(st.contacts) * st.iterations;
    contacts = static_cast<double>(st.contacts);
    solve_wall_s += st.solve_s;
    step_wall_s += st.total_s;
    max_overlap = std::max(max_overlap, st.max_overlap);
    capped += st.converged ? 0 : 1;
    if (trace)
      std::cerr << "step " << k << " sweeps " << st.iterations << " residual " << st.residual << " contacts "
                << st.contacts << " active " << st.active_contacts << " overlap " << st.max_overlap << '\n';
  }
  const double cpu_s = cpu_seconds() - cpu0;
  // CPU time of the solve: the step's CPU time times the solve's share of the wall time (as bench_nscd).
  const double solve_cpu_s = step_wall_s > 0 ? cpu_s * solve_wall_s / step_wall_s : 0.0;

  // Forces of the last step: what the spheres exert on the floor and walls, divided by h.
  const ContactProblem& P = stepper.problem();
  const double floor_force = -obstacle_impulse(P, ContactKind::sphere_plane, 0).y / params.dt;
  double wall_force = 0;
  for (int wall = 1; wall < 5; ++wall) wall_force -= obstacle_impulse(P, ContactKind::sphere_plane, wall).y / params.dt;
  double v2 = 0, v_max = 0, top = 0, mean_y = 0;
  for (std::size_t i = 0; i < world.size(); ++i) {
    mean_y += world.position[i].y / static_cast<double>(world.size());
    v2 += norm2(world.velocity[i]);
    v_max = std::max(v_max, norm(world.velocity[i]));
    top = std::max(top, world.position[i].y + 0.5);
  }
  const double v_ref = std::sqrt(10.0);  // √(g d)
  const double rms = std::sqrt(v2 / static_cast<double>(world.size()));
  // A few rattlers (loose spheres rolling on the surface) dominate rms and max speed; the 99th percentile
  // says whether the bed as a whole is at rest.
  std::vector<double> speed(world.size());
  for (std::size_t i = 0; i < world.size(); ++i) speed[i] = norm(world.velocity[i]);
  const std::size_t p99 = (99 * speed.size()) / 100;
  std::nth_element(speed.begin(), speed.begin() + static_cast<std::ptrdiff_t>(p99), speed.end());
  const double speed_p99 = speed[p99];

  std::cout << "spheres " << world.size() << "\nsimulated_time " << static_cast<double>(steps) * params.dt << "\nh "
            << params.dt << "\nsteps " << steps << "\ncpu_s " << cpu_s << "\nsolve_share "
            << (step_wall_s > 0 ? solve_wall_s / step_wall_s : 0.0) << "\nsweeps_per_step "
            << sweeps / static_cast<double>(steps) << "\ncapped_steps " << capped << "\ncontacts_last_step " << contacts
            << "\nns_per_contact_iteration " << (contact_iterations > 0 ? 1e9 * solve_cpu_s / contact_iterations : 0.0)
            << "\nmax_overlap_d " << max_overlap << "\nweight " << weight << "\nfloor_force " << floor_force
            << "\nwall_force_y " << wall_force << "\nfloor_plus_walls_over_weight "
            << (floor_force + wall_force) / weight << "\nrms_speed_sqrt_gd " << rms / v_ref << "\nmax_speed_sqrt_gd "
            << v_max / v_ref << "\np99_speed_sqrt_gd " << speed_p99 / v_ref << "\ntop_y " << top << "\nmean_y "
            << mean_y << '\n';
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() == 3 && args[0] == "pack") return pack(static_cast<std::size_t>(std::stoul(args[1])), args[2]);
    if (args.size() >= 3 && args[0] == "run")
      return run(args[1], std::stod(args[2]), std::vector<std::string>(args.begin() + 3, args.end()));
    std::cerr << "usage: bench_nscd_settle pack N bed.data | run bed.data T [key=value ...]\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_nscd_settle: " << e.what() << '\n';
    return 1;
  }
}
