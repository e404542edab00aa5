// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>
#include <vector>

#include "refine.hpp"
#include "simd.hpp"

namespace grainflow::tracking::detail {

namespace {

struct NormalSums {
  v8f a11, a12, a22, b1, b2, c12, c22;
};

// The sums of the normal equations over the grid rows ja … jb, `groups` 8-lane groups from column ia (G > 0: a
// compile-time group count, unrolled). px_ux: per group p_x and 1 − (p_x − c_x)² / r_w².
template <int G>
NormalSums window_sums(const RowRing& img, int x_origin, int ia, int ja, int jb, int cj, int groups, const v8f* px_ux,
                       float cy, float inv_rw2) {
  const int ng = G > 0 ? G : groups;
  const v8f zero = splat8(0.0f);
  NormalSums s{zero, zero, zero, zero, zero, zero, zero};
  const float* r1 = img.row(ja) + (ia - x_origin);
  for (int j = ja; j <= jb; ++j) {
    const float* r0 = r1;
    r1 = img.row(j + 1) + (ia - x_origin);
    const float py = float(j - cj) + 0.5f;
    const float ey = py - cy;
    const v8f uy = splat8(ey * ey * inv_rw2);
    v8f row12 = zero, row22 = zero;
    for (int g = 0; g < ng; ++g) {
      const v8f d1 = load8(r1 + 8 * g + 1) - load8(r0 + 8 * g);  // p11 − p00
      const v8f d2 = load8(r0 + 8 * g + 1) - load8(r1 + 8 * g);  // p10 − p01
      const v8f gx = d1 + d2, gy = d1 - d2;
      const v8f w = max8(zero, px_ux[2 * g + 1] - uy);
      const v8f wgx = w * gx;
      const v8f t11 = (w * gy) * gy, t12 = wgx * gy, t22 = wgx * gx;  // w·gy², w·gx·gy, w·gx²
      const v8f px = px_ux[2 * g];
      s.a11 += t11;
      row12 += t12;
      row22 += t22;
      s.b1 = fma8(t11, px, s.b1);
      s.b2 = fma8(t12, px, s.b2);
    }
    s.a12 += row12;
    s.a22 += row22;
    s.c12 = fma8(row12, splat8(py), s.c12);
    s.c22 = fma8(row22, splat8(py), s.c22);
  }
  return s;
}

}  // namespace

bool radial_symmetry_centre(const RowRing& img, int x_origin, const cv::Rect& allowed, double radius_px,
                            int max_iterations, double min_shift_px, double& x, double& y) {
  // Grid points (i + 0.5, j + 0.5) lie between pixels (i, j) … (i+1, j+1). The pixels used while the estimate
  // moves by up to `reach` from the start must lie in `allowed`.
  const double reach = radial_symmetry_reach(radius_px);
  const double r_w = radius_px + 0.5;  // window radius (weights fall to 0 there)
  const int half = int(std::ceil(r_w + reach));
  const int ci = int(std::floor(x)), cj = int(std::floor(y));
  const int i0 = ci - half, i1 = ci + half, j0 = cj - half, j1 = cj + half;
  if (i0 < allowed.x || j0 < allowed.y || i1 + 1 >= allowed.x + allowed.width || j1 + 1 >= allowed.y + allowed.height)
    return false;
  // Window weight: Epanechnikov taper in the squared distance, w = (1 − d²/r_w²)₊, which like Parthasarathy's
  // 1/d weighting favours gradients near the centre, goes smoothly to 0 at the window edge and needs no sqrt.
  // Each pass computes the gradients of the grid points within r_w of the estimate on the fly, 8 at a time;
  // lanes past the window get weight 0. Coordinates are relative to (ci, cj) for float precision. The gradient
  // is the 2 × 2 difference without its factor ½, which scales the normal equations and not their solution.
  // With t = (−gy, gx) the normal equations are Σ w t tᵀ c = Σ w t tᵀ p; the py-terms are summed per row.
  const double sx0 = x - ci, sy0 = y - cj;
  double cx = sx0, cy = sy0;
  const v8f lanes = lane_index8() + splat8(0.5f);
  const float inv_rw2 = float(1.0 / (r_w * r_w));
  // Per 8-lane group of a row: p_x, then 1 − (p_x − c_x)² / r_w² (on the stack for windows up to 32 px wide).
  v8f px_ux_local[8];
  std::vector<v8f> px_ux_heap;
  const int max_groups = (2 * half + 2 + 7) / 8 + 1;
  v8f* px_ux = px_ux_local;
  if (2 * max_groups > 8) {
    px_ux_heap.resize(2 * std::size_t(max_groups));
    px_ux = px_ux_heap.data();
  }
  for (int iter = 0; iter < max_iterations; ++iter) {
    const int ia = std::max(i0, ci + int(std::ceil(cx - r_w - 0.5)));
    const int ib = std::min(i1, ci + int(std::floor(cx + r_w - 0.5)));
    const int ja = std::max(j0, cj + int(std::ceil(cy - r_w - 0.5)));
    const int jb = std::min(j1, cj + int(std::floor(cy + r_w - 0.5)));
    const int groups = (ib - ia + 8) / 8;
    for (int g = 0; g < groups; ++g) {
      const v8f px = splat8(float(ia + 8 * g - ci)) + lanes;
      const v8f ex = px - splat8(float(cx));
      px_ux[2 * std::size_t(g)] = px;
      px_ux[2 * std::size_t(g) + 1] = splat8(1.0f) - ex * ex * splat8(inv_rw2);
    }
    const NormalSums sums = groups == 2
                                ? window_sums<2>(img, x_origin, ia, ja, jb, cj, groups, px_ux, float(cy), inv_rw2)
                                : window_sums<0>(img, x_origin, ia, ja, jb, cj, groups, px_ux, float(cy), inv_rw2);
    const v8f a11 = sums.a11, a12 = sums.a12, a22 = sums.a22, b1 = sums.b1, b2 = sums.b2, c12 = sums.c12,
              c22 = sums.c22;
    // A = Σ w t tᵀ = [[Σ w gy², −Σ w gx gy], [−Σ w gx gy, Σ w gx²]]; rhs = Σ w t tᵀ p.
    const double s11 = hsum8(a11), s12 = -double(hsum8(a12)), s22 = hsum8(a22);
    const double t1 = double(hsum8(b1)) - double(hsum8(c12));
    const double t2 = -double(hsum8(b2)) + double(hsum8(c22));
    const double det = s11 * s22 - s12 * s12;
    const double scale = s11 + s22;
    if (!(scale > 0) || !(det > 1e-6 * scale * scale)) return false;
    const double nx = (s22 * t1 - s12 * t2) / det;
    const double ny = (s11 * t2 - s12 * t1) / det;
    if (!std::isfinite(nx) || !std::isfinite(ny) || std::abs(nx - sx0) > reach || std::abs(ny - sy0) > reach)
      return false;
    const bool converged = std::abs(nx - cx) < min_shift_px && std::abs(ny - cy) < min_shift_px;
    cx = nx;
    cy = ny;
    if (converged) break;
  }
  x = ci + cx;
  y = cj + cy;
  return true;
}

}  // namespace grainflow::tracking::detail
