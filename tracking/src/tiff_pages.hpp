// SPDX-License-Identifier: MIT
#pragma once
// Private: the pages of a multi-page TIFF read in one pass through the file (libtiff), one page at a time.
#include <cstddef>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace grainflow::tracking::detail {

/// Opens a TIFF once and reads its pages in order: reading page k after page j < k only walks the directories in
/// between (OpenCV's imreadmulti re-opens the file and walks from the first page every time).
class TiffPages {
 public:
  /// Throws InputError naming `path` if it cannot be opened as a TIFF.
  explicit TiffPages(const std::string& path);
  ~TiffPages();
  TiffPages(TiffPages&&) noexcept;
  TiffPages& operator=(TiffPages&&) noexcept;

  /// Number of pages (directories).
  std::size_t pages() const { return pages_; }
  /// Decode page `index` into `out` (CV_8U or CV_16U, 1 or 3 channels in BGR order, or 4 in BGRA). Returns
  /// false where libtiff's strip reader does not apply (tiled, planar-separate, palette, other sample sizes):
  /// the caller then falls back to OpenCV for that page. Throws InputError naming the page on a read error.
  bool read(std::size_t index, cv::Mat& out);

 private:
  struct Handle;
  std::unique_ptr<Handle> h_;
  std::string path_;
  std::size_t pages_ = 0;
};

}  // namespace grainflow::tracking::detail
