// SPDX-License-Identifier: MIT
#include <cstdio>

#include "cli_common.hpp"
#include "grainflow/compare/report.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/pipeline/run_side.hpp"

namespace grainflow::cli {

void register_compare(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare",
      "Compare an experiment with a simulation side by side: report/index.html (self-contained), the figures as "
      "PNG/SVG and report/metrics.json. A run is a directory with tracks.h5, run.yaml (where the punch is in the "
      "images) and optionally frames/ (for the streak images), or a tracks.h5 file with run.yaml beside it. "
      "Config block `compare` (see docs/compare.md).");
  auto options = std::make_shared<CommonOptions>();
  auto experiment = std::make_shared<std::string>();
  auto simulation = std::make_shared<std::string>();
  auto sim_h5 = std::make_shared<std::string>();
  auto seed2 = std::make_shared<std::string>();
  cmd->add_option("--experiment", *experiment, "experiment run directory or tracks.h5")->required();
  cmd->add_option("--simulation", *simulation,
                  "simulation run directory (rendered and tracked) or tracks.h5; or the simulation file itself "
                  "(sim.h5, or a LAMMPS/LIGGGHTS H5MD file or dump with a `foreign` block in -c), read without "
                  "rendering: its spheres at the glass seen by a punch-frame camera")
      ->required();
  cmd->add_option("--sim-h5", *sim_h5,
                  "the simulation's sim.h5 for the simulation-only 3D figures (default: run.yaml's sim_h5, "
                  "written by grainflow render)");
  cmd->add_option("--simulation-seed2", *seed2,
                  "the same simulation with another seed (run directory or tracks.h5): its differences from "
                  "--simulation are the seed-to-seed noise floor of every metric");
  add_common_options(*cmd, *options, true, "report directory to write (replaced atomically)");
  cmd->callback([options, experiment, simulation, sim_h5, seed2] {
    { AtomicOutput probe(options->output_path, "report"); }  // refused forms and unwritable places, first
    ConfigDocument doc = options->load_config();
    doc.allow_blocks({"compare", "stagnation", "foreign"});
    const compare::CompareParams params = compare::read_compare_params(doc);
    const compare::Metrics m = pipeline::compare_paths({*experiment, *simulation, *sim_h5, *seed2}, params,
                                                       options->output_path, options->run_options());
    std::printf(
        "report: %s/index.html\nmean θ difference (sim − exp): %.2f deg; RMS velocity difference: %.4f v_p; "
        "ω correlation: %.4f; ε̇S correlation: %.4f\n",
        options->output_path.c_str(), m.mean_theta_difference_deg, m.rms_velocity_difference, m.vorticity_correlation,
        m.strain_rate_correlation);
  });
}

}  // namespace grainflow::cli
