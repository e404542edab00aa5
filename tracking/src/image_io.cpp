// SPDX-License-Identifier: MIT
#include "grainflow/tracking/image_io.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <vector>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "image_io_cv.hpp"
#include "opencv_io.hpp"
#include "png_reader.hpp"
#include "tiff_pages.hpp"

namespace grainflow::tracking {
namespace detail {

int sixteen_bit_depth_of(const cv::Mat& mat) {
  if (mat.depth() != CV_16U) return 16;
  double lo = 0, hi = 0;
  cv::minMaxLoc(mat.reshape(1), &lo, &hi);
  for (int bits : {12, 14})
    if (hi <= double((1 << bits) - 1)) return bits;
  return 16;
}

void mat_to_image(const cv::Mat& mat, Image& out, const std::string& what, int sixteen_bit_depth) {
  cv::Mat grey;
  switch (mat.channels()) {
    case 1:
      grey = mat;
      break;
    case 3:
      cv::cvtColor(mat, grey, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(mat, grey, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw InputError(what + ": unsupported image with " + std::to_string(mat.channels()) +
                       " channels; use grey, RGB or RGBA images");
  }
  double scale = 1.0;
  switch (grey.depth()) {
    case CV_8U:
      scale = 1.0 / 255.0;
      break;
    case CV_16U:
      scale = 1.0 / double((1 << sixteen_bit_depth) - 1);
      break;
    case CV_32F:
      scale = 1.0;
      break;
    default:
      throw InputError(what +
                       ": unsupported pixel type (only 8-bit, 16-bit unsigned and 32-bit float images "
                       "are read); convert the frames to 8- or 16-bit");
  }
  out.width = grey.cols;
  out.height = grey.rows;
  out.pixels.resize(std::size_t(grey.cols) * std::size_t(grey.rows));
  cv::Mat dst = as_mat(out);
  grey.convertTo(dst, CV_32F, scale);
  GF_ASSERT(dst.data == reinterpret_cast<uchar*>(out.pixels.data()));
  if (grey.depth() == CV_16U && sixteen_bit_depth < 16) cv::min(dst, 1.0, dst);  // values past the depth saturate
  if (grey.depth() == CV_32F) {
    // Float frames are taken as they are, so they must already be intensities in [0, 1]: a value of 6e37 would
    // overflow the band-pass into NaN and undefined float-to-int conversions downstream.
    for (std::size_t i = 0; i < out.pixels.size(); ++i) {
      const float v = out.pixels[i];
      if (!std::isfinite(v) || v < -1.0f || v > 2.0f)
        throw InputError(what + ": a 32-bit float image must hold intensities in [0, 1], pixel (" +
                         std::to_string(i % std::size_t(out.width)) + ", " +
                         std::to_string(i / std::size_t(out.width)) + ") is " + std::to_string(v) +
                         "; rescale the frames or convert them to 8- or 16-bit");
    }
  }
}

namespace {
// The first 8 bytes, or the whole file once it is known not to be a TIFF.
bool read_bytes(const std::string& path, std::vector<unsigned char>& buffer, bool whole) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return false;
  std::size_t size = 8;
  if (whole) {
    file.seekg(0, std::ios::end);
    size = std::size_t(file.tellg());
    file.seekg(0);
  }
  buffer.resize(size);
  file.read(reinterpret_cast<char*>(buffer.data()), std::streamsize(size));
  buffer.resize(std::size_t(file.gcount()));
  return true;
}

bool is_tiff_signature(const std::vector<unsigned char>& b) {
  return b.size() >= 4 && ((b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0) ||
                           (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42));
}
}  // namespace

void decode_file(const std::string& path, cv::Mat& out, std::vector<unsigned char>& buffer) {
  // By content, not extension, as OpenCV does: a JPEG named .png still reads.
  if (read_bytes(path, buffer, false) && is_tiff_signature(buffer)) {
    TiffPages tiff(path);
    if (tiff.read(0, out)) return;
  } else if (read_bytes(path, buffer, true) && is_png(buffer)) {
    if (decode_grey_png(buffer, path, out) != PngDecoder::none) return;
  }
  out = opencv_io::table().imread(path);
}

}  // namespace detail

namespace {
std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}
}  // namespace

Image read_image(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string() + ": no such image file");
  cv::Mat mat;
  std::vector<unsigned char> buffer;
  try {
    detail::decode_file(path.string(), mat, buffer);
  } catch (const cv::Exception& e) {
    throw InputError(path.string() + ": cannot decode the image (" + e.msg + ")");
  }
  if (mat.empty())
    throw InputError(path.string() + ": cannot read the image (truncated, corrupt or not an image file)");
  Image image;
  detail::mat_to_image(mat, image, path.string());
  return image;
}

Image image_from_grey(const void* pixels, int width, int height, std::size_t row_stride_bytes, GreyType type,
                      const std::string& what, int sixteen_bit_depth) {
  const std::size_t value_bytes = type == GreyType::u8 ? 1 : type == GreyType::u16 ? 2 : 4;
  if (width < 1 || height < 1 || !pixels)
    throw InputError(what + ": an image needs at least 1 x 1 pixels, not " + std::to_string(width) + " x " +
                     std::to_string(height));
  if (row_stride_bytes < value_bytes * std::size_t(width) || row_stride_bytes % value_bytes != 0)
    throw InputError(what + ": rows are " + std::to_string(row_stride_bytes) + " bytes apart, fewer than a row of " +
                     std::to_string(width) + " values or not a whole number of values; pass a C-contiguous array");
  if (sixteen_bit_depth < 1 || sixteen_bit_depth > 16)
    throw InputError(what + ": the 16-bit depth must be in [1, 16] bits, not " + std::to_string(sixteen_bit_depth));
  const int cv_type = type == GreyType::u8 ? CV_8UC1 : type == GreyType::u16 ? CV_16UC1 : CV_32FC1;
  // A header over the caller's pixels (no copy); mat_to_image reads it once into the float image.
  const cv::Mat mat(height, width, cv_type, const_cast<void*>(pixels), row_stride_bytes);
  Image image;
  detail::mat_to_image(mat, image, what, sixteen_bit_depth);
  return image;
}

void write_image(const Image& image, const std::filesystem::path& path, int bits) {
  const std::string ext = lower_extension(path);
  const bool sixteen_ok = ext == ".png" || ext == ".tif" || ext == ".tiff";
  const bool known = sixteen_ok || ext == ".bmp" || ext == ".jpg" || ext == ".jpeg";
  if (!known) throw InputError(path.string() + ": unsupported image extension; use .png, .tif, .bmp or .jpg");
  if (bits != 8 && bits != 16)
    throw InputError(path.string() + ": bit depth must be 8 or 16, not " + std::to_string(bits));
  if (bits == 16 && !sixteen_ok) throw InputError(path.string() + ": 16-bit output needs .png or .tif");
  if (image.empty() || image.width <= 0 || image.height <= 0)
    throw InputError(path.string() + ": cannot write an empty image");
  cv::Mat src = detail::as_mat(image);
  cv::Mat out;
  const double full = bits == 16 ? 65535.0 : 255.0;
  // convertTo saturates, which clamps values outside [0, 1]; NaN would be undefined, so zero it first.
  cv::Mat clean = src.clone();
  cv::patchNaNs(clean, 0.0);
  clean.convertTo(out, bits == 16 ? CV_16U : CV_8U, full);
  std::vector<uchar> bytes;
  try {
    if (!opencv_io::table().imencode(ext, out, bytes)) throw InputError(path.string() + ": cannot encode the image");
  } catch (const cv::Exception& e) {
    throw InputError(path.string() + ": cannot encode the image (" + e.msg + ")");
  }
  AtomicOutput atomic(path);
  {
    std::ofstream file(atomic.temp_path(), std::ios::binary);
    file.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!file) throw InputError(path.string() + ": cannot write the image (disk full or not writable?)");
  }
  atomic.commit();
}

}  // namespace grainflow::tracking
