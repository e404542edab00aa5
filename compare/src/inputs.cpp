// SPDX-License-Identifier: MIT
// The `compare` config block and the loading of one side (run directory or tracks.h5 + run.yaml).
#include <cmath>

#include "grainflow/compare/report.hpp"
#include "grainflow/core/errors.hpp"

namespace grainflow::compare {
namespace fs = std::filesystem;

CompareParams read_compare_params(const ConfigDocument& doc) {
  CompareParams p;
  ConfigBlock b = doc.block("compare");
  b.get("grid_mm", p.grid_mm, 1e-3, 1000)
      .get("min_particles_per_frame", p.min_particles_per_frame, 1e-6, 10)
      .get("streak_frames", p.streak_frames, 1, 1e5)
      .get("ball_diameter_mm", p.ball_diameter_mm, 1e-3, 1000)
      .get("punch_width_mm", p.punch_width_mm, 0, 1e5)
      .get("friction", p.friction, 0, 100);
  if (!(p.grid_mm > 0.0)) b.fail("grid_mm", "must be > 0 (1.0 = one ball diameter is a good start)");
  if (!(p.min_particles_per_frame > 0 && p.min_particles_per_frame <= 10))
    b.fail("min_particles_per_frame", "must be in (0, 10] (mean particles per frame in a grid cell; default 0.5)");
  if (p.streak_frames < 1) b.fail("streak_frames", "must be ≥ 1 (the paper stacks 100 frames)");
  if (!(p.ball_diameter_mm > 0.0)) b.fail("ball_diameter_mm", "must be > 0");
  if (p.punch_width_mm < 0.0) b.fail("punch_width_mm", "must be ≥ 0 (0 = take it from run.yaml)");
  if (p.friction < 0.0) b.fail("friction", "must be ≥ 0 (0 = take it from the simulation's run.yaml)");
  b.finish();
  p.stagnation = kinematics::read_stagnation_params(doc);
  p.foreign_given = doc.has_block("foreign");
  if (p.foreign_given) p.foreign = read_foreign_sim_params(doc);
  p.effective_yaml = doc.effective_yaml();
  return p;
}

namespace {

/// Where a side's tracks.h5 and run.yaml are: in the run directory `run`, or `run` is the tracks file with
/// run.yaml beside it. A run directory's frames/ becomes the side's frames_dir.
struct RunFiles {
  fs::path tracks, yaml;
};

RunFiles locate_run_files(const fs::path& run, Side& side) {
  std::error_code ec;
  RunFiles f;
  if (fs::is_directory(run, ec)) {
    f.tracks = run / "tracks.h5";
    f.yaml = run / "run.yaml";
    if (!fs::exists(f.tracks, ec))
      throw InputError("run directory '" + run.string() + "' has no tracks.h5; run `grainflow track` into it (" +
                       f.tracks.string() + ") or pass the tracks file itself");
    if (fs::is_directory(run / "frames", ec)) side.frames_dir = run / "frames";
  } else if (fs::exists(run, ec)) {
    f.tracks = run;
    f.yaml = run.parent_path() / "run.yaml";
  } else {
    throw InputError("'" + run.string() +
                     "' does not exist; pass a run directory (tracks.h5, run.yaml, frames/) "
                     "or a tracks.h5 file");
  }
  if (!fs::exists(f.yaml, ec))
    throw InputError("'" + f.yaml.string() +
                     "' is missing: it says where the punch is in the images (block `run` "
                     "with origin_x_px, origin_y_px); see docs/compare.md");
  return f;
}

/// Refuses tracks a comparison cannot use (none, no velocities, no scale, no punch speed), naming `path`.
void check_comparable_tracks(const TrackTable& t, const fs::path& path) {
  if (t.rows() == 0)
    throw InputError("'" + path.string() +
                     "' has no tracked particles (empty /tracks); check the tracking "
                     "parameters (minmass, diameter_px) of that run");
  std::size_t with_velocity = 0;
  for (std::size_t r = 0; r < t.rows(); ++r)
    if (!std::isnan(t.u[r]) && !std::isnan(t.v[r])) ++with_velocity;
  if (with_velocity == 0)
    throw InputError("'" + path.string() +
                     "' has no velocities (u, v are NaN in every row); link the tracks "
                     "with a frame_span shorter than the sequence");
  if (!(t.fps > 0.0) || !(t.pixel_size_mm > 0.0))
    throw InputError("'" + path.string() + "' has no valid fps or pixel_size_mm attribute");
  if (!(std::abs(t.punch_speed_mm_s) > 0.0))
    throw InputError("'" + path.string() +
                     "' has punch_speed_mm_s = 0; the comparison works in the punch frame "
                     "and in units of v_p: set punch.speed_mm_s when tracking");
}

/// run.yaml's block `run` into `side`: label, punch origin in the images, geometry, and the frames and sim.h5
/// it points at (relative to run.yaml's directory).
void read_run_yaml(const RunFiles& files, Side& side) {
  std::error_code ec;
  ConfigDocument doc = ConfigDocument::load_file(files.yaml);
  doc.allow_blocks({"run"});
  ConfigBlock b = doc.block("run");
  double pixel_size_mm = side.tracks.pixel_size_mm, fps = side.tracks.fps, speed = side.tracks.punch_speed_mm_s;
  double origin_x = std::nan(""), origin_y = std::nan("");
  std::string frames, sim_h5;
  b.get("label", side.label)
      .get("origin_x_px", origin_x, -1e7, 1e7)
      .get("origin_y_px", origin_y, -1e7, 1e7)
      .get("start_penetration_mm", side.view.start_penetration_mm, -1e5, 1e5)
      .get("punch_width_mm", side.punch_width_mm, 0, 1e5)
      .get("friction", side.friction, 0, 100)
      .get("pixel_size_mm", pixel_size_mm, 0, 1000)
      .get("fps", fps, 0, 1e7)
      .get("punch_speed_mm_s", speed, 0, 1e4)
      .get("frames", frames)
      .get("sim_h5", sim_h5);
  if (std::isnan(origin_x) || std::isnan(origin_y))
    b.fail("origin_x_px",
           "origin_x_px and origin_y_px are required: the image pixel of the midpoint of the punch's "
           "bottom face in the punch-frame images");
  b.finish();
  // run.yaml restates the scale for the reader; a disagreement with the tracks means the two were mixed up.
  if (std::abs(pixel_size_mm - side.tracks.pixel_size_mm) > 1e-9 * pixel_size_mm)
    b.fail("pixel_size_mm", "disagrees with the pixel_size_mm of '" + files.tracks.string() + "'");
  if (!frames.empty()) {
    // Relative to the run.yaml's directory; the frames may live elsewhere (e.g. data_samples/).
    const fs::path dir = fs::path(frames).is_absolute() ? fs::path(frames) : files.yaml.parent_path() / frames;
    if (!fs::is_directory(dir, ec)) b.fail("frames", "'" + dir.string() + "' is not a directory of frames");
    side.frames_dir = dir;
  }
  if (!sim_h5.empty()) {
    const fs::path file = fs::path(sim_h5).is_absolute() ? fs::path(sim_h5) : files.yaml.parent_path() / sim_h5;
    if (!fs::is_regular_file(file, ec))
      b.fail("sim_h5", "'" + file.string() + "' does not exist (remove the key or point it at the run's sim.h5)");
    side.sim_h5 = file;
  }
  side.view.origin_x_px = origin_x;
  side.view.origin_y_px = origin_y;
}

}  // namespace

Side load_side(const fs::path& run, const std::string& default_label) {
  Side side;
  side.label = default_label;
  side.source = run;
  const RunFiles files = locate_run_files(run, side);
  side.tracks = read_tracks_h5(files.tracks);
  check_comparable_tracks(side.tracks, files.tracks);
  read_run_yaml(files, side);
  return side;
}

Side side_from_simulation(const SimFrames& sim, const fs::path& source, const std::string& label) {
  const SimInfo& info = sim.info();
  const std::size_t nf = sim.frame_count();
  if (nf < 2)
    throw InputError("'" + source.string() + "' has " + std::to_string(nf) + " frames; a comparison needs two");
  double d = 0;
  for (double r : info.radius_mm) d += 2 * r / static_cast<double>(info.radius_mm.size());
  const SimFrame first = sim.frame(0), last = sim.frame(nf - 1);
  const double dt = (last.time_s - first.time_s) / static_cast<double>(nf - 1);
  if (!(dt > 0)) throw InputError("'" + source.string() + "': the frames' times do not increase");
  Side side;
  side.label = label;
  side.source = source;
  side.sim_h5 = source;
  side.punch_width_mm = info.punch_width_mm;
  side.friction = info.friction;
  TrackTable& t = side.tracks;
  t.pixel_size_mm = kSimulationViewPixelMm;
  t.fps = 1.0 / dt;
  t.punch_speed_mm_s = info.punch_speed_mm_s;
  // The view's origin (the punch's bottom-face midpoint) sits at a fixed pixel; the material moves through it.
  const double px = kSimulationViewPixelMm, x0_px = 0.5 * info.box_length_mm / px, y0_px = info.box_height_mm / px;
  // The punch's mean velocity (y up): velocities go into the punch frame, as a camera riding with it sees them.
  const double punch_v = (last.punch_bottom_y_mm - first.punch_bottom_y_mm) / (last.time_s - first.time_s);
  for (std::size_t k = 0; k < nf; ++k) {
    const SimFrame f = k == 0 ? first : sim.frame(k);
    for (std::size_t i = 0; i < info.particle_count; ++i) {
      if (f.position_mm[3 * i + 2] >= d) continue;
      t.push_back(static_cast<long long>(k), static_cast<long long>(i), x0_px + f.position_mm[3 * i] / px,
                  y0_px - (f.position_mm[3 * i + 1] - f.punch_bottom_y_mm) / px);
      t.u.back() = f.velocity_mm_s[3 * i] * dt / px;
      t.v.back() = -(f.velocity_mm_s[3 * i + 1] - punch_v) * dt / px;
    }
  }
  if (t.rows() == 0)
    throw InputError("'" + source.string() +
                     "' has no sphere within one diameter of the glass (z < d); check "
                     "foreign.origin_mm (z = 0 must be a face of the box)");
  side.view.origin_x_px = x0_px;
  side.view.origin_y_px = y0_px;
  side.view.start_penetration_mm = 0.0 - first.punch_bottom_y_mm + 0.0;  // + 0.0: no "-0"
  return side;
}

}  // namespace grainflow::compare
