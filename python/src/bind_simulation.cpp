// SPDX-License-Identifier: MIT
// Simulation: scenario in, sim.h5 out (with a progress callback), sim.h5 read back, and rendered into images.
#include <algorithm>
#include <cstring>
#include <exception>

#include "bindings.hpp"
#include "convert.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/sim_file.hpp"
#include "grainflow/nscd/simulate.hpp"
#include "grainflow/render/render.hpp"

namespace grainflow::python {

namespace {

// Frames a run writes: the start of indentation, one every output.every_steps steps, and the end.
long long expected_frames(const nscd::Scenario& s) {
  const long long steps = s.indentation_steps(), every = s.output.every_steps;
  return 1 + steps / every + (steps % every != 0 ? 1 : 0);
}

py::dict summary_dict(const nscd::SimulateSummary& s) {
  using namespace py::literals;
  return py::dict("particles"_a = s.particles, "steps"_a = s.steps, "frames"_a = s.frames,
                  "packing_fraction"_a = s.packing_fraction, "coordination"_a = s.coordination, "q6"_a = s.q6,
                  "settled_coordination"_a = s.settled_coordination, "mean_iterations"_a = s.mean_iterations,
                  "max_overlap_mm"_a = s.max_overlap_mm, "wall_s"_a = s.wall_s);
}

py::dict simulate(const py::handle& scenario, const py::handle& out, const py::object& progress, bool restart,
                  bool overwrite, int threads, bool quiet) {
  const nscd::Scenario s = nscd::read_scenario(config_document(scenario, "<scenario>"));
  if (restart && overwrite) throw InputError("restart and overwrite exclude each other; give one");
  nscd::SimulateOptions options;
  options.output = to_path(out);
  options.restart = restart;
  options.overwrite = overwrite;
  RunOptions run{quiet, threads};
  if (run.threads == 0) run.threads = s.run.threads;  // as the CLI: the scenario's run.threads unless given
  // The callback runs Python on the simulating thread, under the GIL; its exception stops the run (through
  // the library, which keeps the complete frames) and is raised again here.
  std::exception_ptr callback_error;
  const long long total = expected_frames(s);
  if (!progress.is_none()) {
    options.on_frame = [&](long long frames) {
      py::gil_scoped_acquire gil;
      try {
        progress(frames, total);
      } catch (py::error_already_set&) {
        callback_error = std::current_exception();
        throw Interrupted();
      }
    };
  }
  nscd::SimulateSummary summary;
  try {
    LongCall call;
    summary = nscd::simulate(s, options, run);
  } catch (const Interrupted&) {
    if (callback_error) std::rethrow_exception(callback_error);
    throw;
  }
  return summary_dict(summary);
}

py::dict info_dict(const SimInfo& i, std::size_t frame_count) {
  using namespace py::literals;
  return py::dict("particle_count"_a = i.particle_count, "frame_count"_a = frame_count,
                  "box_length_mm"_a = i.box_length_mm, "box_height_mm"_a = i.box_height_mm,
                  "box_thickness_mm"_a = i.box_thickness_mm, "punch_width_mm"_a = i.punch_width_mm,
                  "punch_height_mm"_a = i.punch_height_mm, "punch_thickness_mm"_a = i.punch_thickness_mm,
                  "punch_speed_mm_s"_a = i.punch_speed_mm_s, "friction"_a = i.friction, "scenario"_a = i.scenario_yaml);
}

// Frame indices from None (all), an int (negative from the end), a slice or a sequence of ints.
std::vector<std::size_t> frame_selection(const py::handle& frames, std::size_t count, const std::string& what) {
  std::vector<std::size_t> out;
  auto one = [&](long long k) {
    const long long n = static_cast<long long>(count);
    if (k < 0) k += n;
    if (k < 0 || k >= n)
      throw InputError(what + ": frame " + std::to_string(k) + " is outside the file's " + std::to_string(count) +
                       " frames");
    out.push_back(std::size_t(k));
  };
  if (frames.is_none()) {
    for (std::size_t k = 0; k < count; ++k) out.push_back(k);
  } else if (py::isinstance<py::slice>(frames)) {
    py::ssize_t start = 0, stop = 0, step = 0, length = 0;
    if (!frames.cast<py::slice>().compute(py::ssize_t(count), &start, &stop, &step, &length))
      throw py::error_already_set();
    for (py::ssize_t i = 0; i < length; ++i) out.push_back(std::size_t(start + i * step));
  } else if (py::isinstance<py::int_>(frames)) {
    one(frames.cast<long long>());
  } else {
    for (const py::handle k : frames) one(k.cast<long long>());
  }
  return out;
}

py::dict read_sim(const py::handle& path, const py::handle& frames) {
  const std::filesystem::path p = to_path(path);
  SimReader reader(p);
  const std::size_t n = reader.info().particle_count;
  const std::vector<std::size_t> selected = frame_selection(frames, reader.frame_count(), "read_sim");
  std::vector<double> position(selected.size() * 3 * n), velocity(selected.size() * 3 * n);
  std::vector<double> time(selected.size()), punch(selected.size());
  std::vector<long long> step(selected.size()), index(selected.begin(), selected.end());
  {
    LongCall call;
    for (std::size_t i = 0; i < selected.size(); ++i) {
      check_interrupted();
      const SimFrame f = reader.frame(selected[i]);
      std::memcpy(position.data() + i * 3 * n, f.position_mm.data(), 3 * n * sizeof(double));
      std::memcpy(velocity.data() + i * 3 * n, f.velocity_mm_s.data(), 3 * n * sizeof(double));
      time[i] = f.time_s, punch[i] = f.punch_bottom_y_mm, step[i] = f.step;
    }
  }
  const py::ssize_t frames_out = py::ssize_t(selected.size()), particles = py::ssize_t(n);
  py::dict d;
  d["info"] = info_dict(reader.info(), reader.frame_count());
  d["radius_mm"] = to_numpy(std::vector<double>(reader.info().radius_mm));
  d["frame"] = to_numpy(std::move(index));
  d["step"] = to_numpy(std::move(step));
  d["time_s"] = to_numpy(std::move(time));
  d["punch_bottom_y_mm"] = to_numpy(std::move(punch));
  d["position_mm"] = to_numpy(std::move(position), {frames_out, particles, 3});
  d["velocity_mm_s"] = to_numpy(std::move(velocity), {frames_out, particles, 3});
  return d;
}

py::dict render(const py::handle& sim, const py::handle& config, const py::handle& frames, bool quiet) {
  const std::filesystem::path p = to_path(sim);
  ConfigDocument doc = config_document(config, "<render config>");
  doc.allow_blocks({"camera", "render"});
  // The camera is the scenario's (stored in sim.h5), with the config's `camera` keys over it.
  const render::RenderParams params = render::read_render_params(doc, render::sim_camera(p));
  // The selection is over the rendered sequence, whose length only render_images knows: None is every frame,
  // else a set of indices checked against it afterwards.
  std::vector<long long> wanted_list;
  if (!frames.is_none()) {
    if (py::isinstance<py::int_>(frames))
      wanted_list.push_back(frames.cast<long long>());
    else
      for (const py::handle k : frames) wanted_list.push_back(k.cast<long long>());
  }
  std::vector<float> pixels;
  std::vector<long long> index;
  std::vector<double> time;
  render::RenderSink sink;
  if (!frames.is_none())
    sink.wanted = [&](std::size_t i) {
      return std::find(wanted_list.begin(), wanted_list.end(), (long long)i) != wanted_list.end();
    };
  sink.take = [&](std::size_t i, double t, const tracking::Image& image) {
    pixels.insert(pixels.end(), image.pixels.begin(), image.pixels.end());
    index.push_back((long long)i);
    time.push_back(t);
  };
  render::RenderSummary summary;
  {
    LongCall call;
    summary = render::render_images(p, params, sink, RunOptions{quiet, 0});
  }
  for (long long k : wanted_list)
    if (k < 0 || k >= (long long)summary.frames)
      throw InputError("render: frame " + std::to_string(k) + " is outside the " + std::to_string(summary.frames) +
                       " frames rendered from '" + p.string() + "'");
  py::dict d;
  const py::ssize_t n = py::ssize_t(index.size());
  d["images"] = to_numpy(std::move(pixels), {n, py::ssize_t(summary.height_px), py::ssize_t(summary.width_px)});
  d["frame"] = to_numpy(std::move(index));
  d["time_s"] = to_numpy(std::move(time));
  using namespace py::literals;
  const render::RenderSummary& r = summary;
  const py::dict s("frames"_a = r.frames, "fps"_a = r.fps, "mean_visible_spheres"_a = r.mean_visible_spheres,
                   "origin_x_px"_a = r.origin_x_px, "origin_y_px"_a = r.origin_y_px,
                   "start_penetration_mm"_a = r.start_penetration_mm, "ball_diameter_px"_a = r.ball_diameter_px,
                   "tracking_diameter_px"_a = render::tracking_diameter_px(r.ball_diameter_px),
                   "pixel_size_mm"_a = params.camera.pixel_size_mm, "punch_speed_mm_s"_a = r.punch_speed_mm_s,
                   "punch_width_mm"_a = r.punch_width_mm, "friction"_a = r.friction);
  d["summary"] = s;
  return d;
}

}  // namespace

void bind_simulation(py::module_& m) {
  m.def("simulate", &simulate, py::arg("scenario"), py::arg("out"), py::arg("progress"), py::arg("restart"),
        py::arg("overwrite"), py::arg("threads"), py::arg("quiet"));
  m.def("read_sim", &read_sim, py::arg("path"), py::arg("frames"));
  m.def("render", &render, py::arg("sim"), py::arg("config"), py::arg("frames"), py::arg("quiet"));
}

}  // namespace grainflow::python
