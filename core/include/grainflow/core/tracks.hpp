// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>
#include "grainflow/core/paper.hpp"

namespace grainflow {

/// The tracker's output, column-wise, as stored in `tracks.h5` (group `/tracks`) and the trackpy-named CSV.
/// Rows are sorted by (frame, particle). Positions in px, image coordinates (x = column, y = row downwards,
/// origin at the centre of pixel (0,0)). Velocities in px/frame, NaN where undefined.
struct TrackTable {
  std::vector<long long> frame;
  std::vector<long long> particle;  ///< −1 = unlinked
  std::vector<double> x, y;         ///< px
  std::vector<double> mass, size, ecc, signal, raw_mass, ep;
  std::vector<double> u, v;  ///< px/frame

  double pixel_size_mm = paper::kPixelSizeMm;
  double fps = paper::kFps;
  double punch_speed_mm_s = 0.0;
  std::string config;  ///< YAML actually used

  std::size_t rows() const { return x.size(); }
  /// Append one row; unspecified columns NaN.
  void push_back(long long frame_index, long long particle_id, double x_px, double y_px);
  /// Throws std::logic_error if column lengths differ.
  void check_consistent() const;
  /// Sort rows by (frame, particle).
  void sort();
};

/// Check a table built in memory (e.g. from a DataFrame) as the readers check a file: equal column lengths,
/// frame and particle whole numbers in range, x and y finite, other columns NaN or finite, the attributes in
/// range. Throws InputError "'<source>': column 'x', row 3: ...; <advice>".
void validate_tracks(const TrackTable& table, const std::string& source, const std::string& advice);

/// Column names of `/tracks` and of the CSV, in order.
const std::vector<std::string>& track_columns();

/// A column of doubles of a TrackTable: its name in `/tracks` and the CSV, and the member that holds it.
struct TrackDoubleColumn {
  const char* name;
  std::vector<double> TrackTable::*member;
};
/// The double columns in file order: track_columns() after frame and particle.
const std::vector<TrackDoubleColumn>& track_double_columns();

/// Write `tracks.h5` atomically (temporary file, then rename). Throws InputError if the path is not writable.
void write_tracks_h5(const TrackTable& table, const std::filesystem::path& path);
/// Read `tracks.h5`; throws InputError naming the file and the missing dataset.
TrackTable read_tracks_h5(const std::filesystem::path& path);
/// Write the trackpy-named CSV atomically.
void write_tracks_csv(const TrackTable& table, const std::filesystem::path& path);
/// Read a trackpy CSV. Requires columns frame, x, y (particle optional: −1); other known columns are read when
/// present. Throws InputError naming the file, the line and the missing column.
TrackTable read_tracks_csv(const std::filesystem::path& path);

}  // namespace grainflow
