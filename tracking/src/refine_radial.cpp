// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "refine.hpp"

namespace grainflow::tracking::detail {

bool RadialSymmetry::refine(const cv::Mat& img, double radius_px, int max_iterations, double& x, double& y) {
  // Grid points (i + 0.5, j + 0.5) between pixels (i, j) … (i+1, j+1) within reach of the window while the
  // estimate moves by up to `reach` px from the start.
  const double reach = 1.5;
  const double r_w = radius_px + 0.5;  // window radius (weights fall to 0 there)
  const double r_list = r_w + reach;
  const int half = int(std::ceil(r_list)) + 1;
  const int ci = int(std::floor(x)), cj = int(std::floor(y));
  const int i0 = ci - half, i1 = ci + half, j0 = cj - half, j1 = cj + half;
  if (i0 < 0 || j0 < 0 || i1 + 1 >= img.cols || j1 + 1 >= img.rows) return false;
  const float sx0 = float(x - ci), sy0 = float(y - cj);
  const float r_list2 = float(r_list * r_list);
  px_.clear();
  py_.clear();
  wxx_.clear();
  wxy_.clear();
  wyy_.clear();
  for (int j = j0; j <= j1; ++j) {
    const float* r0 = img.ptr<float>(j);
    const float* r1 = img.ptr<float>(j + 1);
    const float gy_pos = float(j - cj) + 0.5f;
    for (int i = i0; i <= i1; ++i) {
      const float gx_pos = float(i - ci) + 0.5f;  // relative to (ci, cj) for float precision
      const float ex = gx_pos - sx0, ey = gy_pos - sy0;
      if (ex * ex + ey * ey > r_list2) continue;
      const float gx = 0.5f * ((r0[i + 1] + r1[i + 1]) - (r0[i] + r1[i]));
      const float gy = 0.5f * ((r1[i] + r1[i + 1]) - (r0[i] + r0[i + 1]));
      // The distance of c from the line through p along g is |(c − p) · t| with t = (−gy, gx) (|g|² folded in).
      px_.push_back(gx_pos);
      py_.push_back(gy_pos);
      wxx_.push_back(gy * gy);
      wxy_.push_back(-gx * gy);
      wyy_.push_back(gx * gx);
    }
  }
  // Window weight: Epanechnikov taper in the squared distance, w = (1 − d²/r_w²)₊, which like Parthasarathy's
  // 1/d weighting favours gradients near the centre, goes smoothly to 0 at the window edge and needs no sqrt.
  const float inv_rw2 = float(1.0 / (r_w * r_w));
  float cx = sx0, cy = sy0;
  const std::size_t n = px_.size();
  for (int iter = 0; iter < max_iterations; ++iter) {
    float a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const float ex = px_[k] - cx, ey = py_[k] - cy;
      const float w = std::max(0.0f, 1.0f - (ex * ex + ey * ey) * inv_rw2);
      const float wxx = w * wxx_[k], wxy = w * wxy_[k], wyy = w * wyy_[k];
      a11 += wxx;
      a12 += wxy;
      a22 += wyy;
      b1 += wxx * px_[k] + wxy * py_[k];
      b2 += wxy * px_[k] + wyy * py_[k];
    }
    const double det = double(a11) * a22 - double(a12) * a12;
    const double scale = double(a11) + a22;
    if (!(scale > 0) || !(det > 1e-6 * scale * scale)) return false;
    const double nx = (double(a22) * b1 - double(a12) * b2) / det;
    const double ny = (double(a11) * b2 - double(a12) * b1) / det;
    if (!std::isfinite(nx) || !std::isfinite(ny) || std::abs(nx - sx0) > reach || std::abs(ny - sy0) > reach)
      return false;
    const bool converged = std::abs(nx - cx) < 1e-3 && std::abs(ny - cy) < 1e-3;
    cx = float(nx);
    cy = float(ny);
    if (converged) break;
  }
  x = ci + double(cx);
  y = cj + double(cy);
  return true;
}

}  // namespace grainflow::tracking::detail
