// SPDX-License-Identifier: MIT
#pragma once
// Private: the Crocker–Grier band-pass and its local maxima, computed row by row over the whole frame width
// into rings of rows, so that every pixel is filtered once and the rows in use stay in cache.
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace grainflow::tracking::detail {

/// Frame-wide rows kept in a ring of 2^k rows; row y lives in slot y mod 2^k. Rows are padded past the frame
/// width (never NaN: zero-initialised) so that 8-lane loads may run over the last column.
class RowRing {
 public:
  static constexpr int pad_px = 32;  // floats readable past the frame width
  /// Make room for `rows` consecutive rows of `width` px (allocates only when growing).
  void reset(int width, int rows);
  float* row(int y) { return data_.data() + std::size_t(y & mask_) * std::size_t(stride_); }
  const float* row(int y) const { return data_.data() + std::size_t(y & mask_) * std::size_t(stride_); }

 private:
  std::vector<float> data_;
  int stride_ = 0, mask_ = 0;
};

struct Candidate {
  int x, y;  // frame pixel
  float value;
};

/// Columns of a vertical strip of the frame: [begin, end) px.
struct Columns {
  int begin = 0, end = 0;
  int width() const { return end - begin; }
};

/// Streams a vertical strip of a frame through the band-pass (C&G eqs. 1–4): Gaussian of σ noise_size_px (kernel
/// 2⌈3σ⌉+1) minus the normalised diameter_px boxcar, negative values clipped (sign swapped for `invert`),
/// reflecting frame borders; finds the local maxima (bp > 0 and ≥ its 8 neighbours) at least r = diameter_px / 2
/// px from every frame border; collects the noise residuals |raw − smooth| of every noise_row_step-th row, every
/// 3rd column. Each pixel's values are those of a whole-frame computation, whatever the strip (the filters read
/// the frame's pixels around the strip; the running sums restart on rows that depend on y only).
class BandPass {
 public:
  /// Begin a strip of the frame `raw` (width × height floats, row-major): band-pass over columns `out`, maxima
  /// in columns `maxima`, noise residuals in columns `noise` (a partition of the frame across strips).
  /// `ring_rows`: how many consecutive rows the caller needs at a time.
  void start(const float* raw, int width, int height, Columns out, Columns maxima, Columns noise, int diameter_px,
             double noise_size_px, bool invert, int ring_rows, int noise_row_step);
  /// Filter the rows < y_end and find the maxima of the rows < y_end − 1 (no-op for rows already done). Rows
  /// before y_end − ring_rows are overwritten.
  void advance(int y_end);

  /// Band-passed and Gaussian-filtered rows; element 0 of a row is column columns().begin.
  const RowRing& smooth() const { return smooth_; }
  const RowRing& bp() const { return bp_; }
  Columns columns() const { return out_; }
  /// Maxima in raster order; those of row y are [row_begin(y), row_begin(y + 1)) (rows whose maxima are done).
  const std::vector<Candidate>& candidates() const { return candidates_; }
  std::size_t row_begin(int y) const { return row_first_[std::size_t(y)]; }
  /// Noise residuals of all strips since the last clear.
  std::vector<float>& residuals() { return residuals_; }
  int gaussian_ksize() const { return int(gauss_.size()); }
  const std::vector<float>& gaussian_taps() const { return gauss_; }

 private:
  void filter_row(int y);
  void maxima_row(int y);
  // Strip columns (element indices) where maxima are tested.
  int maxima_x0() const { return std::max(maxima_.begin, r_) - out_.begin; }
  int maxima_x1() const { return std::min(maxima_.end, width_ - r_) - out_.begin; }

  const float* raw_ = nullptr;
  int width_ = 0, height_ = 0, r_ = 0, noise_row_step_ = 1;
  Columns out_, maxima_, noise_, in_;  // in_: columns the vertical passes compute
  bool invert_ = false;
  int filtered_ = 0, maxima_done_ = 0;  // rows done
  std::vector<float> gauss_;            // taps
  double gauss_sigma_ = 0.0;
  std::vector<float> vg_, vb_, p4_;  // vertical Gaussian and boxcar sums of the current row, padded;
                                     // sums of 4 consecutive vb_
  std::vector<float> vg_next_;       // vertical Gaussian of row vg_next_row_ (computed in a pair)
  int vg_next_row_ = -1;
  std::vector<const float*> rows_;  // input rows of the vertical Gaussian
  int pad_ = 0;                     // columns of vg_, vb_ left of out_.begin (≥ both kernel half widths)
  std::vector<int> row_index_;      // reflected row of y + k for k in [-pad_, height + pad_)
  int row_index_height_ = -1, row_index_pad_ = -1;  // what row_index_ was computed for
  std::vector<std::pair<int, int>> col_fill_;       // (to, from) indices of vg_/vb_ filled by reflection
  RowRing smooth_, bp_, hmax_;
  std::vector<Candidate> candidates_;
  std::vector<std::size_t> row_first_;
  std::vector<float> residuals_;
};

}  // namespace grainflow::tracking::detail
