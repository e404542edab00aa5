// SPDX-License-Identifier: MIT
#pragma once
// Crocker–Grier feature detection (Crocker & Grier 1996), with a refinement free of crowding bias.
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

/// YAML block `tracking`.
struct LocateParams {
  int diameter_px = 15;       ///< feature diameter; odd, ≥ 3. When in doubt, round up.
  double minmass = 0.0;       ///< minimum integrated brightness (band-passed, intensities in [0,1])
  double separation_px = 0.0; ///< minimum separation of maxima; 0 means diameter_px + 1
  bool invert = false;        ///< dark particles on a bright background
};

/// Features of one frame, column-wise; positions in px (image coordinates, pixel centres at integers).
struct FeatureTable {
  std::vector<double> x, y, mass, size, ecc, signal, raw_mass, ep;
  std::size_t size_rows() const { return x.size(); }
};

/// Read block `tracking`; rejects an even or too small diameter with advice.
LocateParams read_locate_params(const ConfigDocument& doc);

/// Locate features in `image` (intensities in [0,1]).
FeatureTable locate(const Image& image, const LocateParams& params);

}  // namespace grainflow::tracking
