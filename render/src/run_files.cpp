// SPDX-License-Identifier: MIT
#include "run_files.hpp"

#include <cmath>
#include <fstream>

#include "grainflow/core/errors.hpp"
#include "grainflow/render/render.hpp"  // tracking_diameter_px

namespace grainflow::render::detail {

namespace {
/// A YAML double-quoted scalar: a label or path with a quote, backslash or newline must not break run.yaml.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      out += '\\', out += c;
    else if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  return out + "\"";
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}
}  // namespace

void write_run_files(const std::filesystem::path& dir, const RunFileInfo& r) {
  std::ofstream run(dir / "run.yaml");
  run.precision(10);
  run << "# " << one_line(r.comment) << "\n# Where the punch is in these punch-frame images (see docs/compare.md).\n"
      << "run:\n  label: " << quoted(r.label) << "\n"
      << "  origin_x_px: " << r.origin_x_px << "\n  origin_y_px: " << r.origin_y_px << "\n"
      << "  start_penetration_mm: " << r.start_penetration_mm << "\n"
      << "  pixel_size_mm: " << r.pixel_size_mm << "\n  fps: " << r.fps << "\n"
      << "  punch_speed_mm_s: " << r.punch_speed_mm_s << "\n  punch_width_mm: " << r.punch_width_mm << "\n"
      << "  friction: " << r.friction << "\n";
  if (!r.frames_dir.empty()) run << "  frames: " << quoted(r.frames_dir) << "\n";
  if (!r.sim_h5.empty()) run << "  sim_h5: " << quoted(r.sim_h5) << "\n";
  std::ofstream track(dir / "track.yaml");
  track.precision(10);
  track << "# Tracking config matching these frames: grainflow track frames -c track.yaml -o tracks.h5\n"
        << "camera: { pixel_size_mm: " << r.pixel_size_mm << ", fps: " << r.fps << " }\n"
        << "punch: { speed_mm_s: " << r.punch_speed_mm_s << ", width_mm: " << r.punch_width_mm
        << ", align: none }\n"
        // The ball size is all the tracker needs (its defaults handle touching balls and reject noise peaks).
        << "tracking: { diameter_px: " << tracking_diameter_px(r.ball_diameter_px) << " }\n";
  run.close();
  track.close();
  if (!run || !track) throw InputError("cannot write run.yaml/track.yaml into '" + dir.string() + "'");
}

}  // namespace grainflow::render::detail
