// SPDX-License-Identifier: MIT
#pragma once
// Private to core: 1-D datasets whose chunks are shuffled and deflated here, with ISA-L, and written
// ready-made (H5Dwrite_chunk). The dataset declares libhdf5's standard shuffle + deflate filters, so every HDF5
// reader (h5py, MATLAB, h5dump, grainflow) reads it back through its own filters. On tracks.h5's columns this
// is 14x faster than libhdf5's zlib at level 1, and the shuffle makes the file smaller (docs/BENCHMARKS.md,
// "tracks.h5 compression").
#include <H5Ipublic.h>
#include <H5public.h>

#include <cstddef>

namespace grainflow::detail {

/// Values per chunk of a compressed 1-D dataset (512 kB of doubles): large enough for deflate, small enough
/// that a reader of a few rows inflates little.
constexpr std::size_t kChunkValues = 65536;

/// Sets chunking (`chunk_values` per chunk), shuffle and deflate on a dataset creation property list.
void set_shuffle_deflate(hid_t dcpl, std::size_t chunk_values);

/// Writes `count` values of `value_bytes` each to `dataset`, created 1-D with `count` values and
/// set_shuffle_deflate(`chunk_values`): every chunk, the last one padded with zeros (libhdf5 stores edge chunks
/// whole), shuffled, deflated at ISA-L's level 1 and written through H5Dwrite_chunk. Throws std::runtime_error
/// if libhdf5 refuses a chunk (the caller's file is then not committed).
void write_shuffled_deflated(hid_t dataset, const void* data, std::size_t count, std::size_t value_bytes,
                             std::size_t chunk_values);

}  // namespace grainflow::detail
