// SPDX-License-Identifier: MIT
#pragma once
// Crocker–Grier feature detection (Crocker & Grier 1996), with a refinement free of crowding bias.
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

/// How positions are refined after the Crocker–Grier centroid.
enum class Refinement {
  centroid,         ///< plain Crocker–Grier centroid of the band-passed image (trackpy's); crowding-biased
  radial_symmetry,  ///< radial-symmetry centre (Parthasarathy 2012) restricted to the particle's own disc
};

/// YAML block `tracking`.
struct LocateParams {
  int diameter_px = 15;       ///< feature diameter; odd, ≥ 3. When in doubt, round up.
  double minmass = 0.0;       ///< minimum integrated brightness (band-passed, intensities in [0,1])
  double separation_px = 0.0; ///< minimum separation of maxima; 0 means diameter_px + 1. For touching balls
                              ///< use about 0.7 × diameter_px (maxima of touching balls are one diameter apart).
  bool invert = false;        ///< dark particles on a bright background
  /// YAML `refine: radial_symmetry | centroid`.
  Refinement refine = Refinement::radial_symmetry;
  double refine_radius_px = 0.0;  ///< radial-symmetry window radius; 0 = auto (0.3 × diameter_px)
  double noise_size_px = 1.0;     ///< σ of the Gaussian noise filter of the band-pass, px
  /// Performance only (not read from YAML): the frame is processed in vertical strips of tile_width_px, the
  /// band-pass streamed down each strip, and features found and refined in tiles of this core size, px
  /// (0 = 512 × 64), so that a tile's filtered rows are still in cache while its features are refined. Results
  /// equal those of one whole-frame tile (tested), barring suppression chains longer than the tile margin.
  int tile_width_px = 0;
  int tile_height_px = 0;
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
