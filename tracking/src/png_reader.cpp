// SPDX-License-Identifier: MIT
#include "png_reader.hpp"

#include <isa-l/crc.h>
#include <isa-l/igzip_lib.h>
#include <spng.h>

#include <bit>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <memory>

#include "grainflow/core/errors.hpp"
#include "png_unfilter.hpp"

namespace grainflow::tracking::detail {

namespace {
struct CtxDeleter {
  void operator()(spng_ctx* c) const { spng_ctx_free(c); }
};

// Frames larger than this are not camera frames but a corrupt or hostile header: refuse before allocating.
constexpr std::uint32_t max_side_px = 1u << 16;
// DEFLATE's densest code is a 258-byte match in 1 + 1 bits, so no stream inflates more than ~1032-fold: an
// image that needs more from its IDAT bytes is truncated, found before its buffer is allocated.
constexpr std::size_t max_inflate_ratio = 1040;

std::uint32_t be32(const unsigned char* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}

// PNG stores 16-bit samples big-endian.
void big_endian_to_host(cv::Mat& m) {
  if constexpr (std::endian::native == std::endian::little) {
    auto* p = reinterpret_cast<std::uint16_t*>(m.data);
    for (std::size_t i = 0, n = m.total(); i < n; ++i) p[i] = std::uint16_t(p[i] >> 8 | p[i] << 8);
  }
}

// What the fast path decodes: a non-interlaced 8- or 16-bit grey image.
struct GreyLayout {
  std::size_t width = 0, height = 0;
  int pixel_bytes = 0;  // 1 or 2
  std::size_t row_bytes() const { return width * std::size_t(pixel_bytes); }
};

bool read_ihdr(const unsigned char* data, std::uint32_t length, GreyLayout& layout) {
  if (length != 13) return false;
  const std::uint32_t w = be32(data), h = be32(data + 4);
  const int depth = data[8], colour = data[9], compression = data[10], filter = data[11], interlace = data[12];
  if (w == 0 || h == 0 || w > max_side_px || h > max_side_px) return false;
  if (colour != 0 || (depth != 8 && depth != 16) || compression != 0 || filter != 0 || interlace != 0) return false;
  layout = GreyLayout{w, h, depth / 8};
  return true;
}

// Walks the chunks for the fast path: IHDR first (a layout it takes), every chunk whole with its CRC right
// (PNG's CRC-32 is gzip's, so ISA-L's), one run of IDAT chunks, no critical chunk but IHDR, IDAT and IEND,
// nothing after IEND. Ancillary chunks are skipped unread: OpenCV, like libpng, ignores them for grey frames
// (no gamma, no transparency). Copies the IDAT payloads, one zlib stream, into `idat`. Returns false for
// anything else, which libspng then decodes or rejects with its own message.
bool scan_chunks(const std::vector<unsigned char>& bytes, GreyLayout& layout, std::vector<unsigned char>& idat) {
  idat.clear();
  bool seen_ihdr = false, idat_done = false;
  for (std::size_t at = 8; at + 12 <= bytes.size();) {
    const unsigned char* chunk = bytes.data() + at;
    const std::uint32_t length = be32(chunk);
    if (length > bytes.size() - at - 12) return false;  // truncated
    if (crc32_gzip_refl(0, chunk + 4, length + 4) != be32(chunk + 8 + length)) return false;
    const bool is_idat = std::memcmp(chunk + 4, "IDAT", 4) == 0;
    for (int k = 4; k < 8; ++k)  // chunk types are four ASCII letters: any other is libspng's to judge
      if (!std::isalpha(chunk[k])) return false;
    if (!seen_ihdr) {
      if (std::memcmp(chunk + 4, "IHDR", 4) != 0 || !read_ihdr(chunk + 8, length, layout)) return false;
      seen_ihdr = true;
    } else if (is_idat) {
      if (idat_done) return false;  // IDAT chunks must be consecutive
      idat.insert(idat.end(), chunk + 8, chunk + 8 + length);
    } else if (std::memcmp(chunk + 4, "IEND", 4) == 0) {
      return !idat.empty() && at + 12 + length == bytes.size();
    } else if (!(chunk[4] & 0x20)) {
      return false;  // a critical chunk (upper-case first letter) the fast path does not know, or PLTE
    }
    idat_done = idat_done || (!is_idat && !idat.empty());
    at += 12 + length;
  }
  return false;  // no IEND
}

// One-shot inflate of a whole zlib stream into exactly `out.size()` bytes, Adler-32 checked.
bool inflate_exact(const std::vector<unsigned char>& in, std::vector<unsigned char>& out) {
  if (in.size() > UINT32_MAX || out.size() > UINT32_MAX) return false;
  // ISA-L's state holds its Huffman tables and a 64 KiB window: ~75 KB, kept per thread.
  thread_local const std::unique_ptr<inflate_state> state = std::make_unique<inflate_state>();
  isal_inflate_init(state.get());
  state->crc_flag = ISAL_ZLIB;  // zlib header and Adler-32 trailer, checked
  state->next_in = const_cast<unsigned char*>(in.data());
  state->avail_in = std::uint32_t(in.size());
  state->next_out = out.data();
  state->avail_out = std::uint32_t(out.size());
  const int err = isal_inflate(state.get());
  return err == ISAL_DECOMP_OK && state->block_state == ISAL_BLOCK_FINISH && state->avail_out == 0;
}

// Refuses, before its buffer is allocated, an image whose `raw_bytes` could not inflate from `compressed_bytes`.
void check_inflatable(std::size_t raw_bytes, std::size_t compressed_bytes, std::size_t width, std::size_t height,
                      const std::string& path) {
  if (raw_bytes / max_inflate_ratio > compressed_bytes)
    throw InputError(path + ": the PNG has at most " + std::to_string(compressed_bytes) +
                     " bytes of image data, too few for " + std::to_string(width) + " x " + std::to_string(height) +
                     " pixels; the file is truncated or corrupt: copy it again");
}

// The fast path: IDAT inflated in one call into a buffer of the size IHDR gives, then our own unfiltering.
// False (nothing decided) for any file it does not take or any fault it meets; libspng then has the last word.
bool decode_fast(const std::vector<unsigned char>& bytes, const std::string& path, cv::Mat& out) {
  // Per thread and reused: a 2000 × 830 frame's 1.2 MB of IDAT and 1.7 MB of filtered rows.
  thread_local std::vector<unsigned char> idat, raw;
  GreyLayout layout;
  if (!scan_chunks(bytes, layout, idat)) return false;
  const std::size_t raw_bytes = layout.height * (layout.row_bytes() + 1);
  check_inflatable(raw_bytes, idat.size(), layout.width, layout.height, path);
  raw.resize(raw_bytes);
  if (!inflate_exact(idat, raw)) return false;
  out.create(int(layout.height), int(layout.width), layout.pixel_bytes == 2 ? CV_16UC1 : CV_8UC1);
  if (!unfilter_rows(raw.data(), layout.height, layout.row_bytes(), layout.pixel_bytes, out.data)) return false;
  if (layout.pixel_bytes == 2) big_endian_to_host(out);
  return true;
}

// The general path: libspng decodes (and validates) everything the fast path leaves to it.
bool decode_with_libspng(const std::vector<unsigned char>& bytes, const std::string& path, cv::Mat& out) {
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
  // The whole file bounds its image data (interlaced images inflate to a little more than one row per row).
  check_inflatable(std::size_t(ihdr.width) * ihdr.height * (sixteen ? 2 : 1), bytes.size(), ihdr.width, ihdr.height,
                   path);
  out.create(int(ihdr.height), int(ihdr.width), sixteen ? CV_16UC1 : CV_8UC1);
  // SPNG_FMT_RAW: the samples as stored, without transparency or gamma (OpenCV applies neither to grey).
  std::size_t size = 0;
  err = spng_decoded_image_size(ctx.get(), SPNG_FMT_RAW, &size);
  if (!err && size != out.total() * out.elemSize()) err = SPNG_EOVERFLOW;
  if (!err) err = spng_decode_image(ctx.get(), out.data, size, SPNG_FMT_RAW, 0);
  if (err) fail(err);
  if (sixteen) big_endian_to_host(out);
  return true;
}

}  // namespace

bool is_png(const std::vector<unsigned char>& bytes) {
  static constexpr unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return bytes.size() >= 8 && std::memcmp(bytes.data(), signature, 8) == 0;
}

PngDecoder decode_grey_png(const std::vector<unsigned char>& bytes, const std::string& path, cv::Mat& out) {
  if (decode_fast(bytes, path, out)) return PngDecoder::fast;
  return decode_with_libspng(bytes, path, out) ? PngDecoder::libspng : PngDecoder::none;
}

}  // namespace grainflow::tracking::detail
