// SPDX-License-Identifier: MIT
#pragma once
// Reading and writing single images. Inside the pipeline an image is float32 grey in [0, 1]; on disk it is
// 8- or 16-bit PNG/TIFF/BMP/JPEG (reading also accepts colour and RGBA, converted to grey).
#include <cstddef>
#include <filesystem>
#include <string>

#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

/// Read one image file to grey float32 in [0, 1]: 8-bit values / 255, 16-bit / 65535, float files as they are;
/// BGR/BGRA converted to grey by OpenCV's luma weights (alpha dropped). Throws InputError naming the file if it
/// is missing, unreadable, truncated or of an unsupported type.
Image read_image(const std::filesystem::path& path);

/// Pixel type of an image held in memory (image_from_grey).
enum class GreyType { u8, u16, f32 };

/// Convert grey pixels held in memory (a numpy array, a camera SDK's buffer) as `read_image` converts a file's:
/// 8-bit values / 255, 16-bit / (2^sixteen_bit_depth − 1) clamped to 1, float32 as they are (they must be in
/// [0, 1]), so that the same pixels give the same intensities bit for bit however they arrive. `pixels` holds
/// `height` rows of `width` values, `row_stride_bytes` apart. Throws InputError naming `what` for a float value
/// outside [0, 1] or a bad size.
Image image_from_grey(const void* pixels, int width, int height, std::size_t row_stride_bytes, GreyType type,
                      const std::string& what, int sixteen_bit_depth = 16);

/// Write `image` (values clamped to [0, 1]) as an 8- or 16-bit grey image; the format follows the extension
/// (.png, .tif/.tiff; .bmp/.jpg 8-bit only). Atomic: written to a temporary sibling, then renamed.
/// Throws InputError if the extension or bit depth is unsupported or the path cannot be written.
void write_image(const Image& image, const std::filesystem::path& path, int bits = 8);

}  // namespace grainflow::tracking
