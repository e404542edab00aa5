// SPDX-License-Identifier: MIT
#pragma once
// Private: conversions between OpenCV matrices and the pipeline's Image (float32 grey in [0, 1]).
#include <opencv2/core.hpp>

#include <string>

#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking::detail {

/// A CV_32F header over `image`'s pixels (no copy; valid while `image` lives and is not resized).
inline cv::Mat as_mat(Image& image) { return cv::Mat(image.height, image.width, CV_32F, image.pixels.data()); }
inline cv::Mat as_mat(const Image& image) {
  return cv::Mat(image.height, image.width, CV_32F, const_cast<float*>(image.pixels.data()));
}

/// Convert a decoded image of any channel count and depth to grey float in [0, 1] into `out` (buffer reused).
/// `what` names the source in the InputError thrown for an unsupported pixel type.
void mat_to_image(const cv::Mat& mat, Image& out, const std::string& what);

}  // namespace grainflow::tracking::detail
