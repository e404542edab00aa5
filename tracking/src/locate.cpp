// SPDX-License-Identifier: MIT
// Crocker & Grier (1996) feature detection: band-pass, local maxima with a minimum separation, centroid
// refinement, then (by default) a radial-symmetry refinement that is free of the crowding bias of centroids.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/features.hpp"
#include "refine.hpp"

namespace grainflow::tracking {
namespace {

/// The circular mask x² + y² ≤ r² as row spans, with per-pixel coefficients laid out span after span, each span
/// padded to a multiple of 4 lanes (zeros) so that sums run 4 pixels at a time.
struct CircularMask {
  int radius = -1;
  struct Span {
    int dy, dx0, len, coef;  // row offset, first column offset, length, start in the coefficient arrays
  };
  std::vector<Span> spans;
  std::vector<float> dx, r2, cos2, sin2;  // cos 2θ, sin 2θ of the offset (0 at the centre), for the eccentricity
  double sum_x2 = 0.0;                    // Σ_mask dx², for the static error

  void build(int r) {
    if (radius == r) return;
    spans.clear();
    for (auto* v : {&dx, &r2, &cos2, &sin2}) v->clear();
    sum_x2 = 0.0;
    for (int dy = -r; dy <= r; ++dy) {
      const int w = int(std::floor(std::sqrt(double(r * r - dy * dy))));
      const int len = 2 * w + 1;
      spans.push_back({dy, -w, len, int(dx.size())});
      const int padded = (len + 3) / 4 * 4;
      for (int k = 0; k < padded; ++k) {
        const int x = -w + k;
        const bool in = k < len;
        const double rr2 = double(x * x + dy * dy);
        dx.push_back(in ? float(x) : 0.0f);
        r2.push_back(in ? float(rr2) : 0.0f);
        cos2.push_back(in && rr2 > 0 ? float((x * x - dy * dy) / rr2) : 0.0f);
        sin2.push_back(in && rr2 > 0 ? float(2.0 * x * dy / rr2) : 0.0f);
        if (in) sum_x2 += double(x) * x;
      }
    }
    radius = r;
  }
};

struct Candidate {
  int x, y;
  float value;
};

// Buffers reused from frame to frame on each thread, so that a sequence allocates only on its first frame.
struct Workspace {
  cv::Mat smooth_buf, box_buf, bp_buf;  // tile images (views of these)
  std::vector<Candidate> candidates;
  std::vector<float> residuals;
  CircularMask mask;
  detail::RadialSymmetry radial;
  FeatureTable all;
  std::vector<double> xs, ys, score;
  std::vector<std::size_t> order, kept, cell_head, cell_next;
};
thread_local Workspace workspace;

// Load `len` floats (4 if len ≥ 4), zero-filling the missing lanes, without reading past them.
inline cv::v_float32x4 load_partial(const float* p, int len) {
  if (len >= 4) return cv::v_load(p);
  float tmp[4] = {0, 0, 0, 0};
  for (int k = 0; k < len; ++k) tmp[k] = p[k];
  return cv::v_load(tmp);
}

// Σ v, Σ v·dx, Σ v·dy of the band-passed image over the mask centred on pixel (cx, cy).
inline void centroid_sums(const cv::Mat& img, const CircularMask& m, int cx, int cy, float& s, float& sx, float& sy) {
  cv::v_float32x4 vs = cv::v_setzero_f32(), vx = vs, vy = vs;
  for (const CircularMask::Span& sp : m.spans) {
    const float* row = img.ptr<float>(cy + sp.dy) + cx + sp.dx0;
    const cv::v_float32x4 dy = cv::v_setall_f32(float(sp.dy));
    for (int k = 0; k < sp.len; k += 4) {
      const cv::v_float32x4 v = load_partial(row + k, sp.len - k);
      vs += v;
      vx += v * cv::v_load(m.dx.data() + sp.coef + k);
      vy += v * dy;
    }
  }
  s = cv::v_reduce_sum(vs);
  sx = cv::v_reduce_sum(vx);
  sy = cv::v_reduce_sum(vy);
}

struct Moments {
  float r2, c2, s2, max_v, raw;
};

// Σ v r², Σ v cos 2θ, Σ v sin 2θ and max v of the band-passed image, and the raw image's sum (inverted for dark
// particles: |raw_offset − raw|), over the mask centred on pixel (cx, cy).
inline Moments mask_moments(const cv::Mat& bp, const cv::Mat& raw, float raw_offset, const CircularMask& m, int cx,
                            int cy) {
  cv::v_float32x4 vr2 = cv::v_setzero_f32(), vc2 = vr2, vs2 = vr2, vmax = vr2;
  float raw_sum = 0.0f;
  for (const CircularMask::Span& sp : m.spans) {
    const float* row = bp.ptr<float>(cy + sp.dy) + cx + sp.dx0;
    for (int k = 0; k < sp.len; k += 4) {
      const cv::v_float32x4 v = load_partial(row + k, sp.len - k);
      vr2 += v * cv::v_load(m.r2.data() + sp.coef + k);
      vc2 += v * cv::v_load(m.cos2.data() + sp.coef + k);
      vs2 += v * cv::v_load(m.sin2.data() + sp.coef + k);
      vmax = cv::v_max(vmax, v);
    }
    const float* rrow = raw.ptr<float>(cy + sp.dy) + cx + sp.dx0;
    float acc[4] = {0, 0, 0, 0};  // four chains so the compiler can overlap them
    int k = 0;
    for (; k + 4 <= sp.len; k += 4)
      for (int l = 0; l < 4; ++l) acc[l] += std::abs(raw_offset - rrow[k + l]);
    for (; k < sp.len; ++k) acc[0] += std::abs(raw_offset - rrow[k]);
    raw_sum += (acc[0] + acc[1]) + (acc[2] + acc[3]);
  }
  return {cv::v_reduce_sum(vr2), cv::v_reduce_sum(vc2), cv::v_reduce_sum(vs2), cv::v_reduce_max(vmax), raw_sum};
}

// bp = max(±(smooth − box), 0) in one pass (+ for bright particles, − for dark ones).
void band_pass_difference(const cv::Mat& smooth, const cv::Mat& box, bool invert, cv::Mat& bp) {
  bp.create(smooth.size(), CV_32F);
  const cv::v_float32x4 zero = cv::v_setzero_f32();
  for (int j = 0; j < smooth.rows; ++j) {
    const float* a = (invert ? box : smooth).ptr<float>(j);
    const float* b = (invert ? smooth : box).ptr<float>(j);
    float* o = bp.ptr<float>(j);
    int i = 0;
    for (; i + 4 <= smooth.cols; i += 4) cv::v_store(o + i, cv::v_max(zero, cv::v_load(a + i) - cv::v_load(b + i)));
    for (; i < smooth.cols; ++i) o[i] = std::max(0.0f, a[i] - b[i]);
  }
}

// Pixels of `allowed` (tile coordinates) with bp > 0 and bp ≥ its 3 × 3 dilation, in raster order; four pixels
// are tested at a time and almost all groups hold none.
void find_maxima(const cv::Mat& bp, const cv::Mat& dilated, const cv::Rect& allowed, std::vector<Candidate>& out) {
  out.clear();
  const cv::v_float32x4 zero = cv::v_setzero_f32();
  const int i_end = allowed.x + allowed.width;
  for (int j = allowed.y; j < allowed.y + allowed.height; ++j) {
    const float* v = bp.ptr<float>(j);
    const float* d = dilated.ptr<float>(j);
    int i = allowed.x;
    for (; i + 4 <= i_end; i += 4) {
      const cv::v_float32x4 vv = cv::v_load(v + i);
      if (!cv::v_check_any((vv > zero) & (vv >= cv::v_load(d + i)))) continue;
      for (int k = i; k < i + 4; ++k)
        if (v[k] > 0.0f && v[k] >= d[k]) out.push_back({k, j, v[k]});
    }
    for (; i < i_end; ++i)
      if (v[i] > 0.0f && v[i] >= d[i]) out.push_back({i, j, v[i]});
  }
}

// Residuals |raw − smooth| of the noise subsample (every row_step-th row, every 3rd column) that fall in `core`
// (image coordinates); `raw_t`, `smooth_t` are the tile images whose origin is `origin`.
void noise_samples(const cv::Mat& raw_t, const cv::Mat& smooth_t, cv::Point origin, const cv::Rect& core,
                   int row_step, std::vector<float>& buf) {
  for (int j = (core.y + row_step - 1) / row_step * row_step; j < core.y + core.height; j += row_step) {
    const float* a = raw_t.ptr<float>(j - origin.y);
    const float* b = smooth_t.ptr<float>(j - origin.y);
    int i = core.x + ((j % 3) - core.x % 3 + 3) % 3;  // columns i ≡ j (mod 3)
    for (; i < core.x + core.width; i += 3) buf.push_back(std::abs(a[i - origin.x] - b[i - origin.x]));
  }
}

// Robust noise σ of the raw image from the residual raw − smooth (median absolute deviation on a subsample),
// corrected for the part of the noise the Gaussian filter keeps: var(raw − G∗raw) = σ² (1 − 2 g₀ + Σ g²).
double noise_from_samples(std::vector<float>& buf, double noise_size_px, int ksize) {
  if (buf.empty()) return 0.0;
  auto mid = buf.begin() + std::ptrdiff_t(buf.size() / 2);
  std::nth_element(buf.begin(), mid, buf.end());
  const cv::Mat g = cv::getGaussianKernel(ksize, noise_size_px, CV_64F);
  const double g0 = std::pow(g.at<double>(ksize / 2), 2);
  const double sum_g2 = std::pow(g.dot(g), 2);
  return 1.4826 * double(*mid) / std::sqrt(std::max(1e-6, 1.0 - 2.0 * g0 + sum_g2));
}

// Keep, greedily by decreasing score, only points at least `sep` apart; ws.kept gets the kept indices in input
// order. Cells of size ≥ sep hold linked lists of kept points (no allocation after the first frame).
void suppress_close(Workspace& ws, const std::vector<double>& xs, const std::vector<double>& ys,
                    const std::vector<double>& score, double sep, int width, int height) {
  const std::size_t n = xs.size();
  const std::size_t none = std::size_t(-1);
  ws.order.resize(n);
  std::iota(ws.order.begin(), ws.order.end(), std::size_t(0));
  std::sort(ws.order.begin(), ws.order.end(),
            [&](std::size_t a, std::size_t b) { return score[a] > score[b] || (score[a] == score[b] && a < b); });
  const double cell = std::max(1.0, sep);
  const int ncx = int(width / cell) + 1, ncy = int(height / cell) + 1;
  ws.cell_head.assign(std::size_t(ncx) * std::size_t(ncy), none);
  ws.cell_next.assign(n, none);
  const double sep2 = sep * sep;
  std::vector<std::size_t>& kept = ws.kept;
  kept.clear();
  for (std::size_t k : ws.order) {
    const int cx = std::clamp(int(xs[k] / cell), 0, ncx - 1), cy = std::clamp(int(ys[k] / cell), 0, ncy - 1);
    bool close = false;
    for (int gy = std::max(0, cy - 1); gy <= std::min(ncy - 1, cy + 1) && !close; ++gy)
      for (int gx = std::max(0, cx - 1); gx <= std::min(ncx - 1, cx + 1) && !close; ++gx)
        for (std::size_t o = ws.cell_head[std::size_t(gy) * std::size_t(ncx) + std::size_t(gx)]; o != none;
             o = ws.cell_next[o]) {
          const double dx = xs[o] - xs[k], dy = ys[o] - ys[k];
          if (dx * dx + dy * dy < sep2) {
            close = true;
            break;
          }
        }
    if (close) continue;
    const std::size_t c = std::size_t(cy) * std::size_t(ncx) + std::size_t(cx);
    ws.cell_next[k] = ws.cell_head[c];
    ws.cell_head[c] = k;
    kept.push_back(k);
  }
  std::sort(kept.begin(), kept.end());
}

}  // namespace

FeatureTable locate(const Image& image, const LocateParams& params) {
  if (params.diameter_px < 3 || params.diameter_px % 2 == 0)
    throw InputError("locate: diameter_px = " + std::to_string(params.diameter_px) +
                     " must be odd and >= 3 (about the ball diameter in pixels, rounded up to odd)");
  if (image.empty() || image.pixels.size() != std::size_t(image.width) * std::size_t(image.height))
    throw InputError("locate: the image is empty or its pixel count does not match width x height");
  if (!(params.noise_size_px > 0)) throw InputError("locate: noise_size_px must be > 0");
  // Threads are used across frames; OpenCV's own pool inside one frame would only compete with them.
  static std::once_flag once;
  std::call_once(once, [] { cv::setNumThreads(1); });

  Workspace& ws = workspace;
  FeatureTable out;
  const int r = params.diameter_px / 2;
  if (image.width < 2 * r + 1 || image.height < 2 * r + 1) return out;
  const cv::Mat raw(image.height, image.width, CV_32F, const_cast<float*>(image.pixels.data()));

  const int ksize = 2 * int(std::ceil(3.0 * params.noise_size_px)) + 1;
  const double sep = params.separation_px > 0 ? params.separation_px : params.diameter_px + 1.0;
  const double refine_radius = params.refine_radius_px > 0 ? params.refine_radius_px : 0.3 * params.diameter_px;
  const float raw_offset = params.invert ? 1.0f : 0.0f;
  ws.mask.build(r);
  FeatureTable& all = ws.all;
  for (std::vector<double>* col : {&all.x, &all.y, &all.mass, &all.size, &all.ecc, &all.signal, &all.raw_mass, &all.ep})
    col->clear();
  ws.residuals.clear();
  const int row_step = std::max(1, raw.rows / 64);

  // The frame is processed in tiles (cores of tile_width × tile_height px plus a margin) so that the filtered
  // images of a tile are still in cache when its features are refined. Filters read the whole frame around a
  // tile (OpenCV filters of a sub-matrix use the pixels outside it), so every value inside the margin equals the
  // full-frame one. The margin holds the maxima within `sep` of the core (for the suppression), the masks and
  // the radial-symmetry patches of the core's features, and a 1-px ring where the tile's own dilation is unsure.
  const int tile_w = params.tile_width_px > 0 ? params.tile_width_px : 256;
  const int tile_h = params.tile_height_px > 0 ? params.tile_height_px : 128;
  const int patch = int(std::ceil(refine_radius + 0.5 + 1.0)) + 2;
  const int margin = std::max({int(std::ceil(sep)) + 2, r + 4, patch + 2});
  const cv::Rect frame(0, 0, raw.cols, raw.rows);
  const cv::Rect searchable(r, r, raw.cols - 2 * r, raw.rows - 2 * r);  // where a maximum's mask fits
  for (int ty = 0; ty < raw.rows; ty += tile_h)
    for (int tx = 0; tx < raw.cols; tx += tile_w) {
      const cv::Rect core = cv::Rect(tx, ty, tile_w, tile_h) & frame;
      const cv::Rect ext = cv::Rect(tx - margin, ty - margin, tile_w + 2 * margin, tile_h + 2 * margin) & frame;
      const cv::Mat raw_t = raw(ext);
      // Tile buffers are views of frame-reused storage, so that edge tiles of other sizes do not reallocate.
      if (ws.smooth_buf.rows < ext.height || ws.smooth_buf.cols < ext.width) {
        const cv::Size big(std::max(ws.smooth_buf.cols, ext.width), std::max(ws.smooth_buf.rows, ext.height));
        for (cv::Mat* m : {&ws.smooth_buf, &ws.box_buf, &ws.bp_buf}) {
          m->create(big, CV_32F);
          m->setTo(0.0f);  // never leave undefined floats (possibly NaN) next to a view
        }
      }
      const cv::Rect view(0, 0, ext.width, ext.height);
      cv::Mat smooth = ws.smooth_buf(view), box = ws.box_buf(view), bp = ws.bp_buf(view);
      // Band-pass (Crocker & Grier eq. 1–4): Gaussian noise filter minus a boxcar background of size
      // diameter_px, negative values clipped to 0.
      cv::GaussianBlur(raw_t, smooth, cv::Size(ksize, ksize), params.noise_size_px, params.noise_size_px,
                       cv::BORDER_REFLECT);
      cv::boxFilter(raw_t, box, CV_32F, cv::Size(params.diameter_px, params.diameter_px), cv::Point(-1, -1), true,
                    cv::BORDER_REFLECT);
      band_pass_difference(smooth, box, params.invert, bp);
      noise_samples(raw_t, smooth, ext.tl(), core, row_step, ws.residuals);

      // Local maxima: pixels equal to their 3 × 3 grey dilation and > 0, where the mask fits in the frame;
      // then, from the brightest, maxima closer than `sep` to a kept one are dropped.
      // (BORDER_ISOLATED: the view's neighbours in the buffer are stale; the 1-px ring this affects is skipped)
      cv::dilate(bp, box, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
      const cv::Rect inner(ext.x + 1, ext.y + 1, ext.width - 2, ext.height - 2);
      const cv::Rect wanted = cv::Rect(core.x - margin + 2, core.y - margin + 2, core.width + 2 * (margin - 2),
                                       core.height + 2 * (margin - 2)) &
                              searchable & inner;
      if (wanted.area() <= 0) continue;
      find_maxima(bp, box, wanted - ext.tl(), ws.candidates);
      ws.xs.clear();
      ws.ys.clear();
      ws.score.clear();
      for (const Candidate& c : ws.candidates) {
        ws.xs.push_back(c.x);
        ws.ys.push_back(c.y);
        ws.score.push_back(c.value);
      }
      suppress_close(ws, ws.xs, ws.ys, ws.score, sep, ext.width, ext.height);

      for (std::size_t kk : ws.kept) {
        const Candidate& c = ws.candidates[kk];
        if (!core.contains(cv::Point(c.x + ext.x, c.y + ext.y))) continue;  // another tile's feature
        // Crocker–Grier centroid of the band-passed image in a circular mask of radius r (eq. 5), moving the
        // mask by whole pixels while the centroid is more than 0.6 px off its centre.
        int cx = c.x, cy = c.y;
        double m = 0, ox = 0, oy = 0;
        bool ok = true;
        for (int iter = 0; iter < 10; ++iter) {
          float sm, sx, sy;
          centroid_sums(bp, ws.mask, cx, cy, sm, sx, sy);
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
          if (!searchable.contains(cv::Point(nx + ext.x, ny + ext.y)) || nx < r || ny < r ||
              nx >= ext.width - r || ny >= ext.height - r)
            break;
          cx = nx;
          cy = ny;
        }
        if (!ok || m < params.minmass) continue;
        double x = cx + ox, y = cy + oy;
        // Size (radius of gyration about the centroid), eccentricity (trackpy's cos 2θ / sin 2θ moments), signal.
        const Moments mo = mask_moments(bp, raw_t, raw_offset, ws.mask, cx, cy);
        const double rg2 = std::max(0.0, double(mo.r2) / m - (ox * ox + oy * oy));
        const double ecc_den = m - double(bp.at<float>(cy, cx));
        if (params.refine == Refinement::radial_symmetry) {
          // Radial-symmetry centre on the noise-filtered image, within the particle's own disc: neighbours do
          // not reach it, so touching balls cannot pull the estimate (unlike the centroid's mask and boxcar).
          // Where it cannot be computed (window off the image) the centroid stays.
          double rx = x, ry = y;
          if (ws.radial.refine(smooth, refine_radius, 2, rx, ry)) {
            x = rx;
            y = ry;
          }
        }
        all.x.push_back(x + ext.x);
        all.y.push_back(y + ext.y);
        all.mass.push_back(m);
        all.size.push_back(std::sqrt(rg2));
        all.ecc.push_back(ecc_den > 0 ? std::sqrt(double(mo.c2) * mo.c2 + double(mo.s2) * mo.s2) / ecc_den : 0.0);
        all.signal.push_back(mo.max_v);
        all.raw_mass.push_back(mo.raw);
      }
    }
  // trackpy's static error: ep = σ_noise / mass · noise_size · sqrt(Σ_mask x²).
  const double noise = noise_from_samples(ws.residuals, params.noise_size_px, ksize);
  const double ep_numerator = noise * params.noise_size_px * std::sqrt(ws.mask.sum_x2);
  for (double m : all.mass) all.ep.push_back(ep_numerator / m);
  // Two maxima on one ball converge to one position: keep the heavier.
  suppress_close(ws, all.x, all.y, all.mass, sep, raw.cols, raw.rows);
  auto take = [&](std::vector<double>& dst, const std::vector<double>& src) {
    dst.reserve(ws.kept.size());
    for (std::size_t k : ws.kept) dst.push_back(src[k]);
  };
  take(out.x, all.x);
  take(out.y, all.y);
  take(out.mass, all.mass);
  take(out.size, all.size);
  take(out.ecc, all.ecc);
  take(out.signal, all.signal);
  take(out.raw_mass, all.raw_mass);
  take(out.ep, all.ep);
  return out;
}

}  // namespace grainflow::tracking
