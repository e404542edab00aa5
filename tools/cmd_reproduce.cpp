// SPDX-License-Identifier: MIT
#include <cstdio>

#include "cli_common.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/pipeline/reproduce.hpp"

namespace grainflow::cli {

void register_reproduce(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "reproduce",
      "The paper's study from our own simulations: for each case (μ, seed, punch speed) simulate → render at the "
      "paper's 60 µm/px → track → kinematics, plus the 3D analyses of sim.h5; writes DIR/metrics.json and "
      "DIR/index.html with R1–R9 beside the paper's values. Resumes: stages whose output exists are skipped, an "
      "incomplete sim.h5 is continued (docs/reproduce.md).");
  auto options = std::make_shared<CommonOptions>();
  auto scale = std::make_shared<std::string>();
  auto mu = std::make_shared<std::vector<double>>();
  auto seeds = std::make_shared<int>(0);
  auto speed_check = std::make_shared<bool>(false);
  auto no_speed_check = std::make_shared<bool>(false);
  auto travel = std::make_shared<double>(0);
  auto samples = std::make_shared<std::string>(std::string(GRAINFLOW_SOURCE_DIR) + "/data_samples");
  add_common_options(*cmd, *options, true, "study directory DIR (cases/<case>/, metrics.json, index.html)");
  cmd->add_option("--scale", *scale,
                  "quick (3 mm walled slice, 2 mm travel, μ 0.4, one seed) | standard (periodic "
                  "5 mm slab, 6 mm travel, μ 0.2/0.4/0.8, 3 seeds, speed check) | paper (233,069 spheres)")
      ->required();
  cmd->add_option("--mu", *mu, "ball–ball μ of the cases, comma separated (default: the scale's)")->delimiter(',');
  cmd->add_option("--seeds", *seeds, "seeds 1..N at μ = 0.4, seed 1 at the other μ (default: the scale's)");
  auto* on = cmd->add_flag("--speed-check", *speed_check, "add μ 0.4, seed 1 at 4× the punch speed (standard: on)");
  cmd->add_flag("--no-speed-check", *no_speed_check, "no speed-check case")->excludes(on);
  cmd->add_option("--travel-mm", *travel,
                  "punch travel of every case in mm (default: the scale's); with --scale paper it measures the cost "
                  "per step, which metrics.json projects to the full travel");
  cmd->add_option("--samples", *samples, "the data_samples directory (scenarios/)")->capture_default_str();
  cmd->callback([=] {
    pipeline::ReproduceParams p;
    p.study.scale = pipeline::parse_scale(*scale);
    p.study.mu = *mu;
    if (cmd->count("--seeds") && *seeds < 1)
      throw InputError("--seeds " + std::to_string(*seeds) + ": give at least 1 seed");
    p.study.seeds = *seeds;
    p.study.speed_check = *speed_check ? 1 : *no_speed_check ? 0 : -1;
    if (cmd->count("--travel-mm") && !(*travel > 0))
      throw InputError("--travel-mm " + CLI::detail::to_string(*travel) + ": give a travel > 0 mm, e.g. --travel-mm 1");
    p.study.travel_mm = *travel;
    p.output_dir = options->output_path;
    p.samples_dir = *samples;
    p.command_line = "grainflow reproduce --scale " + *scale + " -o " + options->output_path;
    if (!mu->empty()) {
      p.command_line += " --mu ";
      for (std::size_t i = 0; i < mu->size(); ++i) p.command_line += (i ? "," : "") + CLI::detail::to_string((*mu)[i]);
    }
    if (cmd->count("--seeds")) p.command_line += " --seeds " + std::to_string(*seeds);
    if (*speed_check) p.command_line += " --speed-check";
    if (*no_speed_check) p.command_line += " --no-speed-check";
    if (cmd->count("--travel-mm")) p.command_line += " --travel-mm " + CLI::detail::to_string(*travel);
    const pipeline::ReproduceResult r = pipeline::run_reproduce(p, options->run_options());
    std::printf(
        "\nreport: %s  metrics: %s\n%d cases (%d simulations run or continued, %d stages reused); "
        "%d of %d judged results pass (%.0f s)\n",
        r.index_html.c_str(), r.metrics_json.c_str(), r.cases, r.simulations_run, r.stages_skipped, r.results_passed,
        r.results_total, r.seconds);
  });
}

}  // namespace grainflow::cli
