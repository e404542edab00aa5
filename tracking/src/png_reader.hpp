// SPDX-License-Identifier: MIT
#pragma once
// Private: grey PNGs decoded without OpenCV's image codecs (whose start-up, through GDAL and the other formats
// it links, costs more than decoding twenty frames). The common frame (non-interlaced 8- or 16-bit grey) is
// inflated in one call by ISA-L, about twice as fast as zlib (docs/BENCHMARKS.md, "Decode throughput"), and
// unfiltered here; libspng decodes the rest and rejects damaged files.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace grainflow::tracking::detail {

/// True if `bytes` start with the PNG signature.
bool is_png(const std::vector<unsigned char>& bytes);

/// Decode the PNG held in `bytes` (read from `path`, which names it in errors) into `out` (CV_8UC1 or CV_16UC1,
/// host byte order, buffer reused when the size matches). Takes 8- and 16-bit grey images, interlaced or not;
/// returns `none` for other layouts (colour, palette, grey with alpha, grey below 8 bits), which the caller
/// decodes with OpenCV so that every layout keeps OpenCV's conversions. The pixels are those libspng and
/// OpenCV decode, bit for bit. Throws InputError naming `path` if the file is truncated or corrupt (a chunk's
/// CRC, the zlib stream or its Adler-32, a filter type, too little image data for the header's size).
/// Returns which decoder took the file, `none` for a layout left to the caller.
enum class PngDecoder { none, fast, libspng };
PngDecoder decode_grey_png(const std::vector<unsigned char>& bytes, const std::string& path, cv::Mat& out);

}  // namespace grainflow::tracking::detail
