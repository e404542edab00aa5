// SPDX-License-Identifier: MIT
// Crocker & Grier (1996) feature detection: band-pass, local maxima with a minimum separation, centroid
// refinement, then (by default) a radial-symmetry refinement that is free of the crowding bias of centroids.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/features.hpp"
#include "refine.hpp"

namespace grainflow::tracking {
namespace {

struct MaskPixel {
  int dx, dy;
  float cos2, sin2;  // cos 2θ, sin 2θ of the offset, 0 at the centre (for the eccentricity)
};

struct Candidate {
  int x, y;
  float value;
};

// Buffers reused from frame to frame on each thread, so that a sequence allocates only on its first frame.
struct Workspace {
  cv::Mat smooth, box, bp, is_max, positive;
  std::vector<Candidate> candidates;
  std::vector<float> residuals;
  std::vector<MaskPixel> mask;
  std::vector<std::ptrdiff_t> offsets, raw_offsets;  // mask offsets in elements of a row-major image
  std::vector<float> fdx, fdy;
  int mask_radius = -1, mask_step = -1;
  detail::RadialSymmetry radial;
  FeatureTable all;
};
thread_local Workspace workspace;

void build_mask(Workspace& ws, int r, int step) {
  if (ws.mask_radius == r && ws.mask_step == step) return;
  ws.mask.clear();
  ws.offsets.clear();
  ws.raw_offsets.clear();
  ws.fdx.clear();
  ws.fdy.clear();
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r) continue;
      const double rr = std::hypot(double(dx), double(dy));
      const float c = rr > 0 ? float((dx * dx - dy * dy) / (rr * rr)) : 0.0f;
      const float s = rr > 0 ? float(2.0 * dx * dy / (rr * rr)) : 0.0f;
      ws.mask.push_back({dx, dy, c, s});
      ws.offsets.push_back(std::ptrdiff_t(dy) * step + dx);
      ws.fdx.push_back(float(dx));
      ws.fdy.push_back(float(dy));
    }
  ws.raw_offsets = ws.offsets;  // the raw image shares the band-passed image's layout (continuous, same width)
  ws.mask_radius = r;
  ws.mask_step = step;
}

// Robust noise σ of the raw image from the residual raw − smooth (median absolute deviation on a subsample),
// corrected for the part of the noise the Gaussian filter keeps: var(raw − G∗raw) = σ² (1 − 2 g₀ + Σ g²).
double estimate_noise(const cv::Mat& raw, const cv::Mat& smooth, double noise_size_px, int ksize,
                      std::vector<float>& buf) {
  buf.clear();
  for (int j = 0; j < raw.rows; j += 7) {
    const float* a = raw.ptr<float>(j);
    const float* b = smooth.ptr<float>(j);
    for (int i = j % 3; i < raw.cols; i += 3) buf.push_back(std::abs(a[i] - b[i]));
  }
  if (buf.empty()) return 0.0;
  auto mid = buf.begin() + std::ptrdiff_t(buf.size() / 2);
  std::nth_element(buf.begin(), mid, buf.end());
  const cv::Mat g = cv::getGaussianKernel(ksize, noise_size_px, CV_64F);
  const double g0 = std::pow(g.at<double>(ksize / 2), 2);
  const double sum_g2 = std::pow(g.dot(g), 2);
  return 1.4826 * double(*mid) / std::sqrt(std::max(1e-6, 1.0 - 2.0 * g0 + sum_g2));
}

// Keep, greedily by decreasing score, only points at least `sep` apart. Returns the kept indices in input order.
std::vector<std::size_t> suppress_close(const std::vector<double>& xs, const std::vector<double>& ys,
                                        const std::vector<double>& score, double sep, int width, int height) {
  const std::size_t n = xs.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return score[a] > score[b]; });
  const double cell = std::max(1.0, sep);
  const int ncx = int(width / cell) + 1, ncy = int(height / cell) + 1;
  std::vector<std::vector<std::size_t>> grid(std::size_t(ncx) * std::size_t(ncy));
  std::vector<char> keep(n, 0);
  const double sep2 = sep * sep;
  for (std::size_t k : order) {
    const int cx = std::clamp(int(xs[k] / cell), 0, ncx - 1), cy = std::clamp(int(ys[k] / cell), 0, ncy - 1);
    bool close = false;
    for (int gy = std::max(0, cy - 1); gy <= std::min(ncy - 1, cy + 1) && !close; ++gy)
      for (int gx = std::max(0, cx - 1); gx <= std::min(ncx - 1, cx + 1) && !close; ++gx)
        for (std::size_t o : grid[std::size_t(gy) * std::size_t(ncx) + std::size_t(gx)]) {
          const double dx = xs[o] - xs[k], dy = ys[o] - ys[k];
          if (dx * dx + dy * dy < sep2) {
            close = true;
            break;
          }
        }
    if (close) continue;
    keep[k] = 1;
    grid[std::size_t(cy) * std::size_t(ncx) + std::size_t(cx)].push_back(k);
  }
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < n; ++k)
    if (keep[k]) kept.push_back(k);
  return kept;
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

  // Band-pass (Crocker & Grier eq. 1–4): Gaussian noise filter minus a boxcar background of size diameter_px,
  // negative values clipped to 0.
  const int ksize = 2 * int(std::ceil(3.0 * params.noise_size_px)) + 1;
  cv::GaussianBlur(raw, ws.smooth, cv::Size(ksize, ksize), params.noise_size_px, params.noise_size_px,
                   cv::BORDER_REFLECT);
  cv::boxFilter(raw, ws.box, CV_32F, cv::Size(params.diameter_px, params.diameter_px), cv::Point(-1, -1), true,
                cv::BORDER_REFLECT);
  if (params.invert)
    cv::subtract(ws.box, ws.smooth, ws.bp);
  else
    cv::subtract(ws.smooth, ws.box, ws.bp);
  cv::max(ws.bp, 0.0, ws.bp);

  // Local maxima: pixels equal to their 3 × 3 grey dilation and > 0, at least r from the border so that the
  // mask fits. Plateaus give several candidates; the minimum separation below keeps one.
  cv::dilate(ws.bp, ws.box, cv::Mat());  // the boxcar buffer is free again
  cv::compare(ws.bp, ws.box, ws.is_max, cv::CMP_GE);
  cv::compare(ws.bp, 0.0, ws.positive, cv::CMP_GT);
  cv::bitwise_and(ws.is_max, ws.positive, ws.is_max);
  ws.candidates.clear();
  for (int j = r; j < raw.rows - r; ++j) {
    const unsigned char* m = ws.is_max.ptr<unsigned char>(j);
    const float* row = ws.bp.ptr<float>(j);
    for (int i = r; i < raw.cols - r; ++i)
      if (m[i]) ws.candidates.push_back({i, j, row[i]});
  }
  const double sep = params.separation_px > 0 ? params.separation_px : params.diameter_px + 1.0;
  {
    std::vector<double> xs, ys, sc;
    xs.reserve(ws.candidates.size());
    ys.reserve(ws.candidates.size());
    sc.reserve(ws.candidates.size());
    for (const Candidate& c : ws.candidates) {
      xs.push_back(c.x);
      ys.push_back(c.y);
      sc.push_back(c.value);
    }
    const auto kept = suppress_close(xs, ys, sc, sep, raw.cols, raw.rows);
    std::vector<Candidate> k;
    k.reserve(kept.size());
    for (std::size_t idx : kept) k.push_back(ws.candidates[idx]);
    ws.candidates.swap(k);
  }

  build_mask(ws, r, int(ws.bp.step1()));
  double sum_x2 = 0.0;
  for (const MaskPixel& m : ws.mask) sum_x2 += double(m.dx) * m.dx;
  const double noise = estimate_noise(raw, ws.smooth, params.noise_size_px, ksize, ws.residuals);
  const double refine_radius = params.refine_radius_px > 0 ? params.refine_radius_px : 0.35 * params.diameter_px;
  const float raw_offset = params.invert ? 1.0f : 0.0f;
  const std::size_t nm = ws.mask.size();
  const float* bp0 = ws.bp.ptr<float>(0);
  const std::size_t bp_step = ws.bp.step1();
  const float* raw0 = raw.ptr<float>(0);
  const std::size_t raw_step = raw.step1();

  FeatureTable& all = ws.all;
  for (std::vector<double>* col : {&all.x, &all.y, &all.mass, &all.size, &all.ecc, &all.signal, &all.raw_mass, &all.ep})
    col->clear();
  for (const Candidate& c : ws.candidates) {
    // Crocker–Grier centroid of the band-passed image in a circular mask of radius r (eq. 5), moving the mask
    // by whole pixels while the centroid is more than 0.6 px off its centre.
    int cx = c.x, cy = c.y;
    double m = 0, ox = 0, oy = 0;
    bool ok = true;
    for (int iter = 0; iter < 10; ++iter) {
      const float* centre = bp0 + std::size_t(cy) * bp_step + std::size_t(cx);
      float sm = 0, sx = 0, sy = 0;
      for (std::size_t k = 0; k < nm; ++k) {
        const float v = centre[ws.offsets[k]];
        sm += v;
        sx += v * ws.fdx[k];
        sy += v * ws.fdy[k];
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
      if (nx < r || ny < r || nx >= raw.cols - r || ny >= raw.rows - r) break;
      cx = nx;
      cy = ny;
    }
    if (!ok || m < params.minmass) continue;
    double x = cx + ox, y = cy + oy;
    // Moments for size (radius of gyration), eccentricity, signal and raw mass, about the centroid.
    const float* centre = bp0 + std::size_t(cy) * bp_step + std::size_t(cx);
    const float* raw_centre = raw0 + std::size_t(cy) * raw_step + std::size_t(cx);
    double srr = 0, sc2 = 0, ss2 = 0, signal = 0, raw_mass = 0;
    for (std::size_t k = 0; k < nm; ++k) {
      const MaskPixel& p = ws.mask[k];
      const float v = centre[ws.offsets[k]];
      const double ex = p.dx - ox, ey = p.dy - oy;
      srr += v * (ex * ex + ey * ey);
      sc2 += v * p.cos2;
      ss2 += v * p.sin2;
      signal = std::max(signal, double(v));
      raw_mass += std::abs(raw_offset - raw_centre[ws.raw_offsets[k]]);
    }
    const double ecc_den = m - double(centre[0]);
    if (params.refine == Refinement::radial_symmetry) {
      // Radial-symmetry centre on the noise-filtered image, within the particle's own disc: neighbours do not
      // reach it, so touching balls cannot pull the estimate (unlike the centroid's mask and boxcar). Where it
      // cannot be computed (window off the image) the centroid stays.
      double rx = x, ry = y;
      if (ws.radial.refine(ws.smooth, refine_radius, 4, rx, ry)) {
        x = rx;
        y = ry;
      }
    }
    all.x.push_back(x);
    all.y.push_back(y);
    all.mass.push_back(m);
    all.size.push_back(std::sqrt(srr / m));
    all.ecc.push_back(ecc_den > 0 ? std::sqrt(sc2 * sc2 + ss2 * ss2) / ecc_den : 0.0);
    all.signal.push_back(signal);
    all.raw_mass.push_back(raw_mass);
    // trackpy's static error: ep = σ_noise / mass · noise_size · sqrt(Σ_mask x²).
    all.ep.push_back(noise / m * params.noise_size_px * std::sqrt(sum_x2));
  }
  // Two maxima on one ball converge to one position: keep the heavier.
  const auto kept = suppress_close(all.x, all.y, all.mass, sep, raw.cols, raw.rows);
  auto take = [&](std::vector<double>& dst, const std::vector<double>& src) {
    dst.reserve(kept.size());
    for (std::size_t k : kept) dst.push_back(src[k]);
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
