// SPDX-License-Identifier: MIT
// Locates one Gaussian bead of known centre through the installed headers and library; exit 0 only when the
// centre is found within 0.05 px.
#include <cmath>
#include <cstdio>

#include <grainflow/core/version.hpp>
#include <grainflow/tracking/features.hpp>
#include <grainflow/tracking/image.hpp>

int main() {
  const double cx = 31.3, cy = 27.6, sigma = 2.5;
  grainflow::tracking::Image image(64, 56, 0.05f);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      image.at(x, y) += float(0.9 * std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * sigma * sigma)));
  grainflow::tracking::LocateParams params;
  params.diameter_px = 11;
  const auto features = grainflow::tracking::locate(image, params);
  std::printf("grainflow %s (git %s): %zu feature(s)\n", grainflow::kVersion, grainflow::source_revision(),
              features.x.size());
  if (features.x.size() != 1) return 1;
  const double error = std::hypot(features.x[0] - cx, features.y[0] - cy);
  std::printf("centre (%.3f, %.3f), error %.4f px\n", features.x[0], features.y[0], error);
  return error < 0.05 ? 0 : 1;
}
