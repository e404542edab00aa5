// SPDX-License-Identifier: MIT
#pragma once
// Reading and writing single images. Inside the pipeline an image is float32 grey in [0, 1]; on disk it is
// 8- or 16-bit PNG/TIFF/BMP/JPEG (reading also accepts colour and RGBA, converted to grey).
#include <filesystem>

#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

/// Read one image file to grey float32 in [0, 1]: 8-bit values / 255, 16-bit / 65535, float files as they are;
/// BGR/BGRA converted to grey by OpenCV's luma weights (alpha dropped). Throws InputError naming the file if it
/// is missing, unreadable, truncated or of an unsupported type.
Image read_image(const std::filesystem::path& path);

/// Write `image` (values clamped to [0, 1]) as an 8- or 16-bit grey image; the format follows the extension
/// (.png, .tif/.tiff; .bmp/.jpg 8-bit only). Atomic: written to a temporary sibling, then renamed.
/// Throws InputError if the extension or bit depth is unsupported or the path cannot be written.
void write_image(const Image& image, const std::filesystem::path& path, int bits = 8);

}  // namespace grainflow::tracking
