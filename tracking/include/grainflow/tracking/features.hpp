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

/// What a particle looks like (YAML `shape: peak | disc`).
enum class Shape {
  peak,  ///< a bright (or, with invert, dark) peak: balls with a highlight or shading; Crocker–Grier
  disc,  ///< a flat uniform disc (dark with invert, else bright): threshold, distance transform, circle fit
};

/// YAML block `tracking`.
struct LocateParams {
  int diameter_px = 15;  ///< feature diameter; odd, ≥ 3. When in doubt, round up.
  double minmass = 0.0;  ///< minimum integrated brightness (band-passed, intensities in [0,1]); applied on
                         ///< top of the automatic threshold below
  /// Automatic acceptance from the frame's own noise: a feature needs mass ≥ min_snr · A · σ_bp, A the mask's
  /// pixel count and σ_bp = σ_noise · ‖G − B‖₂ the noise of the band-passed image (σ_noise measured per frame),
  /// i.e. its mean band-passed brightness over the mask ≥ min_snr σ_bp. Maxima of pure noise stay below
  /// 0.7 σ_bp, balls are at 7–15 σ_bp (docs/tracking.md). 0 turns it off.
  double min_snr = 3.0;
  /// Rejects features whose band-pass on the mask's rim (16 pixels at radius diameter_px / 2) reaches more than
  /// this fraction of their peak: the band-passed edges and corners of bright flat regions (≥ 0.6), not
  /// particles (≤ 0.3 when diameter_px is within 1 px of the ball size). 0 turns it off.
  double max_rim_ratio = 0.5;
  double separation_px = 0.0;  ///< minimum separation of maxima, px; 0 means default_separation_px(diameter_px)
                               ///< = 0.7 × diameter_px, below the spacing of touching balls (one diameter).
  bool invert = false;         ///< dark particles on a bright background
  Shape shape = Shape::peak;   ///< YAML `shape: peak | disc` (see docs/tracking.md for which to use)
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
  // Per frame, for diagnostics (mass histograms, annotations); not part of tracks.h5.
  double noise_sigma = 0.0;            ///< measured σ of the frame's noise (fraction of full scale)
  double mass_threshold = 0.0;         ///< the mass a feature needed: max(minmass, min_snr · A · σ_bp)
  std::size_t rejected = 0;            ///< maxima dropped by the acceptance rules after refinement
  std::vector<double> rejected_mass;   ///< masses of the maxima dropped by the mass or rim rule
  std::size_t dropped_by_minmass = 0;  ///< maxima above the noise rule's threshold that minmass dropped
};

/// The separation used when separation_px is 0: 0.7 × diameter_px.
inline double default_separation_px(int diameter_px) { return 0.7 * diameter_px; }

/// Read block `tracking`; rejects an even or too small diameter with advice.
LocateParams read_locate_params(const ConfigDocument& doc);

/// Locate features in `image` (intensities in [0,1]).
FeatureTable locate(const Image& image, const LocateParams& params);

/// shape: disc (called by locate): flat discs of diameter ≈ diameter_px, darker than the local background with
/// invert, brighter without. Columns: mass = Σ contrast over the disc, size = fitted radius, ecc = RMS residual
/// of the circle fit (px), signal = mean contrast, raw_mass = Σ raw image over the disc, ep = the fit's
/// standard error of the centre (px).
FeatureTable locate_discs(const Image& image, const LocateParams& params);

}  // namespace grainflow::tracking
