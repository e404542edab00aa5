// SPDX-License-Identifier: MIT
#pragma once
// What was detected, for the eye (trackpy's annotate and mass histogram): frames with a circle at every feature
// in its track's colour, and the histogram of the maxima's masses with the acceptance threshold marked.
#include <cstddef>
#include <filesystem>
#include <vector>

#include "grainflow/tracking/features.hpp"
#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

/// `grainflow track --annotate DIR [--annotate-frames N]`.
struct AnnotateOptions {
  std::filesystem::path dir;    ///< folder to write into (created); empty = no annotation
  std::size_t max_frames = 20;  ///< overlays of the first max_frames frames (0 = every frame)
};

/// Write `image` (intensities in [0, 1]) as an 8-bit colour PNG with a circle of diameter `diameter_px` about
/// every feature of `features`, coloured by its track id `ids[k]` (the same colour in every frame; white for
/// −1, unlinked). Throws InputError naming `path` if it cannot be written.
void write_overlay(const Image& image, const FeatureTable& features, const std::vector<long long>& ids, int diameter_px,
                   const std::filesystem::path& path);

/// Write a 640 × 400 PNG histogram (logarithmic mass axis over at most six decades below the largest, 60 bins) of the
/// accepted masses (blue) and of the maxima dropped by the acceptance rules (grey), with a red vertical line at
/// `threshold` (the median over the frames of FeatureTable::mass_threshold) and its value printed.
void write_mass_histogram(const std::vector<double>& accepted, const std::vector<double>& rejected, double threshold,
                          const std::filesystem::path& path);

}  // namespace grainflow::tracking
