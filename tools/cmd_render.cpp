// SPDX-License-Identifier: MIT
#include <cstdio>

#include "cli_common.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/render/render.hpp"

namespace grainflow::cli {

void register_render(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "render",
      "Render the frames a camera would record of a simulation (sim.h5) into a run directory: frames/, run.yaml "
      "(where the punch is, for `compare`) and track.yaml (a matching tracking config). The camera is the "
      "scenario's `camera` block stored in sim.h5; the config's block `camera` sets keys over it (pixel_size_mm, "
      "field_of_view_mm, center_mm, fps (0 = sim.h5's rate), frame, view, slab_center_mm, slab_thickness_mm); "
      "block `render`: format, seed, look: {...}. See docs/compare.md.");
  auto options = std::make_shared<CommonOptions>();
  auto sim = std::make_shared<std::string>();
  cmd->add_option("SIM", *sim, "sim.h5 written by `grainflow simulate`")->required();
  add_common_options(*cmd, *options, true, "run directory to write (replaced atomically)");
  cmd->callback([options, sim] {
    { AtomicOutput probe(options->output_path, "render"); }  // refused forms and unwritable places, first
    ConfigDocument doc = options->load_config();
    doc.allow_blocks({"camera", "render"});
    const render::RenderParams params = render::read_render_params(doc, render::sim_camera(*sim));
    const render::RenderSummary s = render::render_frames(*sim, params, options->output_path, options->run_options());
    std::printf(
        "rendered %zu frames at %.4g fps, %.1f visible spheres per frame, into %s\n"
        "next: grainflow track %s/frames -c %s/track.yaml -o %s/tracks.h5\n",
        s.frames, s.fps, s.mean_visible_spheres, options->output_path.c_str(), options->output_path.c_str(),
        options->output_path.c_str(), options->output_path.c_str());
  });
}

}  // namespace grainflow::cli
