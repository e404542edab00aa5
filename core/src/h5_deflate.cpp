// SPDX-License-Identifier: MIT
#include "h5_deflate.hpp"

#include <H5Dpublic.h>
#include <H5Ppublic.h>
#include <isa-l/igzip_lib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace grainflow::detail {

namespace {

/// libhdf5's shuffle: byte k of every value, then byte k+1 of every value, ... (the layout its H5Z_FILTER_SHUFFLE
/// undoes on read).
void shuffle_bytes(const std::uint8_t* in, std::size_t values, std::size_t value_bytes, std::uint8_t* out) {
  for (std::size_t b = 0; b < value_bytes; ++b) {
    std::uint8_t* lane = out + b * values;
    for (std::size_t i = 0; i < values; ++i) lane[i] = in[i * value_bytes + b];
  }
}

/// One zlib stream (header, deflate, Adler-32: what libhdf5's deflate filter inflates) of `in`, into `out`.
std::size_t deflate_zlib(const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out,
                         std::vector<std::uint8_t>& level_buffer) {
  // Stored blocks bound the worst case: 5 bytes per 64 kB block, plus the zlib header and trailer.
  out.resize(in.size() + in.size() / 16384 * 5 + 64);
  isal_zstream s;
  isal_deflate_stateless_init(&s);
  s.level = 1;
  s.level_buf = level_buffer.data();
  s.level_buf_size = static_cast<std::uint32_t>(level_buffer.size());
  s.gzip_flag = IGZIP_ZLIB;
  s.next_in = const_cast<std::uint8_t*>(in.data());
  s.avail_in = static_cast<std::uint32_t>(in.size());
  s.next_out = out.data();
  s.avail_out = static_cast<std::uint32_t>(out.size());
  s.end_of_stream = 1;
  s.flush = NO_FLUSH;
  const int status = isal_deflate_stateless(&s);
  if (status != COMP_OK) throw std::runtime_error("ISA-L deflate failed with status " + std::to_string(status));
  return s.total_out;
}

}  // namespace

void set_shuffle_deflate(hid_t dcpl, std::size_t chunk_values) {
  const hsize_t chunk[1] = {chunk_values};
  if (H5Pset_chunk(dcpl, 1, chunk) < 0 || H5Pset_shuffle(dcpl) < 0 || H5Pset_deflate(dcpl, 1) < 0)
    throw std::runtime_error("libhdf5 refused the chunked, shuffled, deflated layout");
}

void write_shuffled_deflated(hid_t dataset, const void* data, std::size_t count, std::size_t value_bytes,
                             std::size_t chunk_values) {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  std::vector<std::uint8_t> plain(chunk_values * value_bytes), shuffled(plain.size()), packed;
  std::vector<std::uint8_t> level_buffer(ISAL_DEF_LVL1_DEFAULT);
  for (std::size_t first = 0; first < count; first += chunk_values) {
    const std::size_t n = std::min(chunk_values, count - first);
    std::memcpy(plain.data(), bytes + first * value_bytes, n * value_bytes);
    std::fill(plain.begin() + static_cast<std::ptrdiff_t>(n * value_bytes), plain.end(), std::uint8_t{0});
    shuffle_bytes(plain.data(), chunk_values, value_bytes, shuffled.data());
    const std::size_t size = deflate_zlib(shuffled, packed, level_buffer);
    const hsize_t offset[1] = {first};
    // Filter mask 0: both filters were applied, so a reader runs both in reverse.
    if (H5Dwrite_chunk(dataset, H5P_DEFAULT, 0, offset, size, packed.data()) < 0)
      throw std::runtime_error("libhdf5 refused chunk " + std::to_string(first / chunk_values) + " of a dataset");
  }
}

}  // namespace grainflow::detail
