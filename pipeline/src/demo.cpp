// SPDX-License-Identifier: MIT
#include "grainflow/pipeline/demo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "grainflow/nscd/scenario.hpp"
#include "grainflow/nscd/simulate.hpp"
#include "grainflow/pipeline/run_side.hpp"
#include "grainflow/render/render.hpp"
#include "grainflow/tracking/track.hpp"
#include "track_stage.hpp"

namespace grainflow::pipeline {
namespace fs = std::filesystem;
using render::SyntheticRun;
using render::SyntheticRunParams;

SyntheticRunParams experiment_sample_params() {
  SyntheticRunParams p;
  p.flow.punch_width_mm = 15.0;  // data_samples/scenarios/quick.yaml
  p.flow.wedge_angle_deg = std::atan(0.4) * 180.0 / M_PI;
  // A shear band 2 d wide around the wedge. Under a 15 d punch the wedge holds only ~17 balls, so any reading of
  // θ resolves it to about ±1.5°; a transition of 4 d (half of D) adds +1–2° of slow material on top.
  p.flow.transition_mm = 2.0;
  p.flow.punch_speed_mm_s = 0.2;  // a paper speed; 1 px of travel per frame at 2 fps
  p.pixel_size_mm = 0.1;
  p.fps = 2.0;
  p.width_px = 540;  // 54 × 24 mm, the small scenario's field of view
  p.height_px = 240;
  p.frames = 30;
  // Camera centre at (0, −10) mm in the punch frame, as the small scenario's camera.
  p.view.origin_x_px = 0.5 * (p.width_px - 1);
  p.view.origin_y_px = 0.5 * (p.height_px - 1) - 10.0 / p.pixel_size_mm;
  p.sensor.noise_sigma = 0.015;
  p.look.vignetting = 0.15;
  p.seed = 2015;
  return p;
}

void write_experiment_sample(const fs::path& dir, const RunOptions& options) {
  const SyntheticRunParams p = experiment_sample_params();
  SyntheticRun run = synthesize_run(p, true, options);
  run.tracks = TrackTable{};  // frames only: the sample is what a camera gives, the tracker finds the rest
  write_run_directory(run, p, "experiment sample (analytic flow, synthetic frames)", dir);
}

namespace {

// The demo's one stagnation definition, given to the kinematics stage of both sides and to the comparison:
// windows of 0.5 mm of punch travel (5 frames of the experiment sample), θ points averaging two windows as the
// paper averaged ten.
constexpr const char* kDemoStagnation = "stagnation: { window_mm: 0.5, windows: 2 }\n";

void stage(int k, const char* what) {
  std::printf("[%d/5] %s\n", k, what);
  std::fflush(stdout);
}

// Track `frames` with `track_yaml` into run_dir/tracks.h5, then kinematics into run_dir/fields.h5.
void track_and_analyse(const fs::path& frames, const fs::path& track_yaml, const fs::path& run_dir,
                       std::size_t frame_count, const RunOptions& options) {
  const tracking::TrackSummary summary =
      detail::track_frames_into(frames, track_yaml, run_dir / "tracks.h5", frame_count, options);
  std::printf("      tracked: %s\n", summary.line().c_str());
  const TrackTable tracks = read_tracks_h5(run_dir / "tracks.h5");
  const tracking::TrackConfig tc = tracking::read_track_config(ConfigDocument::load_file(track_yaml));
  ConfigDocument kdoc =
      ConfigDocument::from_string("punch: { speed_mm_s: " + std::to_string(tc.punch.speed_mm_s) +
                                      ", width_mm: " + std::to_string(tc.punch.width_mm) + " }\n" + kDemoStagnation,
                                  "demo kinematics");
  kinematics::Fields fields = kinematics::compute_fields(tracks, kinematics::read_kinematics_params(kdoc), options);
  kinematics::write_fields_h5(fields, run_dir / "fields.h5");
}

}  // namespace

DemoResult run_demo(const DemoParams& params, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path samples = params.samples_dir;
  const fs::path exp_sample = samples / "experiment", scenario_file = samples / "scenarios" / "quick.yaml";
  std::error_code ec;
  if (!fs::is_directory(exp_sample / "frames", ec) || !fs::exists(exp_sample / "run.yaml", ec))
    throw InputError("'" + exp_sample.string() +
                     "' has no frames/ and run.yaml; regenerate it with "
                     "`grainflow demo --write-sample " +
                     exp_sample.string() + "`");
  if (!fs::exists(scenario_file, ec)) throw InputError("scenario '" + scenario_file.string() + "' is missing");
  const fs::path out = params.output_dir;
  claim_output_directory(out, "demo");  // never a directory the demo did not make: it replaces its parts

  // 1. The experiment: track the sample frames.
  stage(1, "tracking and kinematics of the experiment sample frames");
  const fs::path exp_dir = out / "experiment";
  fs::remove_all(exp_dir, ec);
  fs::create_directories(exp_dir);
  {
    // run.yaml of the sample, pointing at its frames.
    ConfigDocument sample = ConfigDocument::load_file(exp_sample / "run.yaml");
    fs::copy_file(exp_sample / "run.yaml", exp_dir / "run.yaml", fs::copy_options::overwrite_existing);
    std::FILE* f = std::fopen((exp_dir / "run.yaml").c_str(), "a");
    if (!f) throw InputError("cannot write '" + (exp_dir / "run.yaml").string() + "'");
    std::fprintf(f, "  frames: \"%s\"\n", fs::absolute(exp_sample / "frames").c_str());
    std::fclose(f);
  }
  track_and_analyse(exp_sample / "frames", exp_sample / "track.yaml", exp_dir,
                    std::size_t(experiment_sample_params().frames), options);

  // 2. The simulation.
  stage(2, params.short_run ? "simulating the quick scenario (short: 1.5 mm of punch travel)"
                            : "simulating the quick scenario");
  nscd::Scenario scenario = nscd::load_scenario(scenario_file);
  if (params.short_run) scenario.punch.travel_mm = std::min(scenario.punch.travel_mm, 1.5);
  const fs::path sim_dir = out / "simulation";
  fs::create_directories(sim_dir);
  nscd::SimulateOptions so;
  so.output = sim_dir / "sim.h5";
  so.overwrite = true;  // inside the demo's own directory
  const nscd::SimulateSummary ss = nscd::simulate(scenario, so, options);
  std::printf("      %zu spheres, %lld steps, %lld frames, %.1f solver sweeps per step, %.0f s\n", ss.particles,
              ss.steps, ss.frames, ss.mean_iterations, ss.wall_s);

  // 3. Render at the experiment's scale and track the rendered frames.
  stage(3, "rendering the simulation at the experiment's scale");
  const SyntheticRunParams sample = experiment_sample_params();
  // The demo's camera: the scenario's block with the experiment sample's view over it (its pixel size, field
  // and centre, the punch frame), one image per sim.h5 frame.
  ConfigDocument rdoc =
      ConfigDocument::from_string("camera: { pixel_size_mm: " + std::to_string(sample.pixel_size_mm) +
                                      ", field_of_view_mm: [" + std::to_string(sample.width_px * sample.pixel_size_mm) +
                                      ", " + std::to_string(sample.height_px * sample.pixel_size_mm) +
                                      "], center_mm: [0, -10], frame: punch, view: glass, fps: 0 }\n"
                                      "render: { look: { noise: 0.015, vignetting: 0.15 } }\n",
                                  "demo render");
  const fs::path rendered = sim_dir / "rendered";
  const render::RenderSummary rs =
      render::render_frames(so.output, render::read_render_params(rdoc, scenario.camera), rendered, options);
  std::printf("      %zu frames, %.0f visible spheres per frame\n", rs.frames, rs.mean_visible_spheres);
  stage(4, "tracking and kinematics of the rendered frames");
  track_and_analyse(rendered / "frames", rendered / "track.yaml", rendered, rs.frames, options);

  // 4. Compare.
  stage(5, "comparing");
  DemoResult result;
  result.report_dir = out / "report";
  compare::CompareParams cp;
  cp.stagnation = kinematics::read_stagnation_params(ConfigDocument::from_string(kDemoStagnation, "demo"));
  result.metrics =
      compare::compare_runs(load_run_side(exp_dir, "experiment", cp.streak_frames),
                            load_run_side(rendered, "simulation", cp.streak_frames), cp, result.report_dir, options);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace grainflow::pipeline
