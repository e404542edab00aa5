// SPDX-License-Identifier: MIT
// shape: disc — flat uniform discs (a bead imaged as a dark or bright disc, no highlight): contrast against the
// local background, threshold at half the discs' contrast, distance-transform maxima as seeds (touching discs of
// one brightness merge in the threshold, but each keeps its own distance maximum), then a circle fitted to the
// steepest-descent edge points along rays from each seed. Rays that meet a touching neighbour of the same
// brightness find no edge and drop out; the fit rejects the outliers left, so neighbours do not pull the centre.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/tracking/features.hpp"
#include "image_io_cv.hpp"

namespace grainflow::tracking {
namespace {

float bilinear(const cv::Mat& m, double x, double y) {
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= m.cols || y0 + 1 >= m.rows) return std::numeric_limits<float>::quiet_NaN();
  const float fx = float(x - x0), fy = float(y - y0);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

struct Circle {
  double x, y, r, rms;
  std::size_t used;
};

// Algebraic (Kåsa) circle fit x² + y² + D x + E y + F = 0 to the points with keep[k], relative to (ox, oy).
bool fit_circle(const std::vector<double>& px, const std::vector<double>& py, const std::vector<char>& keep, double ox,
                double oy, Circle& c) {
  cv::Matx33d a = cv::Matx33d::zeros();
  cv::Vec3d b(0, 0, 0);
  std::size_t n = 0;
  for (std::size_t k = 0; k < px.size(); ++k) {
    if (!keep[k]) continue;
    const double x = px[k] - ox, y = py[k] - oy, z = -(x * x + y * y);
    const cv::Vec3d row(x, y, 1.0);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) a(i, j) += row[i] * row[j];
      b[i] += row[i] * z;
    }
    ++n;
  }
  if (n < 8) return false;
  cv::Vec3d s;
  if (!cv::solve(a, b, s, cv::DECOMP_CHOLESKY)) return false;
  const double cx = -0.5 * s[0], cy = -0.5 * s[1], r2 = cx * cx + cy * cy - s[2];
  if (!(r2 > 0)) return false;
  c.x = cx + ox;
  c.y = cy + oy;
  c.r = std::sqrt(r2);
  double ss = 0;
  for (std::size_t k = 0; k < px.size(); ++k)
    if (keep[k]) {
      const double d = std::hypot(px[k] - c.x, py[k] - c.y) - c.r;
      ss += d * d;
    }
  c.rms = std::sqrt(ss / double(n));
  c.used = n;
  return true;
}

/// The smoothed image's contrast against its local background, particles positive: relative to the background
/// for dark discs (uneven lighting multiplies), the difference for bright ones.
cv::Mat contrast_image(const cv::Mat& raw, const LocateParams& params) {
  cv::Mat smooth;
  cv::GaussianBlur(raw, smooth, cv::Size(0, 0), params.noise_size_px, params.noise_size_px, cv::BORDER_REFLECT);
  // Local background: the brightest (dark discs) or darkest (bright discs) level within 1.25 diameters, which
  // reaches a gap between discs anywhere in a packing, smoothed.
  const int k = 2 * int(std::ceil(1.25 * params.diameter_px)) + 1;
  const cv::Mat box = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
  cv::Mat bg;
  if (params.invert)
    cv::dilate(smooth, bg, box, cv::Point(-1, -1), 1, cv::BORDER_REFLECT);
  else
    cv::erode(smooth, bg, box, cv::Point(-1, -1), 1, cv::BORDER_REFLECT);
  cv::blur(bg, bg, cv::Size(k, k), cv::Point(-1, -1), cv::BORDER_REFLECT);
  cv::Mat c;
  if (params.invert) {
    cv::Mat den;
    cv::max(bg, 1e-3, den);
    cv::divide(bg - smooth, den, c);
  } else {
    c = smooth - bg;
  }
  return c;
}

/// The discs' contrast: the 97th percentile of the contrast image (discs cover ≥ 5 % of the frame), from a
/// sample of one pixel in 8; NaN if the image gives no sample.
double disc_contrast(const cv::Mat& c) {
  std::vector<float> sample;
  sample.reserve(std::size_t(c.total() / 7 + 1));
  for (int y = 0; y < c.rows; y += 2)
    for (int x = y % 4; x < c.cols; x += 4) sample.push_back(c.at<float>(y, x));
  if (sample.empty()) return kNaN;
  const auto q = sample.begin() + std::ptrdiff_t(0.97 * double(sample.size() - 1));
  std::nth_element(sample.begin(), q, sample.end());
  return *q;
}

struct Seed {
  int x, y;
  float d;  // distance to the thresholded region's edge, px
};

/// Maxima of the distance transform of (contrast > threshold) at least half a radius deep, deepest first.
std::vector<Seed> disc_seeds(const cv::Mat& c, double threshold, double r0) {
  cv::Mat mask = c > threshold;
  cv::Mat dt;
  cv::distanceTransform(mask, dt, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::Mat dmax;
  cv::dilate(dt, dmax, cv::Mat());
  std::vector<Seed> seeds;
  const int border = int(std::ceil(r0)) + 1;
  for (int y = border; y < dt.rows - border; ++y) {
    const float* d = dt.ptr<float>(y);
    const float* m = dmax.ptr<float>(y);
    for (int x = border; x < dt.cols - border; ++x)
      if (d[x] >= 0.5 * r0 && d[x] >= m[x]) seeds.push_back({x, y, d[x]});
  }
  std::stable_sort(seeds.begin(), seeds.end(), [](const Seed& a, const Seed& b) { return a.d > b.d; });
  return seeds;
}

/// Scratch buffers of one disc fit, reused across seeds.
struct FitScratch {
  std::vector<double> px, py, prof, res;
  std::vector<char> keep;
};

constexpr int kRays = 64;
constexpr double kRayStepPx = 0.25;

/// Edge points about (cx, cy) into s.px/py: along each ray, the steepest descent of the contrast between 0.55
/// and 1.5 radii, refined by a parabola through the derivative; rays without a clear edge (a touching
/// neighbour) are dropped.
void edge_points(const cv::Mat& c, double cx, double cy, double r0, double level, FitScratch& s) {
  s.px.clear();
  s.py.clear();
  const int n = int((1.5 - 0.55) * r0 / kRayStepPx) + 3;
  for (int a = 0; a < kRays; ++a) {
    const double th = 2.0 * M_PI * (a + 0.5) / kRays, ux = std::cos(th), uy = std::sin(th);
    s.prof.assign(std::size_t(n), 0.0);
    bool inside = true;
    for (int i = 0; i < n; ++i) {
      const double rr = 0.55 * r0 + (i - 1) * kRayStepPx;
      const float v = bilinear(c, cx + rr * ux, cy + rr * uy);
      if (std::isnan(v)) {
        inside = false;
        break;
      }
      s.prof[std::size_t(i)] = v;
    }
    if (!inside) continue;
    int best = -1;
    double best_g = 0;
    for (int i = 1; i + 1 < n; ++i) {
      const double g = s.prof[std::size_t(i + 1)] - s.prof[std::size_t(i - 1)];  // 2 step · derivative
      if (g < best_g) best_g = g, best = i;
    }
    // A real edge falls by about the disc's contrast over the blur width: demand ≥ 1/4 of it per 2 px.
    if (best < 0 || -best_g / (2 * kRayStepPx) < 0.125 * level) continue;
    double off = 0.0;
    if (best >= 2 && best + 2 < n) {
      const double gm = s.prof[std::size_t(best)] - s.prof[std::size_t(best - 2)];
      const double gp = s.prof[std::size_t(best + 2)] - s.prof[std::size_t(best)];
      const double den = gm - 2 * best_g + gp;
      if (den > 0) off = std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5);
    }
    const double rr = 0.55 * r0 + (best - 1 + off) * kRayStepPx;
    s.px.push_back(cx + rr * ux);
    s.py.push_back(cy + rr * uy);
  }
}

/// A circle through s.px/py, refitted without the points off it (edges of neighbours, the cusps at contacts),
/// whose scale is the median absolute residual of all points (a few far outliers do not widen it).
bool robust_circle(FitScratch& s, double cx, double cy, Circle& fit) {
  s.keep.assign(s.px.size(), 1);
  bool ok = fit_circle(s.px, s.py, s.keep, cx, cy, fit);
  for (int it = 0; ok && it < 4; ++it) {
    s.res.clear();
    for (std::size_t k = 0; k < s.px.size(); ++k)
      s.res.push_back(std::abs(std::hypot(s.px[k] - fit.x, s.py[k] - fit.y) - fit.r));
    std::nth_element(s.res.begin(), s.res.begin() + std::ptrdiff_t(s.res.size() / 2), s.res.end());
    const double lim = std::max(0.4, 3.0 * 1.4826 * s.res[s.res.size() / 2]);
    bool changed = false;
    for (std::size_t k = 0; k < s.px.size(); ++k) {
      const bool in = std::abs(std::hypot(s.px[k] - fit.x, s.py[k] - fit.y) - fit.r) <= lim;
      if (bool(s.keep[k]) != in) s.keep[k] = in, changed = true;
    }
    if (!changed) break;
    ok = fit_circle(s.px, s.py, s.keep, cx, cy, fit);
  }
  return ok;
}

/// The disc about `seed`: two passes of edge points and robust fit, the second about the first fit's centre;
/// false unless a third of the rays agree on a circle of 0.7–1.35 radii inside the image.
bool fit_disc(const cv::Mat& c, const Seed& seed, double r0, double level, FitScratch& s, Circle& fit) {
  double cx = seed.x, cy = seed.y;
  for (int pass = 0; pass < 2; ++pass) {
    edge_points(c, cx, cy, r0, level, s);
    if (!robust_circle(s, cx, cy, fit)) return false;
    cx = fit.x;
    cy = fit.y;
  }
  if (fit.used < std::size_t(kRays) / 3 || fit.r < 0.7 * r0 || fit.r > 1.35 * r0) return false;
  return fit.x >= 0 && fit.y >= 0 && fit.x <= c.cols - 1 && fit.y <= c.rows - 1;
}

/// Mass (contrast) and raw mass (inverted for dark discs) over the pixel centres inside the fitted disc.
void disc_sums(const cv::Mat& c, const cv::Mat& raw, bool invert, const Circle& fit, double& mass, double& raw_mass,
               int& area) {
  mass = raw_mass = 0;
  area = 0;
  const int ri = int(std::ceil(fit.r));
  for (int y = int(fit.y) - ri; y <= int(fit.y) + ri; ++y) {
    if (y < 0 || y >= c.rows) continue;
    for (int x = int(fit.x) - ri; x <= int(fit.x) + ri; ++x) {
      if (x < 0 || x >= c.cols) continue;
      if ((x - fit.x) * (x - fit.x) + (y - fit.y) * (y - fit.y) > fit.r * fit.r) continue;
      mass += c.at<float>(y, x);
      raw_mass += invert ? 1.0 - raw.at<float>(y, x) : raw.at<float>(y, x);
      ++area;
    }
  }
}

}  // namespace

FeatureTable locate_discs(const Image& image, const LocateParams& params) {
  FeatureTable out;
  const double r0 = 0.5 * params.diameter_px;
  if (image.width < params.diameter_px + 4 || image.height < params.diameter_px + 4) return out;
  const cv::Mat raw = detail::as_mat(image);
  const cv::Mat c = contrast_image(raw, params);
  // Seeds above 60 % of the discs' contrast: above half, so that lighter discs of half the contrast stay out.
  const double level = disc_contrast(c);
  if (!(level > 0)) return out;
  const std::vector<Seed> seeds = disc_seeds(c, 0.6 * level, r0);
  const double sep = params.separation_px > 0 ? params.separation_px : default_separation_px(params.diameter_px);
  std::vector<double> kx, ky;  // kept centres, for the separation
  FitScratch scratch;
  for (const Seed& s : seeds) {
    bool close = false;
    for (std::size_t j = 0; j < kx.size() && !close; ++j) close = std::hypot(kx[j] - s.x, ky[j] - s.y) < sep;
    Circle fit{};
    if (close || !fit_disc(c, s, r0, level, scratch, fit)) continue;
    double mass = 0, raw_mass = 0;
    int area = 0;
    disc_sums(c, raw, params.invert, fit, mass, raw_mass, area);
    if (mass < params.minmass) continue;
    kx.push_back(fit.x);
    ky.push_back(fit.y);
    out.x.push_back(fit.x);
    out.y.push_back(fit.y);
    out.mass.push_back(mass);
    out.size.push_back(fit.r);
    out.ecc.push_back(fit.rms);
    out.signal.push_back(area ? mass / area : 0.0);
    out.raw_mass.push_back(raw_mass);
    // ep from the fit: its RMS residual over sqrt(points / 2) (each coordinate of the centre sees half the points).
    out.ep.push_back(fit.rms / std::sqrt(0.5 * double(fit.used)));
  }
  out.mass_threshold = params.minmass;
  return out;
}

}  // namespace grainflow::tracking
