// SPDX-License-Identifier: MIT
#pragma once
// Private: per-feature refinements used by locate().
#include <opencv2/core/types.hpp>

#include "bandpass.hpp"

namespace grainflow::tracking::detail {

/// Radial-symmetry centre (Parthasarathy, Nature Methods 9, 724 (2012)) of the intensity pattern in the rows
/// `img`. Gradients g_k are taken on the half-pixel grid p_k (2 × 2 differences); each defines a line through p_k
/// along g_k, and the centre is the weighted least-squares point nearest to all lines:
/// c = argmin Σ_k w_k |g_k|² ((c − p_k) · t̂_k)²,  t̂_k ⟂ g_k,  with a window weight w_k = (1 − |p_k − c₀|² / r_w²)₊
/// about the current estimate c₀ (r_w = radius_px + 0.5), iterated with c₀ ← c (at most max_iterations passes,
/// stopping when a pass moves c by less than min_shift_px in x and y). The window is kept inside the
/// particle's own disc, where the pattern is symmetric about the true centre whatever the neighbours do.
/// Element 0 of the rows of `img` is column x_origin.
/// Refines (x, y) (frame px) in place; returns false (leaving x, y unchanged) if the pixels the window may use
/// (it may move radial_symmetry_reach from the start) leave `allowed`, it holds no usable gradient, or the centre runs
/// off by more than radial_symmetry_reach. How far (px, per axis) radial_symmetry_centre may move the estimate from its
/// start: 1 px, or 0.15 × the window radius for large windows (the centroid of a large ball beside a much darker region
/// is > 1 px off).
inline double radial_symmetry_reach(double radius_px) { return radius_px * 0.15 > 1.0 ? radius_px * 0.15 : 1.0; }

bool radial_symmetry_centre(const RowRing& img, int x_origin, const cv::Rect& allowed, double radius_px,
                            int max_iterations, double min_shift_px, double& x, double& y);

}  // namespace grainflow::tracking::detail
