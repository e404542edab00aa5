// SPDX-License-Identifier: MIT
#include "bandpass.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "simd.hpp"

namespace grainflow::tracking::detail {
namespace {

// Kernels with the tap count as a template parameter (0: the runtime count n) so that the common sizes are
// fully unrolled with their taps in registers.
template <int KS>
void gauss_vertical(const float* const* rows_in, const float* g_in, int n, float* out, int w) {
  const int ks = KS > 0 ? KS : n;
  // Local copies: `out` could alias the caller's arrays, which would reload the taps and rows every iteration.
  constexpr int cap = KS > 0 ? KS : 1;
  const float* rows_local[cap];
  v8f g_local[cap];
  if constexpr (KS > 0)
    for (int k = 0; k < KS; ++k) {
      rows_local[k] = rows_in[k];
      g_local[k] = splat8(g_in[k]);
    }
  auto row = [&](int k) { return KS > 0 ? rows_local[k] : rows_in[k]; };
  auto tap = [&](int k) { return KS > 0 ? g_local[k] : splat8(g_in[k]); };
  // n columns; a last partial group is computed as the group ending at column n (overlapping, same values).
  for (int x = 0; x < w; x += 8) {
    if (x + 8 > w) x = w - 8;
    v8f acc = tap(0) * load8(row(0) + x);
    for (int k = 1; k < ks; ++k) acc = fma8(tap(k), load8(row(k) + x), acc);
    store8(out + x, acc);
  }
}

// Rows y and y + 1 at once from the ks + 1 rows y − ks/2 … y + 1 + ks/2: each row loaded once for both (same
// operations per output as gauss_vertical, so the same values).
template <int KS>
void gauss_vertical_pair(const float* const* rows_in, const float* g_in, int n, float* out0, float* out1, int w) {
  const int ks = KS > 0 ? KS : n;
  constexpr int cap = KS > 0 ? KS + 1 : 1;
  const float* rows_local[cap];
  v8f g_local[cap];
  if constexpr (KS > 0)
    for (int k = 0; k <= KS; ++k) {
      rows_local[k] = rows_in[k];
      if (k < KS) g_local[k] = splat8(g_in[k]);
    }
  auto row = [&](int k) { return KS > 0 ? rows_local[k] : rows_in[k]; };
  auto tap = [&](int k) { return KS > 0 ? g_local[k] : splat8(g_in[k]); };
  for (int x = 0; x < w; x += 8) {
    if (x + 8 > w) x = w - 8;
    v8f prev = load8(row(0) + x);
    v8f acc0 = tap(0) * prev, acc1 = splat8(0.0f);
    for (int k = 1; k < ks; ++k) {
      const v8f v = load8(row(k) + x);
      if (k == 1)
        acc1 = tap(0) * v;
      else
        acc1 = fma8(tap(k - 1), v, acc1);
      acc0 = fma8(tap(k), v, acc0);
    }
    acc1 = fma8(tap(ks - 1), load8(row(ks) + x), acc1);
    store8(out0 + x, acc0);
    store8(out1 + x, acc1);
  }
}

// `in` padded by ks / 2 on both sides; writes w px (rounded up to 8).
template <int KS>
void gauss_horizontal(const float* in, const float* g_in, int n, float* out, int w) {
  const int ks = KS > 0 ? KS : n;
  constexpr int cap = KS > 0 ? KS : 1;
  v8f g_local[cap];
  if constexpr (KS > 0)
    for (int k = 0; k < KS; ++k) g_local[k] = splat8(g_in[k]);
  auto tap = [&](int k) { return KS > 0 ? g_local[k] : splat8(g_in[k]); };
  in -= ks / 2;
  for (int x = 0; x < w; x += 8) {
    v8f s = tap(0) * load8(in + x);
    for (int k = 1; k < ks; ++k) s = fma8(tap(k), load8(in + x + k), s);
    store8(out + x, s);
  }
}

// bp = max(±(smooth − box), 0) with box the horizontal mean of d values of `vb`; `p4[i]` = vb[i] + … + vb[i + 3]
// (both padded by d / 2 on the left), so that a box of 17 is 4 sums of 4 and one value: 5 loads, not 17.
template <int D>
void box_band_pass(const float* vb, const float* p4, int n, bool invert, const float* smooth, float* bp, int w) {
  const int d = D > 0 ? D : n;
  const int q = d / 4, rem = d % 4;
  const v8f inv_area = splat8(1.0f / float(d * d)), zero = splat8(0.0f);
  vb -= d / 2;
  p4 -= d / 2;
  for (int x = 0; x < w; x += 8) {
    v8f b = load8(p4 + x);
    for (int j = 1; j < q; ++j) b += load8(p4 + x + 4 * j);
    for (int t = 0; t < rem; ++t) b += load8(vb + x + 4 * q + t);
    b *= inv_area;
    const v8f s = load8(smooth + x);
    store8(bp + x, max8(zero, invert ? b - s : s - b));
  }
}

template <typename F, std::size_t... I>
constexpr auto table(std::index_sequence<I...>, F make) {
  return std::array{make(std::integral_constant<int, int(I)>{})...};
}
using GaussV = void (*)(const float* const*, const float*, int, float*, int);
using GaussH = void (*)(const float*, const float*, int, float*, int);
using GaussV2 = void (*)(const float* const*, const float*, int, float*, float*, int);
using BoxBP = void (*)(const float*, const float*, int, bool, const float*, float*, int);
constexpr auto gauss_v_table =
    table(std::make_index_sequence<16>{}, [](auto n) -> GaussV { return &gauss_vertical<decltype(n)::value>; });
constexpr auto gauss_v2_table =
    table(std::make_index_sequence<16>{}, [](auto n) -> GaussV2 { return &gauss_vertical_pair<decltype(n)::value>; });
constexpr auto gauss_h_table =
    table(std::make_index_sequence<16>{}, [](auto n) -> GaussH { return &gauss_horizontal<decltype(n)::value>; });
constexpr auto box_table =
    table(std::make_index_sequence<42>{}, [](auto n) -> BoxBP { return &box_band_pass<decltype(n)::value>; });
template <typename T, std::size_t N>
T pick(const std::array<T, N>& t, int n) {
  return n < int(N) ? t[std::size_t(n)] : t[0];
}

}  // namespace

void RowRing::reset(int width, int rows) {
  // The stride only grows, so that strips of different widths reuse the storage.
  const int stride = std::max(stride_, (width + pad_px + 7) / 8 * 8);
  const int n = int(std::bit_ceil(unsigned(std::max(1, rows))));
  const std::size_t size = std::size_t(stride) * std::size_t(n);
  if (stride != stride_ || size > data_.size()) data_.assign(size, 0.0f);
  stride_ = stride;
  mask_ = n - 1;
}

void BandPass::start(const float* raw, int width, int height, Columns out, Columns maxima, Columns noise,
                     int diameter_px, double noise_size_px, bool invert, int ring_rows, int noise_row_step) {
  raw_ = raw;
  width_ = width;
  height_ = height;
  out_ = out;
  maxima_ = maxima;
  noise_ = noise;
  r_ = diameter_px / 2;
  invert_ = invert;
  noise_row_step_ = std::max(1, noise_row_step);
  filtered_ = maxima_done_ = 0;
  vg_next_row_ = -1;
  const int ksize = 2 * int(std::ceil(3.0 * noise_size_px)) + 1;
  if (int(gauss_.size()) != ksize || gauss_sigma_ != noise_size_px) {
    const cv::Mat g = cv::getGaussianKernel(ksize, noise_size_px, CV_32F);
    gauss_.assign(g.ptr<float>(), g.ptr<float>() + ksize);
    gauss_sigma_ = noise_size_px;
  }
  pad_ = std::max(ksize / 2, r_ + 1);
  // The vertical passes run over the output columns ± pad_ inside the frame; the columns of that range outside
  // the frame are filled by reflection. Buffers have 16 more columns on the right (the last 8-lane group may run
  // past the end); never-written floats stay 0 so that no lane ever holds a NaN.
  in_ = {std::max(0, out.begin - pad_), std::min(width, out.end + pad_)};
  const std::size_t padded = std::size_t(out.width() + 2 * pad_ + 16);
  if (vg_.size() < padded) {
    vg_.assign(padded, 0.0f);
    vg_next_.assign(padded, 0.0f);
    vb_.assign(padded, 0.0f);
    p4_.assign(padded, 0.0f);
  }
  col_fill_.clear();
  for (int x = out.begin - pad_; x < out.end + pad_; ++x)
    if (x < 0 || x >= width)
      col_fill_.push_back(
          {x - out.begin + pad_, cv::borderInterpolate(x, width, cv::BORDER_REFLECT) - out.begin + pad_});
  if (row_index_height_ != height || row_index_pad_ != pad_) {  // same for every strip of a frame size
    row_index_.resize(std::size_t(height + 2 * pad_));
    for (int k = -pad_; k < height + pad_; ++k)
      row_index_[std::size_t(k + pad_)] = cv::borderInterpolate(k, height, cv::BORDER_REFLECT);
    row_index_height_ = height;
    row_index_pad_ = pad_;
  }
  const int ring = std::min(ring_rows, height) + 2;
  smooth_.reset(out.width(), ring);
  bp_.reset(out.width(), ring);
  hmax_.reset(out.width(), 4);
  candidates_.clear();
  row_first_.assign(std::size_t(height) + 1, 0);
}

void BandPass::advance(int y_end) {
  y_end = std::min(y_end, height_);
  while (filtered_ < y_end) {
    filter_row(filtered_++);
    // The maxima of row y need the band-pass of rows y − 1 … y + 1.
    while (maxima_done_ + 1 < filtered_) maxima_row(maxima_done_++);
  }
  if (filtered_ == height_ && maxima_done_ < height_) maxima_row(maxima_done_++);
}

void BandPass::filter_row(int y) {
  const int w = width_, r = r_, ks = int(gauss_.size());
  const int n_in = in_.width(), n8 = n_in / 8 * 8;
  auto src = [&](int k) {
    return raw_ + std::size_t(row_index_[std::size_t(k + pad_)]) * std::size_t(w) + std::size_t(in_.begin);
  };
  // Vertical Gaussian of this row (computed with the previous row when that was done as a pair).
  const float* g = gauss_.data();
  if (vg_next_row_ == y) {
    std::swap(vg_, vg_next_);
  } else {
    const bool pair = y + 1 < height_ && n_in >= 8;
    const int nrows = ks + (pair ? 1 : 0);
    rows_.resize(std::size_t(nrows));
    for (int k = 0; k < nrows; ++k) rows_[std::size_t(k)] = src(y - ks / 2 + k);
    const float* const* gr = rows_.data();
    float* out0 = vg_.data() + (in_.begin - out_.begin + pad_);
    if (pair) {
      pick(gauss_v2_table, ks)(gr, g, ks, out0, vg_next_.data() + (in_.begin - out_.begin + pad_), n_in);
      vg_next_row_ = y + 1;
    } else if (n_in >= 8) {
      pick(gauss_v_table, ks)(gr, g, ks, out0, n_in);
    } else {
      for (int x = 0; x < n_in; ++x) {
        float acc = g[0] * gr[0][x];
        for (int k = 1; k < ks; ++k) acc += g[k] * gr[k][x];
        out0[x] = acc;
      }
    }
  }
  // vb: element 0 is column in_.begin.
  float* vb = vb_.data() + (in_.begin - out_.begin + pad_);

  // The row the boxcar reads first is new to the cache: prefetch the strip's part of a row 4 rows ahead.
  if (y + r + 4 < height_) {
    const float* ahead = raw_ + std::size_t(y + r + 4) * std::size_t(w) + std::size_t(in_.begin);
    for (int x = 0; x < n_in; x += 16) __builtin_prefetch(ahead + x);
  }
  // Vertical boxcar sums: a running sum, restarted from the 2r + 1 rows every 32 rows (rounding stays at the
  // level of a direct sum; the restart rows depend on y only, so every tiling gives the same values).
  if (y % 32 == 0) {
    std::fill(vb, vb + n_in, 0.0f);
    for (int k = -r; k <= r; ++k) {
      const float* s = src(y + k);
      for (int x = 0; x < n8; x += 8) store8(vb + x, load8(vb + x) + load8(s + x));
      for (int x = n8; x < n_in; ++x) vb[x] += s[x];
    }
  } else {
    const float* in = src(y + r);
    const float* out = src(y - r - 1);
    for (int x = 0; x < n8; x += 8) store8(vb + x, (load8(vb + x) + load8(in + x)) - load8(out + x));
    for (int x = n8; x < n_in; ++x) vb[x] = (vb[x] + in[x]) - out[x];
  }
  for (const auto& [to, from] : col_fill_) {
    vg_[std::size_t(to)] = vg_[std::size_t(from)];
    vb_[std::size_t(to)] = vb_[std::size_t(from)];
  }

  // Horizontal passes, then bp = max(±(smooth − box), 0), 8 px at a time (the last group runs into the padding).
  float* so = smooth_.row(y);
  const int n_out = out_.width();
  pick(gauss_h_table, ks)(vg_.data() + pad_, g, ks, so, n_out);
  float* bo = bp_.row(y);
  {
    // Sums of 4 for the boxcar, over the columns its groups read (to the padding's end, in 8-lane groups).
    const float* v = vb_.data();
    float* p = p4_.data();
    for (int i = 0; i < n_out + 2 * r; i += 8)
      store8(p + (pad_ - r) + i, (load8(v + (pad_ - r) + i) + load8(v + (pad_ - r) + i + 1)) +
                                     (load8(v + (pad_ - r) + i + 2) + load8(v + (pad_ - r) + i + 3)));
  }
  pick(box_table, 2 * r + 1)(vb_.data() + pad_, p4_.data() + pad_, 2 * r + 1, invert_, so, bo, n_out);
  // 3-px horizontal maxima for the maxima test (the columns it uses are ≥ 1 from the strip's ends).
  float* ho = hmax_.row(y);
  for (int x = maxima_x0(), x_end = maxima_x1(); x < x_end; x += 8)
    store8(ho + x, max8(max8(load8(bo + x - 1), load8(bo + x)), load8(bo + x + 1)));

  // Noise residuals: every noise_row_step-th row, columns x ≡ y (mod 3).
  if (y % noise_row_step_ == 0) {
    const float* a = raw_ + std::size_t(y) * std::size_t(w);
    const float* sm = so - out_.begin;
    for (int x = noise_.begin + ((y % 3) - noise_.begin % 3 + 3) % 3; x < noise_.end; x += 3)
      residuals_.push_back(std::abs(a[x] - sm[x]));
  }
}

void BandPass::maxima_row(int y) {
  row_first_[std::size_t(y)] = candidates_.size();
  row_first_[std::size_t(y) + 1] = candidates_.size();
  const int r = r_;
  if (y < r || y >= height_ - r) return;
  // Strip coordinates: element 0 is column out_.begin. hmax_ holds the 3-px horizontal maxima of each row.
  const float* b = bp_.row(y);
  const float* h0 = hmax_.row(y - 1);
  const float* h1 = hmax_.row(y);
  const float* h2 = hmax_.row(y + 1);
  const int x0 = maxima_x0(), x_end = maxima_x1();
  const v8f zero = splat8(0.0f);
  for (int x = x0; x < x_end; x += 8) {
    const v8f v = load8(b + x);
    const v8f m = max8(max8(load8(h0 + x), load8(h1 + x)), load8(h2 + x));
    unsigned bits = movemask8((v > zero) & (v >= m));
    if (x + 8 > x_end) bits &= (1u << (x_end - x)) - 1u;
    while (bits) {
      const int l = std::countr_zero(bits);
      bits &= bits - 1;
      candidates_.push_back({out_.begin + x + l, y, b[x + l]});
    }
  }
  row_first_[std::size_t(y) + 1] = candidates_.size();
}

}  // namespace grainflow::tracking::detail
