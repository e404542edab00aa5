// SPDX-License-Identifier: MIT
// Locates one Gaussian bead of known centre through the installed headers and library; exit 0 only when the
// centre is found within 0.05 px, and sim.h5's reader (core, over HDF5) refuses a missing file with InputError.
// HDF5 stays inside grainflow: its headers must not be on this project's include path (docs/ARCHITECTURE.md).
#if __has_include(<H5Cpp.h>) || __has_include(<hdf5.h>)
#error "grainflow's package hands HDF5's include directories on to its consumers"
#endif
#include <cmath>
#include <cstdio>

#include <grainflow/core/errors.hpp>
#include <grainflow/core/sim_file.hpp>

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
  if (error >= 0.05) return 1;
  try {
    grainflow::SimReader reader("no_such_sim.h5");
    return 1;
  } catch (const grainflow::InputError& e) {
    std::printf("SimReader: %s\n", e.what());
  }
  return 0;
}
