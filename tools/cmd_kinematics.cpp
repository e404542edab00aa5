// SPDX-License-Identifier: MIT
// grainflow kinematics TRACKS -o fields.h5 [--csv fields.csv] [-c cfg.yaml]
#include <cstdio>

#include "cli_common.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/kinematics.hpp"

namespace grainflow::cli {

void register_kinematics(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "kinematics",
      "Velocity gradients, vorticity, strain rates, accumulated strain, stagnation zone, vortices -> fields.h5");
  auto options = std::make_shared<CommonOptions>();
  auto input = std::make_shared<std::string>();
  auto csv = std::make_shared<std::string>();
  cmd->add_option("TRACKS", *input,
                  "tracks.h5, a trackpy CSV (columns frame, particle, x, y), or a simulation's sim.h5")
      ->required();
  add_common_options(*cmd, *options, true, "fields.h5 to write");
  cmd->add_option("--csv", *csv, "also write the per-particle table as CSV");
  cmd->callback([options, input, csv] {
    { AtomicOutput probe(options->output_path); }  // fail on an unwritable output before the work
    if (!csv->empty()) {
      AtomicOutput probe(*csv);
    }
    const ConfigDocument doc = options->load_config();
    const kinematics::KinematicsParams params = kinematics::read_kinematics_params(doc);
    const kinematics::Fields fields = kinematics::compute_fields_file(*input, params, options->run_options());
    for (const std::string& w : fields.warnings) std::fprintf(stderr, "grainflow kinematics: warning: %s\n", w.c_str());
    kinematics::write_fields_h5(fields, options->output_path);
    if (!csv->empty()) kinematics::write_fields_csv(fields.particles, *csv);
    std::printf("%s -> %s\n", kinematics::summary_line(fields).c_str(), options->output_path.c_str());
  });
}

}  // namespace grainflow::cli
