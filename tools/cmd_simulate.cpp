// SPDX-License-Identifier: MIT
// grainflow simulate scenario.yaml -o sim.h5 [--restart] [--xyz out.xyz] [--xdmf]
#include <cstdio>
#include <cstdlib>

#include "cli_common.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/export.hpp"
#include "grainflow/nscd/sim_file.hpp"
#include "grainflow/nscd/simulate.hpp"

namespace grainflow::cli {

namespace {
struct SimulateArgs {
  std::string scenario;
  bool restart = false;
  bool overwrite = false;
  std::string xyz;
  bool xdmf = false;
};
}  // namespace

void register_simulate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "simulate",
      "NSCD simulation of the punch indentation: pack, settle, drive the punch, write sim.h5 (H5MD, mm and s)");
  auto options = std::make_shared<CommonOptions>();
  auto args = std::make_shared<SimulateArgs>();
  cmd->add_option("scenario", args->scenario, "scenario YAML (see data_samples/scenarios/)")->required();
  add_common_options(*cmd, *options, true, "sim.h5 to write (frames are appended and flushed as the run goes)");
  cmd->add_flag("--restart", args->restart,
                "continue the run recorded in the -o file from its last frame (same scenario)");
  cmd->add_flag("--overwrite", args->overwrite,
                "replace an existing -o file (without it, an existing sim.h5 is refused before any work)");
  cmd->add_option("--xyz", args->xyz, "also write an extended-XYZ trajectory for OVITO");
  cmd->add_flag("--xdmf", args->xdmf, "also write <output>.xdmf so that ParaView opens sim.h5");
  cmd->callback([options, args] {
    if (!options->config_path.empty())
      throw InputError("simulate takes its settings from the scenario file, not -c/--config");
    nscd::Scenario scenario = nscd::load_scenario(args->scenario);
    RunOptions run = options->run_options();
    if (run.threads == 0) run.threads = scenario.run.threads;
    nscd::SimulateOptions sim;
    sim.output = options->output_path;
    sim.restart = args->restart;
    sim.overwrite = args->overwrite;
    if (sim.restart && sim.overwrite) throw InputError("--restart and --overwrite exclude each other; give one");
    // The probes of the outputs come before packing and settling, which can take minutes.
    if (!args->xyz.empty()) {
      AtomicOutput probe(args->xyz);
    }
    if (args->xdmf) {
      std::filesystem::path x = sim.output;
      x.replace_extension(".xdmf");
      AtomicOutput probe(x);
    }
    long long frames_now = 0;
    sim.on_frame = [&frames_now](long long frames) { frames_now = frames; };
    nscd::SimulateSummary summary;
    try {
      summary = nscd::simulate(scenario, sim, run);
    } catch (const Interrupted&) {
      if (frames_now > 0)
        std::fprintf(stderr, "grainflow: interrupted; '%s' keeps its %lld complete frames, continue with --restart\n",
                     sim.output.c_str(), frames_now);
      else if (sim.restart)
        std::fprintf(stderr, "grainflow: interrupted before a new frame; '%s' is as it was, continue with --restart\n",
                     sim.output.c_str());
      else
        std::fprintf(stderr,
                     "grainflow: interrupted before the first frame (packing or settling); nothing was "
                     "written to '%s'\n",
                     sim.output.c_str());
      std::fflush(stderr);
      std::_Exit(130);
    }
    if (!args->xyz.empty()) nscd::write_extended_xyz(sim.output, args->xyz);
    if (args->xdmf) {
      std::filesystem::path x = sim.output;
      x.replace_extension(".xdmf");
      nscd::write_xdmf(sim.output, x);
    }
    if (!run.quiet)
      std::fprintf(stderr,
                   "simulate: %zu spheres, %lld steps, %lld frames; packing %.3f (bulk), Q6 %.3f; %.1f solver "
                   "iterations per step; max overlap %.2e mm; %.1f s\n",
                   summary.particles, summary.steps, summary.frames, summary.packing_fraction, summary.q6,
                   summary.mean_iterations, summary.max_overlap_mm, summary.wall_s);
  });
}

}  // namespace grainflow::cli
