// SPDX-License-Identifier: MIT
#pragma once
// Private: PNG's five row filters undone (PNG specification, section 9 "Filtering"), for the fast grey decoder.
#include <cstddef>
#include <cstdint>

namespace grainflow::tracking::detail {

/// Undoes the filters of a non-interlaced image. `raw` holds `rows` rows of 1 filter-type byte followed by
/// `row_bytes` filtered bytes, as inflated from IDAT; the unfiltered rows go to `out` (`rows` × `row_bytes`
/// bytes, contiguous). `pixel_bytes` is the bytes of one whole pixel (1 for 8-bit grey, 2 for 16-bit), the
/// distance to the "left" byte of the Sub, Average and Paeth filters. Returns false, with `out` partly
/// written, at a filter-type byte outside 0–4 (a corrupt stream).
bool unfilter_rows(const std::uint8_t* raw, std::size_t rows, std::size_t row_bytes, int pixel_bytes,
                   std::uint8_t* out);

}  // namespace grainflow::tracking::detail
