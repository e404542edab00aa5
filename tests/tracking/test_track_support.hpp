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
