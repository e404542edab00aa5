// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "refine.hpp"

namespace grainflow::tracking::detail {

bool RadialSymmetry::refine(const cv::Mat& img, double radius_px, int max_iterations, double& x, double& y) {
  // Patch of grid points (i + 0.5, j + 0.5) between pixels (i, j) … (i+1, j+1), large enough for the window to
  // follow the estimate by one pixel.
  const int half = int(std::ceil(radius_px)) + 3;
  const int ci = int(std::floor(x)), cj = int(std::floor(y));
  const int i0 = ci - half, i1 = ci + half, j0 = cj - half, j1 = cj + half;
  if (i0 < 0 || j0 < 0 || i1 + 1 >= img.cols || j1 + 1 >= img.rows) return false;
  px_.clear();
  py_.clear();
  wxx_.clear();
  wxy_.clear();
  wyy_.clear();
  for (int j = j0; j <= j1; ++j) {
    const float* r0 = img.ptr<float>(j);
    const float* r1 = img.ptr<float>(j + 1);
    for (int i = i0; i <= i1; ++i) {
      const float gx = 0.5f * ((r0[i + 1] + r1[i + 1]) - (r0[i] + r1[i]));
      const float gy = 0.5f * ((r1[i] + r1[i + 1]) - (r0[i] + r0[i + 1]));
      // distance of c from the line through p along g is |(c − p) · t| with t = (−gy, gx) (|g|² folded in).
      px_.push_back(float(i - ci) + 0.5f);  // relative to (ci, cj) for float precision
      py_.push_back(float(j - cj) + 0.5f);
      wxx_.push_back(gy * gy);
      wxy_.push_back(-gx * gy);
      wyy_.push_back(gx * gx);
    }
  }
  double cx = x - ci, cy = y - cj;
  const double r_soft = radius_px + 0.5;
  const std::size_t n = px_.size();
  for (int iter = 0; iter < max_iterations; ++iter) {
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double ex = px_[k] - cx, ey = py_[k] - cy;
      const double dist = std::sqrt(ex * ex + ey * ey);
      const double edge = std::min(1.0, r_soft - dist);
      if (edge <= 0.0) continue;
      const double w = edge / (dist + 1.0);
      const double wxx = w * wxx_[k], wxy = w * wxy_[k], wyy = w * wyy_[k];
      a11 += wxx;
      a12 += wxy;
      a22 += wyy;
      b1 += wxx * px_[k] + wxy * py_[k];
      b2 += wxy * px_[k] + wyy * py_[k];
    }
    const double det = a11 * a22 - a12 * a12;
    const double scale = a11 + a22;
    if (!(scale > 0) || !(det > 1e-9 * scale * scale)) return false;
    const double nx = (a22 * b1 - a12 * b2) / det;
    const double ny = (a11 * b2 - a12 * b1) / det;
    if (!std::isfinite(nx) || !std::isfinite(ny) || std::abs(nx - (x - ci)) > radius_px ||
        std::abs(ny - (y - cj)) > radius_px)
      return false;
    const bool converged = std::abs(nx - cx) < 1e-3 && std::abs(ny - cy) < 1e-3;
    cx = nx;
    cy = ny;
    if (converged) break;
  }
  // The patch allows the window to move by about one pixel; further would need a new patch.
  if (std::abs(cx - (x - ci)) > 1.5 || std::abs(cy - (y - cj)) > 1.5) return false;
  x = ci + cx;
  y = cj + cy;
  return true;
}

}  // namespace grainflow::tracking::detail
