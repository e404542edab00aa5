// SPDX-License-Identifier: MIT
// Tracking: frames in, features and tracks out (grainflow/tracking.py documents each function for users).
#include <algorithm>
#include <initializer_list>
#include <numeric>

#include "bindings.hpp"
#include "convert.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/kinematics.hpp"
#include "grainflow/tracking/track.hpp"

namespace grainflow::python {

namespace {

// Detection columns of one or more frames, appended frame after frame.
struct FeatureColumns {
  std::vector<long long> frame;
  std::vector<double> x, y, mass, size, ecc, signal, raw_mass, ep;
  std::vector<double> noise_sigma, mass_threshold;  // per frame
  std::vector<long long> frames;                    // the frame of each entry above

  void append(long long frame_index, const tracking::FeatureTable& ft) {
    frame.insert(frame.end(), ft.size_rows(), frame_index);
    using Pair = std::pair<std::vector<double>*, const std::vector<double>*>;
    for (auto [to, from] : std::initializer_list<Pair>{{&x, &ft.x},
                                                       {&y, &ft.y},
                                                       {&mass, &ft.mass},
                                                       {&size, &ft.size},
                                                       {&ecc, &ft.ecc},
                                                       {&signal, &ft.signal},
                                                       {&raw_mass, &ft.raw_mass},
                                                       {&ep, &ft.ep}})
      to->insert(to->end(), from->begin(), from->end());
    frames.push_back(frame_index);
    noise_sigma.push_back(ft.noise_sigma);
    mass_threshold.push_back(ft.mass_threshold);
  }

  py::dict to_dict() && {
    py::dict out;
    out["x"] = to_numpy(std::move(x));
    out["y"] = to_numpy(std::move(y));
    out["mass"] = to_numpy(std::move(mass));
    out["size"] = to_numpy(std::move(size));
    out["ecc"] = to_numpy(std::move(ecc));
    out["signal"] = to_numpy(std::move(signal));
    out["raw_mass"] = to_numpy(std::move(raw_mass));
    out["ep"] = to_numpy(std::move(ep));
    out["frame"] = to_numpy(std::move(frame));
    py::dict per_frame;
    per_frame["frame"] = to_numpy(std::move(frames));
    per_frame["noise_sigma"] = to_numpy(std::move(noise_sigma));
    per_frame["mass_threshold"] = to_numpy(std::move(mass_threshold));
    out["per_frame"] = per_frame;
    return out;
  }
};

// The blocks `track` reads, so that one YAML file (or dict) serves track, batch and read_frames alike.
tracking::TrackConfig track_config(const py::handle& config, const char* name) {
  return tracking::read_track_config(config_document(config, name));
}

py::dict read_frames(const py::handle& path, const py::handle& config) {
  const std::filesystem::path p = to_path(path);
  const tracking::TrackConfig tc = track_config(config, "<input keys>");
  std::vector<float> pixels;
  std::vector<long long> index;
  std::vector<std::string> names;
  int width = 0, height = 0;
  {
    LongCall call;
    tracking::FrameSource source(p, tc.input);
    width = source.width(), height = source.height();
    const std::size_t frame_px = std::size_t(width) * std::size_t(height);
    pixels.reserve(source.size() * frame_px);
    tracking::Frame frame;
    while (source.next(frame)) {
      check_interrupted();
      pixels.insert(pixels.end(), frame.image.pixels.begin(), frame.image.pixels.end());
      index.push_back(frame.index);
      names.push_back(frame.name);
    }
  }
  py::dict out;
  const py::ssize_t n = py::ssize_t(index.size());
  out["images"] = to_numpy(std::move(pixels), {n, py::ssize_t(height), py::ssize_t(width)});
  out["index"] = to_numpy(std::move(index));
  out["names"] = names;
  return out;
}

py::dict locate(const py::handle& image, const py::handle& config, int bit_depth) {
  ConfigDocument doc = config_document(config, "<tracking keys>");
  doc.allow_blocks({"tracking"});
  const tracking::LocateParams params = tracking::read_locate_params(doc);
  const tracking::Image img = image_from_numpy(image, bit_depth, "locate: image");
  FeatureColumns cols;
  {
    LongCall call;
    cols.append(0, tracking::locate(img, params));
  }
  return std::move(cols).to_dict();
}

// Frames from a path (the `input` block selects them) or from a sequence of 2D arrays (a 3D array included).
py::dict batch(const py::handle& frames, const py::handle& config, int bit_depth) {
  const tracking::TrackConfig tc = track_config(config, "<batch config>");
  FeatureColumns cols;
  const bool is_path = py::isinstance<py::str>(frames) || py::hasattr(frames, "__fspath__");
  if (is_path) {
    const std::filesystem::path p = to_path(frames);
    LongCall call;
    tracking::FrameSource source(p, tc.input);
    tracking::Frame frame;
    while (source.next(frame)) {
      check_interrupted();
      cols.append(frame.index, tracking::locate(frame.image, tc.locate));
    }
  } else {
    long long k = 0;
    for (const py::handle item : frames) {
      const tracking::Image img = image_from_numpy(item, bit_depth, "batch: frame " + std::to_string(k));
      LongCall call;  // per frame: the GIL is needed to take the next array
      cols.append(k++, tracking::locate(img, tc.locate));
    }
  }
  return std::move(cols).to_dict();
}

// Particle ids for rows (frame, x, y), in the rows' order; frames are linked in increasing order.
py::array_t<long long> link(const py::dict& columns, const py::handle& config) {
  ConfigDocument doc = config_document(config, "<linking keys>");
  doc.allow_blocks({"linking"});
  const tracking::LinkParams params = tracking::read_link_params(doc);
  const TrackTable t = track_table_from_columns(columns, "link: features");
  std::vector<long long> ids(t.rows(), -1);
  {
    LongCall call;
    std::vector<std::size_t> order(t.rows());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return t.frame[a] < t.frame[b]; });
    tracking::Linker linker(params);
    std::vector<double> x, y;
    for (std::size_t begin = 0; begin < order.size();) {
      std::size_t end = begin;
      x.clear(), y.clear();
      for (; end < order.size() && t.frame[order[end]] == t.frame[order[begin]]; ++end) {
        x.push_back(t.x[order[end]]);
        y.push_back(t.y[order[end]]);
      }
      check_interrupted();
      const std::vector<long long> frame_ids = linker.link(long(t.frame[order[begin]]), x, y);
      for (std::size_t i = begin; i < end; ++i) ids[order[i]] = frame_ids[i - begin];
      begin = end;
    }
  }
  return to_numpy(std::move(ids));
}

py::dict track(const py::handle& path, const py::handle& config, bool quiet, int threads) {
  const std::filesystem::path p = to_path(path);
  const tracking::TrackConfig tc = track_config(config, "<track config>");
  tracking::TrackSummary summary;
  TrackTable table;
  {
    LongCall call;
    table = tracking::track_frames(p, tc, RunOptions{quiet, threads}, &summary);
  }
  py::dict out = track_columns_dict(std::move(table));
  out["summary"] = summary.line();
  out["notes"] = summary.notes;
  out["warnings"] = summary.warnings;
  return out;
}

// tracks.h5 or a trackpy CSV, as `grainflow kinematics` reads them (a CSV takes camera and punch from config).
py::dict read_tracks(const py::handle& path, const py::handle& config) {
  const std::filesystem::path p = to_path(path);
  const kinematics::KinematicsParams params = kinematics::read_kinematics_params(config_document(config, "<config>"));
  std::vector<std::string> warnings;
  TrackTable table;
  {
    LongCall call;
    table = kinematics::read_tracks_any(p, params, &warnings);
  }
  py::dict out = track_columns_dict(std::move(table));
  out["warnings"] = warnings;
  return out;
}

}  // namespace

void bind_tracking(py::module_& m) {
  m.def("read_frames", &read_frames, py::arg("path"), py::arg("config"));
  m.def("locate", &locate, py::arg("image"), py::arg("config"), py::arg("bit_depth"));
  m.def("batch", &batch, py::arg("frames"), py::arg("config"), py::arg("bit_depth"));
  m.def("link", &link, py::arg("columns"), py::arg("config"));
  m.def("track", &track, py::arg("path"), py::arg("config"), py::arg("quiet"), py::arg("threads"));
  m.def("read_tracks", &read_tracks, py::arg("path"), py::arg("config"));
}

}  // namespace grainflow::python
