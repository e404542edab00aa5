// SPDX-License-Identifier: MIT
#pragma once
// Private: grey PNGs decoded with libspng, without OpenCV's image codecs (whose start-up, through GDAL and the
// other formats it links, costs more than decoding twenty frames).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace grainflow::tracking::detail {

/// True if `bytes` start with the PNG signature.
bool is_png(const std::vector<unsigned char>& bytes);

/// Decode the PNG held in `bytes` (read from `path`, which names it in errors) into `out` (CV_8UC1 or CV_16UC1,
/// host byte order, buffer reused when the size matches). Takes 8- and 16-bit grey images, interlaced or not;
/// returns false for other layouts (colour, palette, grey with alpha, grey below 8 bits), which the caller
/// decodes with OpenCV so that every layout keeps OpenCV's conversions. Throws InputError naming `path` if
/// libspng rejects the file (truncated, bad checksum, oversized).
bool decode_grey_png(const std::vector<unsigned char>& bytes, const std::string& path, cv::Mat& out);

}  // namespace grainflow::tracking::detail
