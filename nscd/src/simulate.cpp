// SPDX-License-Identifier: MIT
#include "grainflow/nscd/simulate.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <sstream>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/nscd/packing.hpp"
#include "grainflow/nscd/sim_file.hpp"
#include "grainflow/nscd/stepper.hpp"

namespace grainflow::nscd {
namespace {

// Material ids of the World's friction table.
constexpr int kBall = 0, kWall = 1, kPunch = 2, kGlass = 3;

/// Coulomb μ of the ball–ball, ball–wall, ball–glass (glass and back wall) and ball–punch pairs, and the
/// rolling resistance of every pair.
void set_materials(World& w, const MaterialParams& m) {
  w.set_friction(kBall, kBall, m.ball_ball);
  w.set_friction(kBall, kWall, m.ball_wall);
  w.set_friction(kBall, kGlass, m.ball_glass < 0 ? m.ball_wall : m.ball_glass);
  w.set_friction(kBall, kPunch, m.ball_punch);
  for (const int other : {kBall, kWall, kGlass}) w.set_rolling(kBall, other, m.rolling);
  w.set_rolling(kBall, kPunch, m.punch_rolling < 0 ? m.rolling : m.punch_rolling);
}

/// The friction in force while the bed settles (packing.settle_friction, else the materials'); no rolling
/// resistance while settling with its own friction.
MaterialParams settling_materials(const Scenario& s) {
  if (s.packing.settle_friction < 0) return s.materials;
  const double mu = s.packing.settle_friction;
  return MaterialParams{mu, mu, mu, mu, 0.0, 0.0};
}

/// The box, gravity and friction of a scenario, in simulation units, without spheres. World frame: floor at
/// y = 0, x ∈ [−L/2, L/2], glass at z = 0, back wall at z = T, open top.
World make_empty_world(const Scenario& s, const UnitSystem& u) {
  World w;
  w.gravity = {0, -u.gravity, 0};
  w.set_material_count(4, s.materials.ball_ball);
  set_materials(w, settling_materials(s));
  const double half_l = 0.5 * u.length(s.box.length_mm), t = u.length(s.box.thickness_mm);
  w.add_plane({0, 0, 0}, {0, 1, 0}, kWall);        // floor
  w.add_plane({-half_l, 0, 0}, {1, 0, 0}, kWall);  // left wall
  w.add_plane({half_l, 0, 0}, {-1, 0, 0}, kWall);  // right wall
  if (s.box.periodic_z) {
    w.period_z = t;  // no glass, no back wall
  } else {
    w.add_plane({0, 0, 0}, {0, 0, 1}, kGlass);   // the glass
    w.add_plane({0, 0, t}, {0, 0, -1}, kGlass);  // back wall
  }
  return w;
}

/// Highest sphere top under the punch's footprint: where the punch's bottom face starts.
double free_surface_y(const World& w, double half_width, double thickness) {
  double top = -1;
  bool any = false;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const Vec3& p = w.position[i];
    const double r = w.radius[i];
    if (std::abs(p.x) <= half_width + r && p.z <= thickness + r) {
      top = any ? std::max(top, p.y + r) : p.y + r;
      any = true;
    }
  }
  if (!any) throw InputError("simulate: no sphere lies under the punch after settling; add spheres or widen it");
  return top;
}

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& p : v) out.insert(out.end(), {p.x, p.y, p.z});
  return out;
}

std::vector<Vec3> unflatten(const std::vector<double>& v) {
  std::vector<Vec3> out(v.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return out;
}

RestartState capture(const World& w, const Stepper& stepper, long long step, double surface_y, const std::string& rng) {
  RestartState r;
  r.step = step;
  r.time = w.time;
  r.surface_y = surface_y;
  r.position = flatten(w.position);
  r.velocity = flatten(w.velocity);
  r.angular_velocity = flatten(w.angular_velocity);
  r.orientation.reserve(4 * w.size());
  for (const auto& q : w.orientation) r.orientation.insert(r.orientation.end(), {q.w, q.x, q.y, q.z});
  r.punch_centre = {w.punch->centre.x, w.punch->centre.y, w.punch->centre.z};
  r.punch_velocity = {w.punch->velocity.x, w.punch->velocity.y, w.punch->velocity.z};
  r.cache_key = stepper.cache().key;
  r.cache_impulse = flatten(stepper.cache().impulse);
  r.rng_state = rng;
  return r;
}

/// Refuse, before any work, an output that cannot be written or that would destroy a finished simulation.
void check_output(const SimulateOptions& o) {
  namespace fs = std::filesystem;
  const fs::path& out = o.output;
  if (out.empty()) throw InputError("simulate: no output path; pass one with -o/--output");
  std::error_code ec;
  if (fs::is_directory(out, ec))
    throw InputError("simulate: output '" + out.string() + "' is a directory; give a file name such as " +
                     (out / "sim.h5").string());
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(parent, ec))
    throw InputError("cannot write output '" + out.string() + "': directory '" + parent.string() +
                     "' does not exist; create it or choose another -o/--output");
  if (access(parent.c_str(), W_OK) != 0)
    throw InputError("cannot write output '" + out.string() + "': directory '" + parent.string() +
                     "' is not writable; choose another -o/--output");
  if (o.restart) {
    if (!fs::exists(out, ec))
      throw InputError("cannot restart: '" + out.string() + "' does not exist; run without --restart to start one");
    if (access(out.c_str(), W_OK) != 0) throw InputError("cannot restart: '" + out.string() + "' is not writable");
  } else if (fs::exists(out, ec) && !o.overwrite) {
    throw InputError("simulate: '" + out.string() +
                     "' already exists; a new run would replace it. Continue it "
                     "with --restart, replace it with --overwrite, or choose another -o/--output");
  }
}

/// Lengths and speeds of one scenario in simulation units.
struct SimGeometry {
  double d, r;             ///< sphere diameter and radius
  double half_w, punch_h;  ///< punch half-width (x) and height (y)
  double punch_t;          ///< punch thickness (z)
  double v_punch;          ///< punch speed
};

SimGeometry sim_geometry(const Scenario& s, const UnitSystem& u) {
  SimGeometry g;
  g.d = u.length(s.particles.diameter_mm), g.r = 0.5 * g.d;
  g.half_w = 0.5 * u.length(s.punch.width_mm), g.punch_h = u.length(s.punch.height_mm);
  g.punch_t = u.length(s.punch.thickness_mm);
  g.v_punch = u.speed(s.punch.speed_mm_s);
  return g;
}

/// What a run carries from step to step besides the World: the stepper's warm-start cache, the random
/// generator, the step reached, the free surface (y = 0 of the output) and the open sim.h5 once indenting.
struct RunState {
  Stepper stepper;
  std::mt19937_64 rng;
  long long step = 0;
  double surface_y = 0;
  std::optional<SimWriter> writer;
};

/// --restart: checks that options.output was written by this scenario (only punch.travel_mm may differ) with
/// n spheres, reopens it for writing from its last restart state, and restores the World and RunState.
void restore_restart(const Scenario& s, const SimulateOptions& options, const SimGeometry& g, std::size_t n,
                     World& world, RunState& rs) {
  const double r = g.r, half_w = g.half_w, punch_h = g.punch_h, punch_t = g.punch_t;
  std::optional<SimWriter>& writer = rs.writer;
  Stepper& stepper = rs.stepper;
  {
    const SimReader reader(options.output);
    if (!same_run_but_travel(reader.info().scenario_yaml, s.yaml))
      throw InputError("cannot restart '" + options.output.string() +
                       "': it was written with a different "
                       "scenario (only punch.travel_mm may change on a restart); restart with the scenario "
                       "stored in its /parameters/scenario attribute");
    if (reader.info().particle_count != n)
      throw InputError("cannot restart '" + options.output.string() + "': it holds " +
                       std::to_string(reader.info().particle_count) + " spheres, the scenario " + std::to_string(n));
  }
  // Validated (sizes, finiteness) before the file is opened for writing, which cuts it back.
  const RestartState checked = read_restart_state(options.output);
  if (checked.position.size() != 3 * n)
    throw InputError("cannot restart '" + options.output.string() + "': its /restart state holds " +
                     std::to_string(checked.position.size() / 3) + " spheres, the scenario " + std::to_string(n) +
                     "; run without --restart");
  RestartState st;
  writer.emplace(SimWriter::open_for_restart(options.output, st));
  writer->replace_scenario_yaml(s.yaml);  // a longer or shorter travel from here on
  for (const Vec3& p : unflatten(st.position)) world.add_sphere(p, r, 1.0, kBall);
  world.velocity = unflatten(st.velocity);
  world.angular_velocity = unflatten(st.angular_velocity);
  for (std::size_t i = 0; i < n; ++i)
    world.orientation[i] = {st.orientation[4 * i], st.orientation[4 * i + 1], st.orientation[4 * i + 2],
                            st.orientation[4 * i + 3]};
  world.time = st.time;
  world.punch = Punch{{st.punch_centre.at(0), st.punch_centre.at(1), st.punch_centre.at(2)},
                      {half_w, 0.5 * punch_h, 0.5 * punch_t},
                      {st.punch_velocity.at(0), st.punch_velocity.at(1), st.punch_velocity.at(2)},
                      kPunch};
  set_materials(world, s.materials);  // frames, and so restarts, exist only from the indentation on
  stepper.set_cache(ContactCache{st.cache_key, unflatten(st.cache_impulse), {}});
  std::istringstream in(st.rng_state);
  in >> rs.rng;
  rs.step = st.step;
  rs.surface_y = st.surface_y;
}

/// A fresh bed: n spheres packed at packing.target_fraction under the box (seeded from the run's generator),
/// the packing's statistics into summary.
void pack_bed(const Scenario& s, const UnitSystem& u, const SimGeometry& g, std::size_t n, const RunOptions& run,
              std::mt19937_64& rng, World& world, SimulateSummary& summary) {
  const double d = g.d, r = g.r;
  PackingParams pp;
  const double half_l = 0.5 * u.length(s.box.length_mm);
  pp.lower = {-half_l, 0, 0};
  pp.upper = {half_l, u.length(s.bed_height_mm(s.packing.target_fraction)), u.length(s.box.thickness_mm)};
  pp.count = n;
  pp.diameter = d;
  pp.seed = rng();
  pp.max_sweeps = s.packing.max_sweeps;
  const Packing packing = make_packing(pp, run);
  summary.packing_fraction = packing.packing_fraction;
  summary.coordination = packing.coordination;
  summary.q6 = packing.q6;
  for (const Vec3& p : packing.position) world.add_sphere(p, r, 1.0, kBall);
}

/// The stepper's parameters from the scenario's `time` and `solver` blocks.
StepParams step_params(const Scenario& s) {
  StepParams sp;
  sp.dt = s.time.step;
  sp.tolerance = s.solver.tolerance;
  sp.max_iterations = s.solver.max_iterations;
  sp.overlap_recovery = s.solver.overlap_recovery;
  sp.sweep_order = s.solver.sweep_order;
  sp.symmetric_sweeps = s.solver.symmetric;
  sp.relaxation = s.solver.relaxation;
  sp.parallel_solver = s.solver.partitioned;
  sp.solver_domains = s.solver.domains;

  return sp;
}

/// The output frame of the World at `at_step`: mm and mm/s, y from the free surface.
SimFrame frame_of(const World& world, const UnitSystem& u, double punch_h, double surface_y, long long at_step) {
  const std::size_t n = world.size();
  SimFrame f;
  f.step = at_step;
  f.time_s = u.time_s(world.time);
  f.punch_bottom_y_mm = u.length_mm(world.punch->centre.y - 0.5 * punch_h - surface_y);
  f.position_mm.reserve(3 * n);
  f.velocity_mm_s.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = world.position[i];
    const Vec3& v = world.velocity[i];
    f.position_mm.insert(f.position_mm.end(), {u.length_mm(p.x), u.length_mm(p.y - surface_y), u.length_mm(p.z)});
    f.velocity_mm_s.insert(f.velocity_mm_s.end(), {u.speed_mm_s(v.x), u.speed_mm_s(v.y), u.speed_mm_s(v.z)});
  }
  return f;
}

/// sim.h5's description of the run (scenario, units, the floor below the surface) for SimWriter::create.
std::pair<SimInfo, SimParameters> sim_description(const Scenario& s, const UnitSystem& u, const StepParams& sp,
                                                  double surface_y) {
  const std::size_t n = static_cast<std::size_t>(s.sphere_count());
  const long long settle = s.settle_steps();
  SimInfo info;
  info.particle_count = n;
  info.radius_mm.assign(n, 0.5 * s.particles.diameter_mm);
  info.box_length_mm = s.box.length_mm;
  info.box_height_mm = s.box.height_mm;
  info.box_thickness_mm = s.box.thickness_mm;
  info.punch_width_mm = s.punch.width_mm;
  info.punch_height_mm = s.punch.height_mm;
  info.punch_thickness_mm = s.punch.thickness_mm;
  info.punch_speed_mm_s = s.punch.speed_mm_s;
  info.friction = s.materials.ball_ball;
  info.scenario_yaml = s.yaml;
  SimParameters params;
  params.rescale = unit_rescale_name(s.units.rescale);
  params.length_per_mm = u.length_per_mm;
  params.time_per_s = u.time_per_s;
  params.gravity_sim = u.gravity;
  params.dt_sim = sp.dt;
  params.floor_y_mm = -u.length_mm(surface_y);
  params.output_every_steps = s.output.every_steps;
  params.settle_steps = settle;
  params.seed = s.run.seed;
  params.author = s.output.author;
  params.periodic_z = s.box.periodic_z;
  return {info, params};
}

/// The solver's log line of one step (sim.h5 /solver), after `step` steps; wall and CPU seconds of the step.
SolverRecord solver_record(long long step, const UnitSystem& u, const World& world, const StepStats& st, double wall,
                           double cpu) {
  return {step,
          u.time_s(world.time),
          st.iterations,
          st.residual,
          st.converged,
          static_cast<long long>(st.contacts),
          static_cast<long long>(st.active_contacts),
          u.length_mm(st.max_overlap),
          st.normal_impulse_sum,
          wall,
          cpu};
}

/// InputError when the step left spheres interpenetrating beyond kOverlapStopFraction of a diameter d (the time
/// step is too large); the frames written so far are flushed first and kept.
void stop_on_overlap(const StepStats& st, double d, long long step, double dt, std::optional<SimWriter>& writer) {
  if (st.max_overlap <= kOverlapStopFraction * d) return;
  if (writer) writer->flush();
  throw InputError("simulate: spheres interpenetrate by " + std::to_string(st.max_overlap / d) + " d at step " +
                   std::to_string(step) + " (bound " + std::to_string(kOverlapStopFraction) +
                   " d): the time step is too large; lower time.step (now " + std::to_string(dt) + ")" +
                   (writer ? "; the frames written so far are kept" : ""));
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// One step of the stepper, timed: its stats, and its solver log line (after `step` steps) into rec with the
/// step's wall seconds and process CPU seconds (every thread of the step).
StepStats timed_step(Stepper& stepper, World& world, const StepParams& sp, const RunOptions& run, const UnitSystem& u,
                     long long step, SolverRecord& rec) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const StepStats st = stepper.step(world, sp, run);
  const double wall = seconds_since(t0);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  rec = solver_record(step, u, world, st, wall, cpu);
  return st;
}

/// Start of indentation: the materials of the run, the free surface (y = 0 of the output) with the punch's
/// bottom face placed on it, and sim.h5 created.
void begin_indentation(const Scenario& s, const UnitSystem& u, const SimGeometry& g, const StepParams& sp,
                       const SimulateOptions& options, World& world, RunState& rs) {
  const double half_w = g.half_w, punch_h = g.punch_h, punch_t = g.punch_t, v_punch = g.v_punch;
  set_materials(world, s.materials);
  // The bottom face starts one step's travel above the highest sphere: a punch placed exactly on it would
  // overlap that sphere by v_p h/2 at the first mid-point, and overlaps are never pushed apart. The gap then
  // closes through the velocity condition. y = 0 is this starting face (v_p h ≈ 1e-3 d above the bed).
  rs.surface_y = free_surface_y(world, half_w, punch_t) + v_punch * sp.dt;
  world.punch = Punch{{0, rs.surface_y + 0.5 * punch_h, 0.5 * punch_t},
                      {half_w, 0.5 * punch_h, 0.5 * punch_t},
                      {0, -v_punch, 0},
                      kPunch};
  const auto [info, params] = sim_description(s, u, sp, rs.surface_y);
  rs.writer.emplace(SimWriter::create(options.output, info, params));
}

/// Writes the run's frames: the World at a step, the force on the punch over the last step and the restart state.
struct FrameOutput {
  const World& world;
  const UnitSystem& u;
  const SimGeometry& g;
  const SimulateOptions& options;
  RunState& rs;
  double dt;          ///< the step, simulation time
  double force_to_n;  ///< simulation force → N

  void write(long long at_step, const Vec3& punch_impulse) const {
    const SimFrame f = frame_of(world, u, g.punch_h, rs.surface_y, at_step);
    const double force[3] = {force_to_n * punch_impulse.x / dt, force_to_n * punch_impulse.y / dt,
                             force_to_n * punch_impulse.z / dt};  // N
    std::ostringstream rng;
    rng << rs.rng;
    rs.writer->write_frame(f, force, capture(world, rs.stepper, at_step, rs.surface_y, rng.str()));
    if (options.on_frame) options.on_frame(rs.writer->frame_count());
  }
};

/// The solver's log lines: kept back while the bed settles (sim.h5 is created when indentation begins), then
/// written in order.
struct SolverLog {
  std::vector<SolverRecord> pending;

  void add(std::optional<SimWriter>& writer, const SolverRecord& rec) {
    if (writer)
      writer->add_solver_record(rec);
    else
      pending.push_back(rec);
  }
  void flush(SimWriter& writer) {
    for (const auto& rec : pending) writer.add_solver_record(rec);
    pending.clear();
  }
};

/// Totals of the steps run, for the summary.
struct StepTotals {
  long long iterations = 0, steps = 0;
  double max_overlap = 0;  ///< simulation length

  void add(const StepStats& st) {
    iterations += st.iterations;
    ++steps;
    max_overlap = std::max(max_overlap, st.max_overlap);
  }
};

}  // namespace

SimulateSummary simulate(const Scenario& s, const SimulateOptions& options, const RunOptions& run) {
  const auto start = std::chrono::steady_clock::now();
  const UnitSystem u = s.unit_system();
  const SimGeometry g = sim_geometry(s, u);
  const long long settle = s.settle_steps(), total = settle + s.indentation_steps();
  // Masses: the World runs with density 1 (impulses of order 1 for the solver); forces are converted with the
  // scenario's density: 1 simulation mass unit = ρ · (1 simulation length)³.
  const double mass_kg = s.particles.density_kg_m3 * std::pow(1e-3 / u.length_per_mm, 3);
  const double force_to_n = mass_kg * (1e-3 / u.length_per_mm) * u.time_per_s * u.time_per_s;

  SimulateSummary summary;
  World world = make_empty_world(s, u);
  RunState rs{Stepper{}, std::mt19937_64(static_cast<std::uint64_t>(s.run.seed)), 0, 0, std::nullopt};
  const auto n = static_cast<std::size_t>(s.sphere_count());
  check_output(options);
  if (options.restart)
    restore_restart(s, options, g, n, world, rs);
  else
    pack_bed(s, u, g, n, run, rs.rng, world, summary);
  summary.particles = n;
  const StepParams sp = step_params(s);
  const FrameOutput output{world, u, g, options, rs, sp.dt, force_to_n};
  SolverLog log;
  StepTotals totals;
  Vec3 last_punch_impulse{};
  auto start_indentation = [&] {
    begin_indentation(s, u, g, sp, options, world, rs);
    log.flush(*rs.writer);
    output.write(rs.step, last_punch_impulse);
  };

  ProgressBar bar("simulate", static_cast<std::size_t>(total), !run.quiet);
  bar.set(static_cast<std::size_t>(rs.step));
  for (; rs.step < total; ++rs.step) {
    check_interrupted();
    const long long step = rs.step;
    if (step == settle && !world.punch) start_indentation();
    // The punch is kinematic: its velocity is the prescribed one at every step, whatever happened before.
    if (world.punch) world.punch->velocity = {0, -g.v_punch, 0};
    SolverRecord rec;
    const StepStats st = timed_step(rs.stepper, world, sp, run, u, step + 1, rec);
    totals.add(st);
    last_punch_impulse = world.punch ? obstacle_impulse(rs.stepper.problem(), ContactKind::sphere_punch, 0) : Vec3{};
    log.add(rs.writer, rec);
    if (step + 1 == settle && n > 0)
      summary.settled_coordination = 2.0 * static_cast<double>(st.active_contacts) / static_cast<double>(n);
    bar.set(static_cast<std::size_t>(step + 1));
    stop_on_overlap(st, g.d, step + 1, sp.dt, rs.writer);
    const long long done_indent = step + 1 - settle;
    if (rs.writer && done_indent > 0 && (done_indent % s.output.every_steps == 0 || step + 1 == total))
      output.write(step + 1, last_punch_impulse);
  }
  if (!rs.writer) start_indentation();  // nothing to indent (zero travel steps): still record the settled bed
  rs.writer->close();
  bar.finish();
  summary.steps = totals.steps;
  summary.frames = rs.writer->frame_count();
  summary.mean_iterations =
      totals.steps ? static_cast<double>(totals.iterations) / static_cast<double>(totals.steps) : 0;
  summary.max_overlap_mm = u.length_mm(totals.max_overlap);
  summary.wall_s = seconds_since(start);
  return summary;
}

}  // namespace grainflow::nscd
