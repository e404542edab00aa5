// SPDX-License-Identifier: MIT
#pragma once
// Synthetic camera frames of steel balls at known sub-pixel positions (the role of trackpy's artificial.py).
// Used by the tracking tests and benchmarks and by `grainflow render` (simulation → frames), so that test frames
// and simulated frames come from one drawing code.
#include <cstdint>
#include <vector>

#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

/// One ball's silhouette in the image: centre in image coordinates (x = column, y = row downwards, pixel centres
/// at integers, origin at the centre of pixel (0,0)) and radius, all in px.
struct Disc {
  double x_px = 0.0;
  double y_px = 0.0;
  double radius_px = 0.0;
};

/// Parameters of a dense 2D monolayer packing.
struct Packing2DParams {
  int width_px = 2000;         ///< image width the packing fills
  int height_px = 830;         ///< image height the packing fills
  double diameter_px = 16.7;   ///< ball diameter (1 mm at 60 µm/px)
  double area_fraction = 0.8;  ///< target covered fraction of the image; ≤ 0.84 (random close packing ≈ 0.84)
  std::uint64_t seed = 1;      ///< std::mt19937_64 seed; same seed → same packing
};

/// Dense disordered, non-overlapping monodisperse disc packing filling the image (deterministic per seed).
/// Discs may be cut by the image border (centres lie inside the image). Every pair of centres is at least
/// `diameter_px` apart. Throws InputError if the area fraction cannot be reached (> 0.84) or sizes are invalid.
std::vector<Disc> dense_packing(const Packing2DParams& p);

/// How a ball looks. Intensities are fractions of full scale [0, 1]. The model of one ball at distance r from
/// its centre (ρ = r / radius):  base_grey · (1 − rim_darkening · ρ²)  +  highlight_strength ·
/// exp(−|p − c − h|² / (2 (highlight_sigma · radius)²)), where the highlight offset h = light_dir · radius ·
/// highlight_offset_scale. Outside every ball: background_grey. Then vignetting multiplies by
/// (1 − vignetting · (distance to image centre / half-diagonal)²). dark_on_bright inverts the result (1 − I),
/// which gives dark beads on a bright background.
struct BallLook {
  double light_dir_x = 0.0;             ///< light direction's image-plane component (−1..1); 0,0 = camera axis
  double light_dir_y = 0.0;             ///< as light_dir_x, along rows
  double highlight_offset_scale = 0.5;  ///< highlight shift in radii per unit of light_dir
  double highlight_strength = 0.55;     ///< peak added brightness of the specular spot
  double highlight_sigma = 0.22;        ///< Gaussian width of the specular spot, in radii
  double base_grey = 0.35;              ///< diffuse brightness at the ball centre
  double rim_darkening = 0.7;           ///< relative darkening at the rim (0 = flat disc, 1 = black rim)
  double background_grey = 0.08;        ///< brightness of gaps between balls
  double brightness_jitter = 0.0;       ///< relative per-ball scatter (1σ) of base_grey and highlight_strength
  double vignetting = 0.0;              ///< relative darkening at the image corners
  bool dark_on_bright = false;          ///< invert (dark beads on a bright background)
};

/// The camera sensor.
struct SensorParams {
  double noise_sigma = 0.015;  ///< additive Gaussian noise, 1σ as a fraction of full scale (0.015 = 1.5 %)
  int bit_depth = 8;           ///< 8 or 16: quantise to that many bits (values k / (2^bits − 1)); 0: no quantisation
  double blur_sigma_px = 0.0;  ///< Gaussian optical blur (point-spread function) applied before the noise; 0 = none
  int supersampling = 8;       ///< samples per axis in pixels crossed by a ball's rim (≥ 1); interiors use 2
};

/// Render steel balls (specular highlight) at the discs' exact sub-pixel positions, with sensor noise.
/// Anti-aliased by supersampling (area average over each pixel), so a disc's rendered centre is its true centre
/// to well below 0.01 px. Discs may overlap the border or lie partly outside the image. `seed` drives the noise
/// and the brightness jitter (std::mt19937_64). Result: float intensities in [0, 1] (clamped).
Image render_balls(const std::vector<Disc>& discs, int width_px, int height_px, const BallLook& look,
                   const SensorParams& sensor, std::uint64_t seed);

/// How flat uniform discs look (beads imaged as discs without highlight or shading, e.g. black beads in a flume).
/// The scene is illumination(x, y) · grey, with grey = a disc's grey inside it and background_grey outside, and
/// illumination = 1 + background_variation · sin(2π(x/W · 1.3) + 0.7) · cos(2π(y/H · 0.9) + 0.3) (smooth, uneven).
struct FlatDiscLook {
  double background_grey = 0.75;       ///< mean background
  double background_variation = 0.25;  ///< relative amplitude of the uneven illumination
  double disc_grey = 0.12;             ///< grey of a disc without its own value in `greys`
};

/// Render flat discs (anti-aliased: 8 × 8 samples in pixels crossed by a rim) at the discs' exact positions, disc k
/// with grey greys[k] (all look.disc_grey if `greys` is empty; later discs paint over earlier ones where they
/// overlap), then the sensor (apply_sensor: blur, noise, quantisation). Throws InputError if greys is neither
/// empty nor one per disc.
Image render_flat_discs(const std::vector<Disc>& discs, const std::vector<double>& greys, int width_px, int height_px,
                        const FlatDiscLook& look, const SensorParams& sensor, std::uint64_t seed);

/// The sensor of render_balls applied to a noise-free image (e.g. one rendered with noise_sigma 0 and
/// bit_depth 0, then edited to add empty regions): optical blur, Gaussian noise, clamping to [0, 1],
/// quantisation. `seed` drives the noise (std::mt19937_64).
void apply_sensor(Image& image, const SensorParams& sensor, std::uint64_t seed);

/// A smooth test flow (displacement per frame, px/frame) for synthetic sequences: uniform translation, plus a
/// simple shear about row y0_px, plus a divergence-free cellular swirl with stream function
/// ψ = A·λ/(2π) · sin(2πx/λ) · sin(2πy/λ) (u = ∂ψ/∂y, v = −∂ψ/∂x, so the peak swirl speed is A).
struct FlowField {
  double u_px = 0.0;                 ///< uniform displacement along x per frame
  double v_px = 0.0;                 ///< uniform displacement along y per frame
  double shear_per_frame = 0.0;      ///< du/dy (1/frame): u += shear_per_frame · (y − y0_px)
  double y0_px = 0.0;                ///< row where the shear displacement is zero
  double swirl_amplitude_px = 0.0;   ///< A: peak swirl displacement per frame
  double swirl_wavelength_px = 400;  ///< λ: size of two counter-rotating cells

  /// Velocity (px/frame) at a point.
  void velocity(double x_px, double y_px, double& u_px, double& v_px) const;
  /// Position of the material point at (x_px, y_px) after `frames` frames (RK4 integration, steps ≤ 0.25 frame).
  Disc advect(const Disc& d, double frames) const;
};

/// Advect all discs by `frames` frames of `flow` (radii unchanged; overlaps are not resolved).
std::vector<Disc> advect(const std::vector<Disc>& discs, const FlowField& flow, double frames);

}  // namespace grainflow::tracking
