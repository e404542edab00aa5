// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "refine.hpp"

namespace grainflow::tracking::detail {

bool radial_symmetry_centre(const cv::Mat& img, double radius_px, double& x, double& y) {
  // Grid point (i + 0.5, j + 0.5) sits between pixels (i, j), (i+1, j), (i, j+1), (i+1, j+1).
  const int i0 = int(std::floor(x - radius_px - 1.0)), i1 = int(std::ceil(x + radius_px));
  const int j0 = int(std::floor(y - radius_px - 1.0)), j1 = int(std::ceil(y + radius_px));
  if (i0 < 0 || j0 < 0 || i1 + 1 >= img.cols || j1 + 1 >= img.rows) return false;
  const double r_soft = radius_px + 0.5;
  double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
  for (int j = j0; j <= j1; ++j) {
    const float* r0 = img.ptr<float>(j);
    const float* r1 = img.ptr<float>(j + 1);
    const double py = j + 0.5;
    const double ey = py - y;
    for (int i = i0; i <= i1; ++i) {
      const double px = i + 0.5;
      const double ex = px - x;
      const double dist = std::sqrt(ex * ex + ey * ey);
      const double edge = std::clamp(r_soft - dist, 0.0, 1.0);
      if (edge <= 0.0) continue;
      const double gx = 0.5 * ((r0[i + 1] + r1[i + 1]) - (r0[i] + r1[i]));
      const double gy = 0.5 * ((r1[i] + r1[i + 1]) - (r0[i] + r0[i + 1]));
      // Line through p along g: distance of c is |(c − p) · t| with t ⟂ g. Weight |g|² folds into t = (−gy, gx).
      const double w = edge / (dist + 1.0);
      const double tx = -gy, ty = gx;
      const double wxx = w * tx * tx, wxy = w * tx * ty, wyy = w * ty * ty;
      a11 += wxx;
      a12 += wxy;
      a22 += wyy;
      b1 += wxx * px + wxy * py;
      b2 += wxy * px + wyy * py;
    }
  }
  const double det = a11 * a22 - a12 * a12;
  const double scale = a11 + a22;
  if (!(scale > 0) || !(det > 1e-9 * scale * scale)) return false;
  const double cx = (a22 * b1 - a12 * b2) / det;
  const double cy = (a11 * b2 - a12 * b1) / det;
  if (!std::isfinite(cx) || !std::isfinite(cy) || std::abs(cx - x) > radius_px || std::abs(cy - y) > radius_px)
    return false;
  x = cx;
  y = cy;
  return true;
}

}  // namespace grainflow::tracking::detail
