// SPDX-License-Identifier: MIT
#include "png_reader.hpp"

#include <spng.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <memory>

#include "grainflow/core/errors.hpp"

namespace grainflow::tracking::detail {

namespace {
struct CtxDeleter {
  void operator()(spng_ctx* c) const { spng_ctx_free(c); }
};

// Frames larger than this are not camera frames but a corrupt or hostile header: refuse before allocating.
constexpr std::uint32_t max_side_px = 1u << 16;
}  // namespace

bool is_png(const std::vector<unsigned char>& bytes) {
  static constexpr unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return bytes.size() >= 8 && std::memcmp(bytes.data(), signature, 8) == 0;
}

bool decode_grey_png(const std::vector<unsigned char>& bytes, const std::string& path, cv::Mat& out) {
  std::unique_ptr<spng_ctx, CtxDeleter> ctx(spng_ctx_new(0));
  if (!ctx) throw std::bad_alloc();
  auto fail = [&](int err) {
    throw InputError(path + ": cannot decode the PNG (" + spng_strerror(err) +
                     "; the file is truncated or corrupt: copy it again)");
  };
  int err = spng_set_png_buffer(ctx.get(), bytes.data(), bytes.size());
  if (!err) err = spng_set_image_limits(ctx.get(), max_side_px, max_side_px);
  spng_ihdr ihdr{};
  if (!err) err = spng_get_ihdr(ctx.get(), &ihdr);
  if (err) fail(err);
  if (ihdr.color_type != SPNG_COLOR_TYPE_GRAYSCALE || (ihdr.bit_depth != 8 && ihdr.bit_depth != 16)) return false;
  const bool sixteen = ihdr.bit_depth == 16;
  out.create(int(ihdr.height), int(ihdr.width), sixteen ? CV_16UC1 : CV_8UC1);
  // SPNG_FMT_RAW: the samples as stored, without transparency or gamma (OpenCV applies neither to grey).
  std::size_t size = 0;
  err = spng_decoded_image_size(ctx.get(), SPNG_FMT_RAW, &size);
  if (!err && size != out.total() * out.elemSize()) err = SPNG_EOVERFLOW;
  if (!err) err = spng_decode_image(ctx.get(), out.data, size, SPNG_FMT_RAW, 0);
  if (err) fail(err);
  if (sixteen && std::endian::native == std::endian::little) {  // PNG stores 16-bit samples big-endian
    auto* p = reinterpret_cast<std::uint16_t*>(out.data);
    for (std::size_t i = 0, n = out.total(); i < n; ++i) p[i] = std::uint16_t(p[i] >> 8 | p[i] << 8);
  }
  return true;
}

}  // namespace grainflow::tracking::detail
