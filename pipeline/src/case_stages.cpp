// SPDX-License-Identifier: MIT
#include "case_stages.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "grainflow/compare/report.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/sim_file.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "grainflow/nscd/simulate.hpp"
#include "grainflow/pipeline/sim_analyses.hpp"
#include "grainflow/render/render.hpp"
#include "track_stage.hpp"

namespace grainflow::pipeline::detail {
namespace fs = std::filesystem;

namespace {

/// The paper's camera: 60 µm per pixel (Sec. 2.1).
constexpr double kPaperPixelMm = 0.06;

class StageClock {
 public:
  StageClock(const std::string& label, const char* stage) : label_(label), stage_(stage) {
    std::printf("%s %s ...\n", label_.c_str(), stage_);
    std::fflush(stdout);
  }
  void done(const std::string& what) const {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::printf("%s %s: %s (%.0f s)\n", label_.c_str(), stage_, what.c_str(), s);
    std::fflush(stdout);
  }

 private:
  std::string label_;
  const char* stage_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

void skipped(const std::string& label, const char* stage, const std::string& why, CaseRun& run) {
  std::printf("%s %s: %s, skipped\n", label.c_str(), stage, why.c_str());
  std::fflush(stdout);
  ++run.skipped;
}

/// The camera of the study: the paper's pixel size; the bed's full width (at most 8 D, the paper's 120 mm for
/// its 35 mm punch is 6.9 D), from 2 mm above the punch face (the pile-up) to 2 mm below the zone's candidate
/// depth of 2 D; punch frame, as the paper's processed images. A periodic slab has no glass: its mid-plane
/// is imaged instead (one d thick, as the glass layer). The study sets every key of the scenario's `camera`
/// block but the slab's for a glass view, so that all cases are imaged alike; one image per sim.h5 frame.
render::RenderParams study_camera(const nscd::Scenario& s) {
  render::RenderParams p;
  p.camera = s.camera;
  const double D = 0.5 * s.punch.width_mm;
  p.camera.pixel_size_mm = kPaperPixelMm;
  p.camera.field_of_view_mm = {std::min(s.box.length_mm, 8.0 * D), 2.0 * D + 4.0};
  p.camera.center_mm = {0.0, -D};
  p.camera.frame = CameraFrame::punch;
  p.camera.fps = 0.0;
  p.camera.view = CameraView::glass;
  if (s.box.periodic_z) {
    p.camera.view = CameraView::slab;
    p.camera.slab_center_mm = 0.5 * s.box.thickness_mm;  // the mid-plane
    p.camera.slab_thickness_mm = s.particles.diameter_mm;
  }
  p.sensor.noise_sigma = 0.015;  // as the demo and the θ loop: a real camera's noise
  p.look.vignetting = 0.15;
  p.seed = s.run.seed;
  return p;
}

std::size_t count_frames(const fs::path& frames_dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(frames_dir, ec))
    if (e.is_regular_file()) ++n;
  return n;
}

void simulate_stage(const CasePaths& p, const nscd::Scenario& s, const std::string& label, const RunOptions& o,
                    CaseRun& run) {
  const SimProgress sp = sim_progress(p.sim_h5(), s);
  char what[200];
  if (sp.complete) {
    std::snprintf(what, sizeof what, "sim.h5 complete (%lld frames, punch at %.3f of %.3f mm)", sp.frames,
                  sp.penetration_mm, s.punch.travel_mm);
    return skipped(label, "simulate", what, run);
  }
  const StageClock clock(label, sp.exists ? "simulate (continuing sim.h5)" : "simulate");
  nscd::SimulateOptions so;
  so.output = p.sim_h5();
  so.restart = sp.exists;
  RunOptions run_options = o;
  if (run_options.threads == 0) run_options.threads = s.run.threads;  // as `grainflow simulate`: --threads wins
  const nscd::SimulateSummary r = nscd::simulate(s, so, run_options);
  run.simulated = true;
  std::snprintf(what, sizeof what, "%zu spheres, %lld steps, %lld frames, %.1f sweeps per step", r.particles, r.steps,
                r.frames, r.mean_iterations);
  clock.done(what);
  if (!sim_progress(p.sim_h5(), s).complete)
    throw InputError("'" + p.sim_h5().string() + "' is still incomplete after the simulation; see its log");
}

void camera_stages(const CasePaths& p, const nscd::Scenario& s, const std::string& label, const RunOptions& o,
                   CaseRun& run) {
  std::error_code ec;
  // render_frames writes the run directory atomically: if run.yaml is there, every frame is.
  if (fs::exists(p.rendered() / "run.yaml", ec)) {
    skipped(label, "render", "rendered/ complete", run);
  } else {
    const StageClock clock(label, "render");
    const render::RenderSummary r = render::render_frames(p.sim_h5(), study_camera(s), p.rendered(), o);
    char what[160];
    std::snprintf(what, sizeof what, "%zu frames at %.3f mm/px, %.0f visible spheres per frame", r.frames,
                  kPaperPixelMm, r.mean_visible_spheres);
    clock.done(what);
  }
  if (fs::exists(p.tracks(), ec)) {
    skipped(label, "track", "tracks.h5 present", run);
  } else {
    const StageClock clock(label, "track");
    const auto summary = track_frames_into(p.rendered() / "frames", p.rendered() / "track.yaml", p.tracks(),
                                           count_frames(p.rendered() / "frames"), o);
    clock.done(summary.line());
  }
  if (fs::exists(p.fields(), ec)) {
    skipped(label, "kinematics", "fields.h5 present", run);
  } else {
    const StageClock clock(label, "kinematics");
    // compare's side kinematics: block geometry from render's run.yaml, the default `stagnation` block (flank).
    compare::CompareParams cp;
    cp.ball_diameter_mm = s.particles.diameter_mm;
    const compare::Side side = compare::load_side(p.rendered(), label);
    const kinematics::Fields f = compare::side_kinematics(side, cp, s.punch.width_mm, o);
    kinematics::write_fields_h5(f, p.fields());
    std::string what = kinematics::summary_line(f);
    for (const std::string& w : f.warnings) what += "\n    warning: " + w;
    clock.done(what);
  }
}

}  // namespace

SimProgress sim_progress(const fs::path& sim_h5, const nscd::Scenario& s) {
  SimProgress p;
  std::error_code ec;
  if (!fs::exists(sim_h5, ec)) return p;
  p.exists = true;
  try {
    const SimReader reader(sim_h5);
    p.frames = static_cast<long long>(reader.frame_count());
    if (p.frames == 0) return p;
    p.penetration_mm = -reader.frame(reader.frame_count() - 1).punch_bottom_y_mm;
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (is a simulation still writing it? Wait for it to end; if it was " +
                     "killed before its first frame, delete it)");
  }
  // The run ends after ceil(travel / (v_p h)) steps: the last frame is at or past travel_mm (to rounding).
  p.complete = p.penetration_mm >= s.punch.travel_mm - 1e-6;
  return p;
}

CaseRun run_case_stages(const CasePaths& p, const nscd::Scenario& s, const std::string& label, const RunOptions& o) {
  CaseRun run;
  simulate_stage(p, s, label, o, run);
  camera_stages(p, s, label, o, run);
  std::error_code ec;
  if (fs::exists(p.sim_analyses(), ec)) {
    skipped(label, "3D analyses", "sim_analyses.json present", run);
  } else {
    const StageClock clock(label, "3D analyses");
    const SimAnalyses a = analyse_sim(p.sim_h5());
    write_sim_analyses(a, p.sim_analyses());
    char what[200];
    std::snprintf(what, sizeof what, "v⊥ peak %.4f v_p at z = %.2f mm, floor |v| %.4f v_p, pile-up %.2f mm",
                  a.v_perp.peak_over_vp, a.v_perp.peak_z_mm, a.floor.mean_speed_over_vp, a.surface.pileup_mm);
    clock.done(what);
  }
  return run;
}

}  // namespace grainflow::pipeline::detail
