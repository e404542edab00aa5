// SPDX-License-Identifier: MIT
#pragma once
// Private: conversions between OpenCV matrices and the pipeline's Image (float32 grey in [0, 1]).
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking::detail {

/// A CV_32F header over `image`'s pixels (no copy; valid while `image` lives and is not resized).
inline cv::Mat as_mat(Image& image) { return cv::Mat(image.height, image.width, CV_32F, image.pixels.data()); }
inline cv::Mat as_mat(const Image& image) {
  return cv::Mat(image.height, image.width, CV_32F, const_cast<float*>(image.pixels.data()));
}

/// Convert a decoded image of any channel count and depth to grey float in [0, 1] into `out` (buffer reused).
/// `what` names the source in the InputError thrown for an unsupported pixel type. 16-bit values are divided by
/// 2^sixteen_bit_depth − 1 (a 12-bit camera's frames in 16-bit files: 12) and clamped to 1.
void mat_to_image(const cv::Mat& mat, Image& out, const std::string& what, int sixteen_bit_depth = 16);

/// Decode the image file `path` as OpenCV's imread(IMREAD_UNCHANGED) does, bit for bit, into `out`: grey PNGs
/// through libspng, strip TIFFs through libtiff (their first page), every other file and layout through OpenCV.
/// `buffer` holds the file's bytes (reused between calls). Leaves `out` empty if OpenCV cannot read the file;
/// throws InputError naming `path` if libspng or libtiff reject it (truncated, corrupt).
void decode_file(const std::string& path, cv::Mat& out, std::vector<unsigned char>& buffer);

/// The significant bits of a 16-bit frame: the smallest of 12, 14, 16 that holds its largest value.
int sixteen_bit_depth_of(const cv::Mat& mat);

}  // namespace grainflow::tracking::detail
