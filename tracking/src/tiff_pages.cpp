// SPDX-License-Identifier: MIT
#include "tiff_pages.hpp"

#include <tiffio.h>

#include <opencv2/imgproc.hpp>

#include <mutex>

#include "grainflow/core/errors.hpp"

namespace grainflow::tracking::detail {

struct TiffPages::Handle {
  TIFF* tif = nullptr;
  std::size_t current = 0;  // directory libtiff is at
  ~Handle() {
    if (tif) TIFFClose(tif);
  }
};

TiffPages::TiffPages(const std::string& path) : h_(std::make_unique<Handle>()), path_(path) {
  // libtiff reports unknown tags and the like on stderr; what matters comes back as an InputError. The handlers
  // are process-wide: set once, not raced by frames decoded on several threads.
  static std::once_flag quiet;
  std::call_once(quiet, [] {
    TIFFSetWarningHandler(nullptr);
    TIFFSetErrorHandler(nullptr);
  });
  h_->tif = TIFFOpen(path.c_str(), "r");
  if (!h_->tif) throw InputError(path + ": cannot read the TIFF (not a TIFF, or truncated)");
  pages_ = TIFFNumberOfDirectories(h_->tif);
  if (!TIFFSetDirectory(h_->tif, 0)) throw InputError(path + ": cannot read the TIFF's first page");
  h_->current = 0;
}

TiffPages::~TiffPages() = default;
TiffPages::TiffPages(TiffPages&&) noexcept = default;
TiffPages& TiffPages::operator=(TiffPages&&) noexcept = default;

bool TiffPages::read(std::size_t index, cv::Mat& out) {
  TIFF* tif = h_->tif;
  const std::string name = path_ + " page " + std::to_string(index);
  if (index >= pages_) throw InputError(name + ": beyond the last page (" + std::to_string(pages_) + " pages)");
  if (index < h_->current) {
    if (!TIFFSetDirectory(tif, tdir_t(index))) throw InputError(name + ": cannot find the page");
    h_->current = index;
  }
  while (h_->current < index) {
    if (!TIFFReadDirectory(tif)) throw InputError(name + ": cannot find the page (truncated file?)");
    ++h_->current;
  }
  uint32_t width = 0, height = 0;
  uint16_t bits = 0, spp = 1, planar = PLANARCONFIG_CONTIG, photometric = PHOTOMETRIC_MINISBLACK, format = 1;
  TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &height);
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric);
  const bool grey = photometric == PHOTOMETRIC_MINISBLACK && spp == 1;
  const bool colour = photometric == PHOTOMETRIC_RGB && (spp == 3 || spp == 4);
  if (TIFFIsTiled(tif) || planar != PLANARCONFIG_CONTIG || (bits != 8 && bits != 16) || format != SAMPLEFORMAT_UINT ||
      !(grey || colour) || width == 0 || height == 0)
    return false;
  const int depth = bits == 8 ? CV_8U : CV_16U;
  out.create(int(height), int(width), CV_MAKETYPE(depth, int(spp)));
  const tmsize_t row_bytes = tmsize_t(out.step[0]);
  if (TIFFScanlineSize(tif) != row_bytes) return false;
  for (uint32_t y = 0; y < height; ++y)
    if (TIFFReadScanline(tif, out.ptr(int(y)), y, 0) < 0)
      throw InputError(name + ": cannot read row " + std::to_string(y) + " (truncated or corrupt)");
  if (spp == 3) cv::cvtColor(out, out, cv::COLOR_RGB2BGR);
  if (spp == 4) cv::cvtColor(out, out, cv::COLOR_RGBA2BGRA);
  return true;
}

}  // namespace grainflow::tracking::detail
