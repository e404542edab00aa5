// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <vector>

namespace grainflow::tracking {

/// A grey image inside the pipeline: float32 intensities in [0, 1] whatever the file's bit depth, row-major,
/// x = column, y = row (downwards). Plain data so that OpenCV types stay out of public headers.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;  ///< width * height values, row-major

  Image() = default;
  Image(int w, int h, float fill = 0.0f) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h), fill) {}
  float& at(int x, int y) { return pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
  float at(int x, int y) const { return pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
  bool empty() const { return pixels.empty(); }
};

}  // namespace grainflow::tracking
