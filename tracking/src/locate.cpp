// SPDX-License-Identifier: MIT
// Crocker & Grier (1996) feature detection: band-pass, local maxima with a minimum separation, centroid
// refinement, then (by default) a radial-symmetry refinement that is free of the crowding bias of centroids.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bandpass.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/features.hpp"
#include "refine.hpp"
#include "simd.hpp"

namespace grainflow::tracking {
namespace {

/// The circular mask x² + y² ≤ r² as groups of 8 lanes along its rows, each with its in-mask lanes and per-lane
/// coefficients, so that the sums over the mask run 8 pixels at a time (31 groups for r = 8).
struct CircularMask {
  int radius = -1, width = -1;  // width: of the raw image, for raw_offset
  struct Group {
    int row, dx0;               // mask row (dy + r), offset of lane 0
    std::ptrdiff_t raw_offset;  // of lane 0 from the centre pixel in the raw image
    float dy_value;
    detail::v8i in;                  // all ones where the lane is in the mask
    detail::v8f dx, r2, cos2, sin2;  // cos 2θ, sin 2θ of the offset (0 at the centre), for the eccentricity
  };
  std::vector<Group> groups;
  double sum_x2 = 0.0;                   // Σ_mask dx², for the static error
  int pixels = 0;                        // pixels in the mask
  std::vector<std::pair<int, int>> rim;  // (dy + r, dx) of 16 pixels on the circle of radius r

  void build(int r, int image_width) {
    if (radius == r && width == image_width) return;
    groups.clear();
    sum_x2 = 0.0;
    pixels = 0;
    for (int dy = -r; dy <= r; ++dy) {
      const int w = int(std::floor(std::sqrt(double(r * r - dy * dy))));
      for (int g0 = -w; g0 <= w; g0 += 8) {
        Group g{dy + r, g0, std::ptrdiff_t(dy) * image_width + g0, float(dy), {}, {}, {}, {}, {}};
        for (int l = 0; l < 8; ++l) {
          const int x = g0 + l;
          const bool in = x <= w;
          const double rr2 = double(x * x + dy * dy);
          g.in[l] = in ? -1 : 0;
          g.dx[l] = in ? float(x) : 0.0f;
          g.r2[l] = in ? float(rr2) : 0.0f;
          g.cos2[l] = in && rr2 > 0 ? float((x * x - dy * dy) / rr2) : 0.0f;
          g.sin2[l] = in && rr2 > 0 ? float(2.0 * x * dy / rr2) : 0.0f;
          if (in) sum_x2 += double(x) * x;
          if (in) ++pixels;
        }
        groups.push_back(g);
      }
    }
    rim.clear();
    for (int k = 0; k < 16; ++k) {
      const double a = 2.0 * 3.14159265358979323846 * k / 16.0;
      rim.push_back({int(std::lround(r * std::sin(a))) + r, int(std::lround(r * std::cos(a)))});
    }
    radius = r;
    width = image_width;
  }
};

// Buffers reused from frame to frame on each thread, so that a sequence allocates only on its first frame.
struct Workspace {
  detail::BandPass band;
  CircularMask mask;
  FeatureTable all;
  std::vector<double> xs, ys, score;
  std::vector<double> rim;  // per feature of `all`: highest band-pass on the mask's rim / signal
  std::vector<std::size_t> cand, order, kept, cell_start, cell_fill, bucket;
  std::vector<int> cell_of;
  std::vector<const float*> rows;  // of the mask about the current feature
  std::vector<char> state;
  std::vector<float> select_tmp;
};
thread_local Workspace workspace;

struct Moments {
  float r2, c2, s2, max_v, raw;
};

// Σ v, Σ v·dx, Σ v·dy of the band-passed image over the mask centred on pixel (cx, cy) (`rows`: pointers to column
// cx of its rows cy − r … cy + r) and, if with_moments, in the same pass (each pixel loaded once) Σ v r², Σ v cos 2θ, Σ
// v sin 2θ and max v, and the raw image's sum (inverted for dark particles: |raw_offset − raw|; `raw_c` points at pixel
// (cx, cy), and if !raw_safe the last 8-lane loads are clipped at raw_end). Most features need no centroid step, so
// their moments come from their first centroid pass.
template <bool with_moments, bool raw_safe = true>
inline Moments mask_sums(const float* const* rows, const float* raw_c, const float* raw_end, float raw_offset,
                         const CircularMask& m, float& s, float& sx, float& sy) {
  using namespace detail;
  const v8f zero = splat8(0.0f), off = splat8(raw_offset);
  v8f vs = zero, vx = zero, vy = zero, vr2 = zero, vc2 = zero, vs2 = zero, vmax = zero, vraw = zero;
  for (const CircularMask::Group& g : m.groups) {
    const v8f v = select8(g.in, load8(rows[g.row] + g.dx0));
    vs += v;
    vx = fma8(v, g.dx, vx);
    vy = fma8(v, splat8(g.dy_value), vy);
    if constexpr (with_moments) {
      vr2 = fma8(v, g.r2, vr2);
      vc2 = fma8(v, g.cos2, vc2);
      vs2 = fma8(v, g.sin2, vs2);
      vmax = max8(vmax, v);
      const float* rr = raw_c + g.raw_offset;
      v8f rv;
      if (raw_safe || rr + 8 <= raw_end) {
        rv = load8(rr);
      } else {  // the frame's last pixels: do not read past the image
        float tmp[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        std::copy(rr, raw_end, tmp);
        rv = load8(tmp);
      }
      vraw += select8(g.in, abs8(off - rv));
    }
  }
  s = hsum8(vs);
  sx = hsum8(vx);
  sy = hsum8(vy);
  if constexpr (!with_moments) return {};
  return {hsum8(vr2), hsum8(vc2), hsum8(vs2), hmax8(vmax), hsum8(vraw)};
}

// Robust noise σ of the raw image from the residual raw − smooth (median absolute deviation on a subsample),
// corrected for the part of the noise the Gaussian filter keeps: var(raw − G∗raw) = σ² (1 − 2 g₀ + Σ g²).
// The element of rank k of non-negative floats, exactly: a histogram of the top 12 bits of their patterns (which
// order like the values) finds the bin holding rank k without branches; nth_element runs on that bin only
// (nth_element on all ~20,000 samples was 4 % of locate(), mostly branch misses).
float select_rank(const std::vector<float>& v, std::size_t k, std::vector<float>& tmp) {
  auto key = [](float f) {
    std::uint32_t b;
    std::memcpy(&b, &f, sizeof b);
    return b >> 19;  // sign (0) + 8 exponent bits + 3 mantissa bits
  };
  std::array<std::uint32_t, 4096> hist{};
  for (float f : v) ++hist[key(f)];
  std::uint32_t bin = 0;
  std::size_t before = 0;
  while (before + hist[bin] <= k) before += hist[bin++];
  tmp.clear();
  for (float f : v)
    if (key(f) == bin) tmp.push_back(f);
  const auto it = tmp.begin() + std::ptrdiff_t(k - before);
  std::nth_element(tmp.begin(), it, tmp.end());
  return *it;
}

double noise_from_samples(std::vector<float>& buf, std::vector<float>& tmp, double noise_size_px, int ksize) {
  if (buf.empty()) return 0.0;
  const float median = select_rank(buf, buf.size() / 2, tmp);
  const cv::Mat g = cv::getGaussianKernel(ksize, noise_size_px, CV_64F);
  const double g0 = std::pow(g.at<double>(ksize / 2), 2);
  const double sum_g2 = std::pow(g.dot(g), 2);
  return 1.4826 * double(median) / std::sqrt(std::max(1e-6, 1.0 - 2.0 * g0 + sum_g2));
}

// ‖G − B‖₂ of the band-pass kernel (2D Gaussian of separable taps g minus the normalised d × d boxcar): the
// band-passed image of white noise of σ has σ · this (before clipping). Σ G² = (Σ g²)², Σ G B = Σ B² = 1/d².
double band_pass_noise_gain(const std::vector<float>& g, int d) {
  double sg2 = 0.0;
  for (float t : g) sg2 += double(t) * t;
  return std::sqrt(std::max(0.0, sg2 * sg2 - 1.0 / (double(d) * d)));
}

// Keep, greedily by decreasing score, only points at least `sep` apart; ws.kept gets the kept indices in input
// order. Points with no other within `sep` are kept whatever their score, so only the others (few: maxima of
// touching balls are a diameter apart) are sorted and decided in score order. The points are bucketed in cells
// of size ≥ sep by a counting sort, so that the 3 × 3 cells around a point are 3 contiguous runs (no allocation
// after the first frame).
void suppress_close(Workspace& ws, const std::vector<double>& xs, const std::vector<double>& ys,
                    const std::vector<double>& score, double sep, int width, int height) {
  const std::size_t n = xs.size();
  const double cell = std::max(1.0, sep);
  const int ncx = int(width / cell) + 1, ncy = int(height / cell) + 1;
  const std::size_t ncells = std::size_t(ncx) * std::size_t(ncy);
  ws.cell_of.resize(n);
  ws.cell_start.assign(ncells + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const int cx = std::clamp(int(xs[k] / cell), 0, ncx - 1), cy = std::clamp(int(ys[k] / cell), 0, ncy - 1);
    ws.cell_of[k] = cy * ncx + cx;
    ++ws.cell_start[std::size_t(ws.cell_of[k]) + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) ws.cell_start[c + 1] += ws.cell_start[c];
  ws.bucket.resize(n);  // point indices by cell, in input order within a cell
  ws.cell_fill.assign(ws.cell_start.begin(), ws.cell_start.end() - 1);
  for (std::size_t k = 0; k < n; ++k) ws.bucket[ws.cell_fill[std::size_t(ws.cell_of[k])]++] = k;
  const double sep2 = sep * sep;
  // Whether some point o ≠ k closer than sep to point k satisfies pred(o).
  auto any_close = [&](std::size_t k, auto&& pred) {
    const int c = ws.cell_of[k], cx = c % ncx, cy = c / ncx;
    const int gx0 = std::max(0, cx - 1), gx1 = std::min(ncx - 1, cx + 1);
    for (int gy = std::max(0, cy - 1); gy <= std::min(ncy - 1, cy + 1); ++gy) {
      const std::size_t row = std::size_t(gy) * std::size_t(ncx);
      for (std::size_t i = ws.cell_start[row + std::size_t(gx0)]; i < ws.cell_start[row + std::size_t(gx1) + 1]; ++i) {
        const std::size_t o = ws.bucket[i];
        const double dx = xs[o] - xs[k], dy = ys[o] - ys[k];
        if (o != k && dx * dx + dy * dy < sep2 && pred(o)) return true;
      }
    }
    return false;
  };
  enum : char { undecided, keep, drop };
  ws.state.assign(n, keep);
  ws.order.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (any_close(k, [](std::size_t) { return true; })) {
      ws.state[k] = undecided;
      ws.order.push_back(k);
    }
  std::sort(ws.order.begin(), ws.order.end(),
            [&](std::size_t a, std::size_t b) { return score[a] > score[b] || (score[a] == score[b] && a < b); });
  for (std::size_t k : ws.order)
    ws.state[k] = any_close(k, [&](std::size_t o) { return ws.state[o] == keep; }) ? drop : keep;
  ws.kept.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (ws.state[k] == keep) ws.kept.push_back(k);
}

/// Refuses parameters and images locate cannot work with.
void check_locate_input(const Image& image, const LocateParams& params) {
  if (params.diameter_px < 3 || params.diameter_px % 2 == 0)
    throw InputError("locate: diameter_px = " + std::to_string(params.diameter_px) +
                     " must be odd and >= 3 (about the ball diameter in pixels, rounded up to odd)");
  if (image.empty() || image.pixels.size() != std::size_t(image.width) * std::size_t(image.height))
    throw InputError("locate: the image is empty or its pixel count does not match width x height");
  if (!(params.noise_size_px > 0)) throw InputError("locate: noise_size_px must be > 0");
}

/// What the refinement of one tile's candidates reads: the frame, the parameters, the strip's band-pass, and
/// the tile's geometry.
struct TileView {
  const Image& image;
  const LocateParams& params;
  const detail::BandPass& band;
  cv::Rect core, ext, searchable;  // the tile's own pixels; with its margin; where a maximum's mask fits
  int x_origin;                    // frame column of element 0 of the strip's rows
  int r;                           // mask radius
  float raw_offset;                // 1 for dark particles (the raw sum is of 1 − raw), else 0
  double refine_radius;
};

/// The band-pass maxima inside `wanted` (frame pixels), in ws.xs/ys/score (tile coordinates, relative to
/// `ext`) and ws.cand (indices into the band-pass candidates); then those closer than `sep` to a brighter one
/// are dropped (ws.kept).
void tile_maxima(Workspace& ws, const detail::BandPass& band, const cv::Rect& wanted, const cv::Rect& ext, double sep) {
  const std::vector<detail::Candidate>& candidates = band.candidates();
  ws.xs.clear();
  ws.ys.clear();
  ws.score.clear();
  ws.cand.clear();
  for (int y = wanted.y; y < wanted.y + wanted.height; ++y) {
    const auto row_end = candidates.begin() + std::ptrdiff_t(band.row_begin(y + 1));
    auto it = std::lower_bound(candidates.begin() + std::ptrdiff_t(band.row_begin(y)), row_end, wanted.x,
                               [](const detail::Candidate& c, int x) { return c.x < x; });
    for (; it != row_end && it->x < wanted.x + wanted.width; ++it) {
      ws.xs.push_back(it->x - ext.x);
      ws.ys.push_back(it->y - ext.y);
      ws.score.push_back(it->value);
      ws.cand.push_back(std::size_t(it - candidates.begin()));
    }
  }
  suppress_close(ws, ws.xs, ws.ys, ws.score, sep, ext.width, ext.height);
}

/// Refines the maximum `c`: Crocker–Grier centroid, moments, and (by default) the radial-symmetry centre; a
/// feature is appended to ws.all and ws.rim, a maximum with too little mass to out.rejected_mass.
// Inlined into the tile loop, as it was written before it was split out (bench_locate: within 3 % of before).
[[gnu::always_inline]] inline void refine_maximum(Workspace& ws, const TileView& t, const detail::Candidate& c,
                                                  FeatureTable& out) {
  const detail::RowRing& bp = t.band.bp();
  const int r = t.r, height = t.image.height, width = t.image.width;
  const float* raw_end = t.image.pixels.data() + t.image.pixels.size();
  // Crocker–Grier centroid of the band-passed image in a circular mask of radius r (eq. 5), moving the mask by
  // whole pixels while the centroid is more than 0.6 px off its centre.
  int cx = c.x, cy = c.y;
  double m = 0, ox = 0, oy = 0;
  bool ok = true;
  Moments mo{};
  bool have_moments = false;  // mo belongs to (cx, cy)
  const float** rows = ws.rows.data();
  auto set_rows = [&] {  // rows[k] points at column cx of row cy − r + k
    for (int k = 0; k <= 2 * r; ++k) rows[k] = bp.row(cy - r + k) + (cx - t.x_origin);
  };
  // Moments at (cx, cy); the raw image's 8-lane loads may run up to 7 px past the mask's last row.
  auto moments = [&](float& sm, float& sx, float& sy) {
    const float* raw_c = t.image.pixels.data() + std::size_t(cy) * std::size_t(width) + std::size_t(cx);
    return cy + r + 1 < height ? mask_sums<true>(rows, raw_c, raw_end, t.raw_offset, ws.mask, sm, sx, sy)
                               : mask_sums<true, false>(rows, raw_c, raw_end, t.raw_offset, ws.mask, sm, sx, sy);
  };
  set_rows();
  for (int iter = 0; iter < 10; ++iter) {
    float sm, sx, sy;
    if (iter == 0) {
      mo = moments(sm, sx, sy);
      have_moments = true;
    } else {
      mask_sums<false>(rows, nullptr, nullptr, t.raw_offset, ws.mask, sm, sx, sy);
    }
    if (!(sm > 0)) {
      ok = false;
      break;
    }
    m = sm;
    ox = double(sx) / m;
    oy = double(sy) / m;
    const int stepx = ox > 0.6 ? 1 : (ox < -0.6 ? -1 : 0);
    const int stepy = oy > 0.6 ? 1 : (oy < -0.6 ? -1 : 0);
    if (stepx == 0 && stepy == 0) break;
    const int nx = cx + stepx, ny = cy + stepy;
    const cv::Rect& ext = t.ext;
    if (!t.searchable.contains(cv::Point(nx, ny)) || nx < ext.x + r || ny < ext.y + r || nx >= ext.x + ext.width - r ||
        ny >= ext.y + ext.height - r)
      break;
    cx = nx;
    cy = ny;
    set_rows();
    have_moments = false;
  }
  if (!ok || m < t.params.minmass) {
    if (ok && m > 0) out.rejected_mass.push_back(m);
    return;
  }
  double x = cx + ox, y = cy + oy;
  // Size (radius of gyration about the centroid), eccentricity (trackpy's cos 2θ / sin 2θ moments), signal.
  if (!have_moments) {
    float sm, sx, sy;
    mo = moments(sm, sx, sy);
  }
  const double rg2 = std::max(0.0, double(mo.r2) / m - (ox * ox + oy * oy));
  const double ecc_den = m - double(bp.row(cy)[cx - t.x_origin]);
  if (t.params.refine == Refinement::radial_symmetry) {
    // Radial-symmetry centre on the noise-filtered image, within the particle's own disc: neighbours do not
    // reach it, so touching balls cannot pull the estimate (unlike the centroid's mask and boxcar). Where it
    // cannot be computed (window off the tile) the centroid stays. A second pass, with the window about the
    // first estimate, runs only where that moved the window by ≥ 0.2 px (a poor start): from the centroid
    // (0.07 px off in dense packings) one pass gives the same RMS error to 0.0001 px.
    double rx = x, ry = y;
    if (detail::radial_symmetry_centre(t.band.smooth(), t.x_origin, t.ext, t.refine_radius, 2, 0.2, rx, ry)) {
      x = rx;
      y = ry;
    }
  }
  FeatureTable& all = ws.all;
  all.x.push_back(x);
  all.y.push_back(y);
  all.mass.push_back(m);
  all.size.push_back(std::sqrt(rg2));
  all.ecc.push_back(ecc_den > 0 ? std::sqrt(double(mo.c2) * mo.c2 + double(mo.s2) * mo.s2) / ecc_den : 0.0);
  all.signal.push_back(mo.max_v);
  all.raw_mass.push_back(mo.raw);
  // The band-pass on the mask's rim, relative to the peak: a particle's image falls off towards its rim in every
  // direction, the band-passed edge of a bright flat region (a punch face) stays high along the edge.
  float rim_max = 0.0f;
  for (const auto& [row, dx] : ws.mask.rim) rim_max = std::max(rim_max, rows[row][dx]);
  ws.rim.push_back(mo.max_v > 0 ? double(rim_max) / double(mo.max_v) : 1.0);
}

/// The columns of a feature table, in one order, for the steps that filter them all alike.
std::array<std::vector<double>*, 8> columns_of(FeatureTable& t) {
  return {&t.x, &t.y, &t.mass, &t.size, &t.ecc, &t.signal, &t.raw_mass, &t.ep};
}

/// Sets ws.all's static errors and keeps only its features that pass the acceptance rules (no feature without a
/// particle); sets out's noise, threshold and rejection counts.
void accept_features(Workspace& ws, const LocateParams& params, FeatureTable& out) {
  FeatureTable& all = ws.all;
  const detail::BandPass& band = ws.band;
  // trackpy's static error: ep = σ_noise / mass · noise_size · sqrt(Σ_mask x²).
  const double noise =
      noise_from_samples(ws.band.residuals(), ws.select_tmp, params.noise_size_px, band.gaussian_ksize());
  const double ep_numerator = noise * params.noise_size_px * std::sqrt(ws.mask.sum_x2);
  for (double m : all.mass) all.ep.push_back(ep_numerator / m);
  // A maximum of pure noise has a band-passed mass of a fraction of A σ_bp (A = mask pixels, σ_bp = σ_noise ·
  // ‖G − B‖₂ the noise of the band-passed image: its clipped positive part averages 0.4 σ_bp); a particle's is
  // several A σ_bp. Edges of bright flat regions (a punch face) pass any mass rule: their band-pass stays high
  // along the edge, so the mask's rim sees the peak again.
  const double sigma_bp = noise * band_pass_noise_gain(band.gaussian_taps(), params.diameter_px);
  out.noise_sigma = noise;
  const double auto_threshold = params.min_snr * double(ws.mask.pixels) * sigma_bp;
  out.mass_threshold = std::max(params.minmass, auto_threshold);
  std::size_t n = 0;
  for (std::size_t k = 0; k < all.x.size(); ++k) {
    if (all.mass[k] < out.mass_threshold || (params.max_rim_ratio > 0 && ws.rim[k] > params.max_rim_ratio)) {
      out.rejected_mass.push_back(all.mass[k]);
      continue;
    }
    for (std::vector<double>* col : columns_of(all)) (*col)[n] = (*col)[k];
    ++n;
  }
  out.rejected = all.x.size() - n;
  for (std::vector<double>* col : columns_of(all)) col->resize(n);
  // Maxima the noise rule would have kept and minmass dropped (a minmass too high for these frames).
  out.dropped_by_minmass = std::size_t(std::count_if(out.rejected_mass.begin(), out.rejected_mass.end(), [&](double m) {
    return m < params.minmass && m >= auto_threshold;
  }));
}

}  // namespace

FeatureTable locate(const Image& image, const LocateParams& params) {
  check_locate_input(image, params);
  if (params.shape == Shape::disc) return locate_discs(image, params);
  // Threads are used across frames; OpenCV's own pool inside one frame (image decoding, alignment) would only
  // compete with them.
  static std::once_flag once;
  std::call_once(once, [] { cv::setNumThreads(1); });

  Workspace& ws = workspace;
  FeatureTable out;
  const int r = params.diameter_px / 2;
  const int width = image.width, height = image.height;
  if (width < 2 * r + 1 || height < 2 * r + 1) return out;

  // Touching balls are one ball diameter apart, about diameter_px ± 1: the default must stay well below that
  // (trackpy's diameter_px + 1 drops most of them). Maxima closer than this on one ball are rare, and the
  // acceptance rules below, not the separation, reject the maxima in voids and empty regions.
  const double sep = params.separation_px > 0 ? params.separation_px : default_separation_px(params.diameter_px);
  const double refine_radius = params.refine_radius_px > 0 ? params.refine_radius_px : 0.3 * params.diameter_px;
  ws.mask.build(r, width);
  for (std::vector<double>* col : columns_of(ws.all)) col->clear();
  ws.rim.clear();

  // The frame is processed in vertical strips (tile_width px plus a margin each side). Down each strip the
  // band-pass is streamed row by row (every pixel filtered once per strip, the filters reading the frame around
  // it), and features are found and refined in tiles (the strip's core × tile_height rows, plus the margin) as
  // soon as their rows are filtered, while those rows are still in cache. The margin holds the maxima within
  // `sep` of the core (for the suppression), the masks and the radial-symmetry windows of the core's features.
  const int tile_w = params.tile_width_px > 0 ? params.tile_width_px : 512;
  const int tile_h = params.tile_height_px > 0 ? params.tile_height_px : 64;
  const int patch = int(std::ceil(refine_radius + 0.5 + detail::radial_symmetry_reach(refine_radius))) + 2;
  const int margin = std::max({int(std::ceil(sep)) + 2, r + 4, patch + 2});
  detail::BandPass& band = ws.band;
  band.residuals().clear();
  ws.rows.resize(std::size_t(2 * r + 1));
  const cv::Rect frame(0, 0, width, height);
  const cv::Rect searchable(r, r, width - 2 * r, height - 2 * r);  // where a maximum's mask fits
  for (int tx = 0; tx < width; tx += tile_w) {
    const detail::Columns core_cols{tx, std::min(width, tx + tile_w)};
    const detail::Columns ext_cols{std::max(0, tx - margin), std::min(width, tx + tile_w + margin)};
    const detail::Columns maxima_cols{std::max(0, tx - margin + 2), std::min(width, tx + tile_w + margin - 2)};
    band.start(image.pixels.data(), width, height, ext_cols, maxima_cols, core_cols, params.diameter_px,
               params.noise_size_px, params.invert, std::min(tile_h, height) + 2 * margin, std::max(1, height / 32));
    for (int ty = 0; ty < height; ty += tile_h) {
      band.advance(std::min(height, ty + tile_h + margin));
      const TileView tile{image,
                          params,
                          band,
                          cv::Rect(tx, ty, tile_w, tile_h) & frame,
                          cv::Rect(tx - margin, ty - margin, tile_w + 2 * margin, tile_h + 2 * margin) & frame,
                          searchable,
                          ext_cols.begin,
                          r,
                          params.invert ? 1.0f : 0.0f,
                          refine_radius};
      // Local maxima near the core, then, from the brightest, maxima closer than `sep` to a kept one are dropped.
      const cv::Rect& core = tile.core;
      const cv::Rect wanted = cv::Rect(core.x - margin + 2, core.y - margin + 2, core.width + 2 * (margin - 2),
                                       core.height + 2 * (margin - 2)) &
                              searchable;
      if (wanted.area() <= 0) continue;
      tile_maxima(ws, band, wanted, tile.ext, sep);
      for (std::size_t kk : ws.kept) {
        const detail::Candidate& c = band.candidates()[ws.cand[kk]];
        if (core.contains(cv::Point(c.x, c.y))) refine_maximum(ws, tile, c, out);  // else another tile's
      }
    }
  }
  accept_features(ws, params, out);
  // Two maxima on one ball converge to one position: keep the heavier.
  suppress_close(ws, ws.all.x, ws.all.y, ws.all.mass, sep, width, height);
  const auto from = columns_of(ws.all), to = columns_of(out);
  for (std::size_t c = 0; c < from.size(); ++c) {
    to[c]->reserve(ws.kept.size());
    for (std::size_t k : ws.kept) to[c]->push_back((*from[c])[k]);
  }
  return out;
}

}  // namespace grainflow::tracking
