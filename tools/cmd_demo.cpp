// SPDX-License-Identifier: MIT
#include <cstdio>

#include "cli_common.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/pipeline/demo.hpp"

namespace grainflow::cli {

void register_demo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "The whole chain on data_samples/: track the experiment sample, simulate the quick scenario "
      "(data_samples/scenarios/quick.yaml), render it, "
      "track the rendered frames, kinematics on both, compare. Ends with the report's path and key numbers.");
  auto options = std::make_shared<CommonOptions>();
  auto short_run = std::make_shared<bool>(false);
  auto samples = std::make_shared<std::string>(std::string(GRAINFLOW_SOURCE_DIR) + "/data_samples");
  auto write_sample = std::make_shared<std::string>();
  add_common_options(*cmd, *options, false, "output directory (default demo_out)");
  cmd->add_flag("--short", *short_run, "shorter simulation (CI)");
  cmd->add_option("--samples", *samples, "the data_samples directory")->capture_default_str();
  cmd->add_option(
      "--write-sample", *write_sample,
      "instead of the demo: regenerate the experiment sample (data_samples/experiment) into this directory");
  cmd->callback([options, short_run, samples, write_sample] {
    if (!write_sample->empty()) {
      pipeline::write_experiment_sample(*write_sample, options->run_options());
      std::printf("wrote the experiment sample into %s\n", write_sample->c_str());
      return;
    }
    pipeline::DemoParams p;
    if (!options->output_path.empty()) p.output_dir = options->output_path;
    p.samples_dir = *samples;
    p.short_run = *short_run;
    const pipeline::DemoResult r = pipeline::run_demo(p, options->run_options());
    const compare::Metrics& m = r.metrics;
    std::printf("\nreport: %s/index.html  (%.0f s)\n", r.report_dir.c_str(), r.seconds);
    // θ per window of both sides: the experiment sample was built with a 21.8° wedge (tan⁻¹ 0.4), the
    // simulation (quick.yaml, μ = 0.4) should form a zone past the first millimetre.
    for (const auto& [name, series] : {std::pair{"experiment (built 21.8°)", &m.theta_experiment},
                                       std::pair{"simulation (μ = 0.4)", &m.theta_simulation}}) {
      std::printf("  θ of the %s:", name);
      for (const compare::ThetaPoint& t : *series)
        std::printf(" %.1f±%.1f° at Y = %.2f mm;", t.theta_deg, t.theta_sd_deg, t.penetration_mm);
      std::printf("\n");
    }
    std::printf("  mean θ difference (simulation − experiment): %.2f deg\n", m.mean_theta_difference_deg);
    std::printf(
        "  RMS velocity difference: %.4f v_p over %zu cells with material on both sides (noise floor: %.4f "
        "experiment, %.4f simulation, even against odd frames)\n",
        m.rms_velocity_difference, m.common_cells, m.self_experiment.rms_velocity_difference,
        m.self_simulation.rms_velocity_difference);
    std::printf("  correlation of ω: %.3f, of ε̇S: %.3f\n", m.vorticity_correlation, m.strain_rate_correlation);
    std::printf("  vortex-centre offsets: left %.2f d, right %.2f d\n", m.vortex_offset_left_d,
                m.vortex_offset_right_d);
  });
}

}  // namespace grainflow::cli
