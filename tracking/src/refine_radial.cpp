// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include <opencv2/core/hal/intrin.hpp>

#include "refine.hpp"

namespace grainflow::tracking::detail {

bool RadialSymmetry::refine(const cv::Mat& img, double radius_px, int max_iterations, double& x, double& y) {
  // A square patch of grid points (i + 0.5, j + 0.5) between pixels (i, j) … (i+1, j+1), covering the window
  // while the estimate moves by up to `reach` px from the start; rows padded to a multiple of 4 lanes with zero
  // weights so that the iterations run 4 points at a time.
  const double reach = 1.0;
  const double r_w = radius_px + 0.5;  // window radius (weights fall to 0 there)
  const int half = int(std::ceil(r_w + reach));
  const int ci = int(std::floor(x)), cj = int(std::floor(y));
  const int i0 = ci - half, i1 = ci + half, j0 = cj - half, j1 = cj + half;
  if (i0 < 0 || j0 < 0 || i1 + 1 >= img.cols || j1 + 1 >= img.rows) return false;
  const int row_len = i1 - i0 + 1;
  const int stride = (row_len + 3) / 4 * 4;
  const std::size_t n = std::size_t(stride) * std::size_t(j1 - j0 + 1);
  for (auto* v : {&px_, &py_, &wxx_, &wxy_, &wyy_}) v->assign(n, 0.0f);
  for (int j = j0; j <= j1; ++j) {
    const float* r0 = img.ptr<float>(j) + i0;
    const float* r1 = img.ptr<float>(j + 1) + i0;
    const std::size_t base = std::size_t(j - j0) * std::size_t(stride);
    float* px = px_.data() + base;
    float* py = py_.data() + base;
    float* wxx = wxx_.data() + base;
    float* wxy = wxy_.data() + base;
    float* wyy = wyy_.data() + base;
    const float gy_pos = float(j - cj) + 0.5f;  // relative to (ci, cj) for float precision
    for (int k = 0; k < row_len; ++k) {
      const float gx = 0.5f * ((r0[k + 1] + r1[k + 1]) - (r0[k] + r1[k]));
      const float gy = 0.5f * ((r1[k] + r1[k + 1]) - (r0[k] + r0[k + 1]));
      // The distance of c from the line through p along g is |(c − p) · t| with t = (−gy, gx) (|g|² folded in).
      px[k] = float(i0 - ci + k) + 0.5f;
      py[k] = gy_pos;
      wxx[k] = gy * gy;
      wxy[k] = -gx * gy;
      wyy[k] = gx * gx;
    }
  }
  // Window weight: Epanechnikov taper in the squared distance, w = (1 − d²/r_w²)₊, which like Parthasarathy's
  // 1/d weighting favours gradients near the centre, goes smoothly to 0 at the window edge and needs no sqrt.
  const double sx0 = x - ci, sy0 = y - cj;
  double cx = sx0, cy = sy0;
  const cv::v_float32x4 zero = cv::v_setzero_f32(), one = cv::v_setall_f32(1.0f);
  const cv::v_float32x4 inv_rw2 = cv::v_setall_f32(float(1.0 / (r_w * r_w)));
  for (int iter = 0; iter < max_iterations; ++iter) {
    const cv::v_float32x4 vcx = cv::v_setall_f32(float(cx)), vcy = cv::v_setall_f32(float(cy));
    cv::v_float32x4 a11 = zero, a12 = zero, a22 = zero, b1 = zero, b2 = zero;
    for (std::size_t k = 0; k < n; k += 4) {
      const cv::v_float32x4 px = cv::v_load(px_.data() + k), py = cv::v_load(py_.data() + k);
      const cv::v_float32x4 ex = px - vcx, ey = py - vcy;
      const cv::v_float32x4 w = cv::v_max(zero, one - (ex * ex + ey * ey) * inv_rw2);
      const cv::v_float32x4 wxx = w * cv::v_load(wxx_.data() + k);
      const cv::v_float32x4 wxy = w * cv::v_load(wxy_.data() + k);
      const cv::v_float32x4 wyy = w * cv::v_load(wyy_.data() + k);
      a11 += wxx;
      a12 += wxy;
      a22 += wyy;
      b1 += wxx * px + wxy * py;
      b2 += wxy * px + wyy * py;
    }
    const double s11 = cv::v_reduce_sum(a11), s12 = cv::v_reduce_sum(a12), s22 = cv::v_reduce_sum(a22);
    const double t1 = cv::v_reduce_sum(b1), t2 = cv::v_reduce_sum(b2);
    const double det = s11 * s22 - s12 * s12;
    const double scale = s11 + s22;
    if (!(scale > 0) || !(det > 1e-6 * scale * scale)) return false;
    const double nx = (s22 * t1 - s12 * t2) / det;
    const double ny = (s11 * t2 - s12 * t1) / det;
    if (!std::isfinite(nx) || !std::isfinite(ny) || std::abs(nx - sx0) > reach || std::abs(ny - sy0) > reach)
      return false;
    const bool converged = std::abs(nx - cx) < 1e-3 && std::abs(ny - cy) < 1e-3;
    cx = nx;
    cy = ny;
    if (converged) break;
  }
  x = ci + cx;
  y = cj + cy;
  return true;
}

}  // namespace grainflow::tracking::detail
