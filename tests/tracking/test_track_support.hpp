// SPDX-License-Identifier: MIT
#pragma once
// Helpers shared by the tracking pipeline tests: scratch folders and writing synthetic frames to disk.
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "grainflow/tracking/image.hpp"

namespace grainflow::test {

/// A fresh empty folder under the system temp dir, removed when the object dies.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("grainflow-" + tag + "-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// An image with a smooth, position-dependent pattern (so crops and orders can be checked), values in [0, 1].
inline tracking::Image pattern_image(int w, int h, float offset) {
  tracking::Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y) = std::min(1.0f, offset + 0.002f * float(x) + 0.001f * float(y));
  return img;
}

/// Write `text` to `path`.
inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// Current resident set size of this process (bytes), from /proc/self/statm.
inline long long current_rss_bytes() {
  std::ifstream statm("/proc/self/statm");
  long long pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return pages_resident * 4096;
}

}  // namespace grainflow::test

#include "grainflow/tracking/image_io.hpp"
#include "grainflow/tracking/synthetic.hpp"

namespace grainflow::test {

/// A synthetic recording: a dense packing (area fraction 0.8) of balls of `diameter_px`, advected by `flow`,
/// rendered to `n_frames` 8-bit PNGs frame000.png … in `dir`. Returns the true discs of every frame.
inline std::vector<std::vector<tracking::Disc>> write_ball_frames(const std::filesystem::path& dir, int n_frames,
                                                                  int width_px, int height_px, double diameter_px,
                                                                  const tracking::FlowField& flow, std::uint64_t seed) {
  tracking::Packing2DParams pp;
  pp.width_px = width_px;
  pp.height_px = height_px;
  pp.diameter_px = diameter_px;
  pp.area_fraction = 0.8;
  pp.seed = seed;
  std::vector<std::vector<tracking::Disc>> truth;
  truth.push_back(tracking::dense_packing(pp));
  for (int f = 1; f < n_frames; ++f) truth.push_back(tracking::advect(truth.back(), flow, 1.0));
  tracking::BallLook look;
  tracking::SensorParams sensor;
  for (int f = 0; f < n_frames; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame%03d.png", f);
    tracking::write_image(tracking::render_balls(truth[std::size_t(f)], width_px, height_px, look, sensor,
                                                 seed * 1000 + std::uint64_t(f)),
                          dir / name, 8);
  }
  return truth;
}

}  // namespace grainflow::test
