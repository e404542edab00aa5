// SPDX-License-Identifier: MIT
#include "png_unfilter.hpp"

#include <cstdlib>
#include <cstring>
#include <vector>

namespace grainflow::tracking::detail {

namespace {

enum class Filter : std::uint8_t { none = 0, sub = 1, up = 2, average = 3, paeth = 4 };

// The Paeth predictor of the specification (9.4), which picks the neighbour nearest to a + b − c with ties
// going to a, then b; written with the distances expanded so that no intermediate needs more than an int.
inline std::uint8_t paeth(int a, int b, int c) {
  const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
  return std::uint8_t(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

// One row; `prev` is the unfiltered row above (zeros above the first row, as the specification says).
// Templated on the pixel size so that the "left" distance is a constant: the serial filters (Sub, Average,
// Paeth) then keep `P` independent byte chains in registers.
template <int P>
void unfilter_row(Filter f, const std::uint8_t* src, const std::uint8_t* prev, std::uint8_t* out, std::size_t n) {
  switch (f) {
    case Filter::none:
      std::memcpy(out, src, n);
      return;
    case Filter::sub:
      for (std::size_t i = 0; i < n && i < std::size_t(P); ++i) out[i] = src[i];
      for (std::size_t i = P; i < n; ++i) out[i] = std::uint8_t(src[i] + out[i - P]);
      return;
    case Filter::up:
      for (std::size_t i = 0; i < n; ++i) out[i] = std::uint8_t(src[i] + prev[i]);
      return;
    case Filter::average:
      for (std::size_t i = 0; i < n && i < std::size_t(P); ++i) out[i] = std::uint8_t(src[i] + (prev[i] >> 1));
      for (std::size_t i = P; i < n; ++i) out[i] = std::uint8_t(src[i] + ((out[i - P] + prev[i]) >> 1));
      return;
    case Filter::paeth:
      // With no left neighbour a = c = 0, where the predictor gives b: the Up filter.
      for (std::size_t i = 0; i < n && i < std::size_t(P); ++i) out[i] = std::uint8_t(src[i] + prev[i]);
      for (std::size_t i = P; i < n; ++i) out[i] = std::uint8_t(src[i] + paeth(out[i - P], prev[i], prev[i - P]));
      return;
  }
}

template <int P>
bool unfilter_all(const std::uint8_t* raw, std::size_t rows, std::size_t row_bytes, std::uint8_t* out) {
  const std::vector<std::uint8_t> zeros(row_bytes, 0);
  const std::uint8_t* prev = zeros.data();
  for (std::size_t y = 0; y < rows; ++y) {
    const std::uint8_t* line = raw + y * (row_bytes + 1);
    if (line[0] > std::uint8_t(Filter::paeth)) return false;
    std::uint8_t* dst = out + y * row_bytes;
    unfilter_row<P>(Filter(line[0]), line + 1, prev, dst, row_bytes);
    prev = dst;
  }
  return true;
}

}  // namespace

bool unfilter_rows(const std::uint8_t* raw, std::size_t rows, std::size_t row_bytes, int pixel_bytes,
                   std::uint8_t* out) {
  switch (pixel_bytes) {
    case 1:
      return unfilter_all<1>(raw, rows, row_bytes, out);
    case 2:
      return unfilter_all<2>(raw, rows, row_bytes, out);
    default:
      return false;
  }
}

}  // namespace grainflow::tracking::detail
