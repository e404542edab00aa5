// SPDX-License-Identifier: MIT
#include "grainflow/nscd/scenario.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "grainflow/core/errors.hpp"

namespace grainflow::nscd {
namespace {

// A random packing of monodisperse spheres cannot exceed random close packing (≈ 0.64).
constexpr double kMaxRandomFraction = 0.64;

double sphere_volume_mm3(double d_mm) { return std::numbers::pi * d_mm * d_mm * d_mm / 6.0; }

void positive(ConfigBlock& b, const char* key, double v, const char* what) {
  if (!(v > 0) || !std::isfinite(v)) b.fail(key, std::string("must be > 0 (") + what + ")");
}

/// Block `box`: the container, mm.
void read_box(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("box");
  b.get("length_mm", s.box.length_mm, 1e-3, 1e5)
      .get("height_mm", s.box.height_mm, 1e-3, 1e5)
      .get("thickness_mm", s.box.thickness_mm, 1e-3, 1e5);
  b.get("periodic_z", s.box.periodic_z);
  positive(b, "length_mm", s.box.length_mm, "box length along x, mm");
  positive(b, "height_mm", s.box.height_mm, "box height along y, mm");
  positive(b, "thickness_mm", s.box.thickness_mm, "box thickness along z, mm");
  b.finish();
}

/// Block `particles` (after `box`: the spheres must fit and stay below random close packing).
void read_particles(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("particles");
  b.get("diameter_mm", s.particles.diameter_mm, 1e-3, 1000)
      .get("count", s.particles.count, 0, 5e7)
      .get("packing_fraction", s.particles.packing_fraction, 0, 0.64)
      .get("density_kg_m3", s.particles.density_kg_m3, 1e-3, 1e5);
  positive(b, "diameter_mm", s.particles.diameter_mm, "sphere diameter, mm");
  positive(b, "density_kg_m3", s.particles.density_kg_m3, "kg/m³; steel is 7850");
  if (s.particles.count < 0) b.fail("count", "must be >= 0 (0 = derive it from packing_fraction)");
  if (!(s.particles.packing_fraction >= 0) || s.particles.packing_fraction > kMaxRandomFraction)
    b.fail("packing_fraction", "must be in (0, 0.64] (random close packing is 0.64), or 0 to use count");
  if ((s.particles.count > 0) == (s.particles.packing_fraction > 0))
    b.fail("count", "give exactly one of 'count' and 'packing_fraction'");
  const double d = s.particles.diameter_mm;
  if (d > s.box.thickness_mm || d > s.box.length_mm || d > s.box.height_mm)
    b.fail("diameter_mm", "a sphere of " + std::to_string(d) + " mm does not fit in the box; make the box larger");
  if (s.particles.count > 0) {
    const double fraction =
        s.particles.count * sphere_volume_mm3(d) / (s.box.length_mm * s.box.height_mm * s.box.thickness_mm);
    if (fraction > kMaxRandomFraction)
      b.fail("count", std::to_string(s.particles.count) + " spheres of d = " + std::to_string(d) +
                          " mm fill the box to a solid fraction of " + std::to_string(fraction) +
                          ", above random close packing (0.64); lower count or enlarge the box");
  }
  b.finish();
}

/// Block `punch` (after `box`: it must fit in the box).
void read_punch(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("punch");
  b.get("width_mm", s.punch.width_mm, 1e-3, 1e5)
      .get("height_mm", s.punch.height_mm, 1e-3, 1e5)
      .get("thickness_mm", s.punch.thickness_mm, 1e-3, 1e5)
      .get("speed_mm_s", s.punch.speed_mm_s, 1e-6, 1e4)
      .get("travel_mm", s.punch.travel_mm, 0, 1e5);
  positive(b, "width_mm", s.punch.width_mm, "punch width 2D along x, mm");
  positive(b, "height_mm", s.punch.height_mm, "punch height Lp along y, mm");
  positive(b, "thickness_mm", s.punch.thickness_mm, "punch thickness Tp along z, mm");
  positive(b, "speed_mm_s", s.punch.speed_mm_s, "punch speed, mm/s");
  positive(b, "travel_mm", s.punch.travel_mm, "penetration depth, mm");
  if (s.punch.width_mm >= s.box.length_mm)
    b.fail("width_mm", "the punch (" + std::to_string(s.punch.width_mm) + " mm) must be narrower than the box (" +
                           std::to_string(s.box.length_mm) + " mm)");
  if (s.box.periodic_z && s.punch.thickness_mm != s.box.thickness_mm)
    b.fail("thickness_mm",
           "with box.periodic_z the punch must span the whole period: set it to the box "
           "thickness (" +
               std::to_string(s.box.thickness_mm) + " mm)");
  if (s.punch.thickness_mm > s.box.thickness_mm)
    b.fail("thickness_mm", "the punch is thicker than the box (" + std::to_string(s.box.thickness_mm) +
                               " mm); it must fit between the glass and the back wall");
  if (s.punch.travel_mm >= s.box.height_mm)
    b.fail("travel_mm", "the punch would hit the floor; penetration must be less than the box height");
  b.finish();
}

/// Block `materials`: friction μ and rolling resistance per pair.
void read_materials(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("materials");
  b.get("ball_ball", s.materials.ball_ball, 0, 100)
      .get("ball_punch", s.materials.ball_punch, 0, 100)
      .get("ball_wall", s.materials.ball_wall, 0, 100);
  b.get("ball_glass", s.materials.ball_glass).get("rolling", s.materials.rolling, 0, 100);
  b.get("punch_rolling", s.materials.punch_rolling);
  if (std::isnan(s.materials.punch_rolling) || std::isinf(s.materials.punch_rolling))
    b.fail("punch_rolling", "must be a number: >= 0 for the ball–punch pair, or negative for `rolling`'s");
  if (std::isnan(s.materials.ball_glass))
    b.fail("ball_glass", "must be a number: >= 0 for the glass and back wall, or negative for ball_wall's");
  if (!(s.materials.rolling >= 0) || !std::isfinite(s.materials.rolling))
    b.fail("rolling", "rolling-resistance coefficient must be >= 0 (0 = free rolling; 0.01–0.1 is typical)");
  for (auto [key, v] : {std::pair{"ball_ball", s.materials.ball_ball}, std::pair{"ball_punch", s.materials.ball_punch},
                        std::pair{"ball_wall", s.materials.ball_wall}})
    if (!(v >= 0) || !std::isfinite(v)) b.fail(key, "friction coefficient μ must be >= 0 (paper: 0.4)");
  b.finish();
}

/// Block `gravity`, m/s².
void read_gravity(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("gravity");
  b.get("g_m_s2", s.gravity.g_m_s2, 0, 1e4);
  if (!(s.gravity.g_m_s2 >= 0) || !std::isfinite(s.gravity.g_m_s2)) b.fail("g_m_s2", "must be >= 0 (m/s²)");
  b.finish();
}

/// Block `units`.
void read_units(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("units");
  b.get_enum("rescale", s.units.rescale, {{"paper", UnitRescale::paper}, {"none", UnitRescale::none}});
  b.finish();
}

/// Block `time`: the step and the settling time, simulation units.
void read_time(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("time");
  b.get("step", s.time.step, 1e-9, 1e3).get("settle_time", s.time.settle_time, 0, 1e6);
  positive(b, "step", s.time.step, "time step in simulation units; paper: 1e-3");
  if (!(s.time.settle_time >= 0)) b.fail("settle_time", "must be >= 0 (simulation time units)");
  b.finish();
}

/// Block `solver`: the contact solver's tolerances and sweeps.
void read_solver(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("solver");
  b.get("tolerance", s.solver.tolerance, 1e-15, 1)
      .get("max_iterations", s.solver.max_iterations, 1, 1e6)
      .get("overlap_recovery", s.solver.overlap_recovery, 0, 1)
      .get_enum("sweep_order", s.solver.sweep_order, {{"key", SweepOrder::key}, {"height", SweepOrder::height}})
      .get("symmetric", s.solver.symmetric)
      .get("relaxation", s.solver.relaxation, 0, 2)
      .get("partitioned", s.solver.partitioned)
      .get("domains", s.solver.domains, 2, 4096);
  if (!(s.solver.relaxation > 0 && s.solver.relaxation < 2))
    b.fail("relaxation", "must be in (0, 2): over-relaxation of the normal impulses (1 = plain Gauss–Seidel)");
  if (!(s.solver.overlap_recovery >= 0) || s.solver.overlap_recovery >= 1)
    b.fail("overlap_recovery", "must be in [0, 1): the fraction of an overlap removed per step (try 0.1)");
  positive(b, "tolerance", s.solver.tolerance, "relative impulse change, e.g. 1e-4");
  if (s.solver.max_iterations < 1) b.fail("max_iterations", "must be >= 1");
  b.finish();
}

/// Block `packing`: the random packing before settling.
void read_packing(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("packing");
  b.get("target_fraction", s.packing.target_fraction, 0.3, 0.63).get("max_sweeps", s.packing.max_sweeps, 1, 1e7);
  b.get("settle_friction", s.packing.settle_friction, -1, 100);
  if (std::isnan(s.packing.settle_friction))
    b.fail("settle_friction", "must be a number: >= 0 for the settling friction, or negative for the materials' own");
  if (!(s.packing.target_fraction > 0.3) || s.packing.target_fraction > 0.63)
    b.fail("target_fraction", "must be in (0.3, 0.63]; overlap removal jams above ~0.63");
  if (s.packing.max_sweeps < 1) b.fail("max_sweeps", "must be >= 1");
  b.finish();
}

/// Block `output`.
void read_output(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("output");
  b.get("every_steps", s.output.every_steps, 1, 1e9).get("author", s.output.author);
  if (s.output.every_steps < 1) b.fail("every_steps", "must be >= 1 (write a frame every k steps)");
  b.finish();
}

/// Block `run`: seed and threads.
void read_run(const ConfigDocument& doc, Scenario& s) {
  auto b = doc.block("run");
  b.get("seed", s.run.seed, -9e18, 9e18).get("threads", s.run.threads, 0, 1024);
  if (s.run.threads < 0) b.fail("threads", "must be >= 0 (0 = all cores)");
  b.finish();
}

/// ConfigError when the packed bed does not fit under the box's top, or the settling or the indentation
/// would take more than 1e9 steps (checked before anyone converts them to step counts).
void check_scenario_extent(const Scenario& s) {
  if (s.bed_height_mm(s.packing.target_fraction) > s.box.height_mm)
    throw ConfigError(s.source + ": particles: " + std::to_string(s.sphere_count()) +
                      " spheres packed at packing.target_fraction = " + std::to_string(s.packing.target_fraction) +
                      " need a bed of " + std::to_string(s.bed_height_mm(s.packing.target_fraction)) +
                      " mm, higher than box.height_mm; use fewer spheres or raise box.height_mm");
  // A speed of 1e-6 mm/s over 1e5 mm is 1e11 s of travel.
  {
    const UnitSystem u = s.unit_system();
    const double settle = s.time.settle_time / s.time.step;
    const double indent = u.time(s.punch.travel_mm / s.punch.speed_mm_s) / s.time.step;
    constexpr double kMaxSteps = 1e9;
    if (!(settle <= kMaxSteps))
      throw ConfigError(s.source + ": time.settle_time / time.step = " + std::to_string(settle) + " steps, more than " +
                        "1e9; raise time.step or shorten time.settle_time");
    if (!(indent <= kMaxSteps))
      throw ConfigError(s.source + ": punch.travel_mm / punch.speed_mm_s is " + std::to_string(indent) +
                        " time steps, more than 1e9; raise punch.speed_mm_s or time.step, or lower punch.travel_mm");
  }
}

}  // namespace

const std::vector<std::string>& scenario_blocks() {
  static const std::vector<std::string> blocks = {"box",  "punch",  "particles", "materials", "gravity", "units",
                                                  "time", "solver", "packing",   "output",    "camera",  "run"};
  return blocks;
}

Scenario read_scenario(const ConfigDocument& doc) {
  doc.allow_blocks({"box", "punch", "particles", "materials", "gravity", "units", "time", "solver", "packing", "output",
                    "camera", "run"});
  Scenario s;
  s.source = doc.source_name();
  read_box(doc, s);
  read_particles(doc, s);
  read_punch(doc, s);
  read_materials(doc, s);
  read_gravity(doc, s);
  read_units(doc, s);
  read_time(doc, s);
  read_solver(doc, s);
  read_packing(doc, s);
  read_output(doc, s);
  read_camera_spec(doc, s.camera, CameraRate::recording_only);  // core/params.hpp: render reads it too
  read_run(doc, s);
  check_scenario_extent(s);
  s.yaml = doc.effective_yaml();
  return s;
}

Scenario load_scenario(const std::filesystem::path& path) { return read_scenario(ConfigDocument::load_file(path)); }

Scenario scenario_from_string(const std::string& yaml, const std::string& source_name) {
  return read_scenario(ConfigDocument::from_string(yaml, source_name));
}

const char* unit_rescale_name(UnitRescale rescale) { return rescale == UnitRescale::paper ? "paper" : "none"; }

UnitSystem Scenario::unit_system() const {
  UnitSystem u;
  if (units.rescale == UnitRescale::paper) {
    u.length_per_mm = kPaperLengthPerMetre * 1e-3;
    u.time_per_s = kPaperTimePerSecond;
    u.gravity = kPaperGravity;
  } else {
    u.length_per_mm = 1.0;
    u.time_per_s = 1.0;
    u.gravity = gravity.g_m_s2 * 1e3;
  }
  return u;
}

bool same_run_but_travel(const std::string& a, const std::string& b) {
  // Effective YAML comes from one emitter in block style, one key per line, and `travel_mm` is a key of the
  // punch block only: without that line, equal texts are equal runs. `author` (output block) names who ran it,
  // not the physics, and files from before the key have no such line: it is left out of the comparison too.
  auto without_travel = [](const std::string& text) {
    std::istringstream in(text);
    std::string line, out;
    while (std::getline(in, line)) {
      const std::size_t key = line.find_first_not_of(' ');
      if (key != std::string::npos &&
          (line.compare(key, 10, "travel_mm:") == 0 || line.compare(key, 7, "author:") == 0))
        continue;
      out += line + "\n";
    }
    return out;
  };
  return a == b || without_travel(a) == without_travel(b);
}

long Scenario::sphere_count() const {
  if (particles.count > 0) return particles.count;
  const double v = sphere_volume_mm3(particles.diameter_mm);
  return std::lround(particles.packing_fraction * box.length_mm * box.height_mm * box.thickness_mm / v);
}

double Scenario::bed_height_mm(double fraction) const {
  GF_ASSERT(fraction > 0);
  return sphere_count() * sphere_volume_mm3(particles.diameter_mm) / (fraction * box.length_mm * box.thickness_mm);
}

long Scenario::indentation_steps() const {
  const UnitSystem u = unit_system();
  const double duration = u.time(punch.travel_mm / punch.speed_mm_s);
  return static_cast<long>(std::ceil(duration / time.step - 1e-9));
}

long Scenario::settle_steps() const { return static_cast<long>(std::ceil(time.settle_time / time.step - 1e-9)); }

}  // namespace grainflow::nscd
