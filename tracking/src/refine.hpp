// SPDX-License-Identifier: MIT
#pragma once
// Private: per-feature refinements used by locate().
#include <vector>

#include <opencv2/core.hpp>

namespace grainflow::tracking::detail {

/// Radial-symmetry centre (Parthasarathy, Nature Methods 9, 724 (2012)) of the intensity pattern in `img`
/// (CV_32F). Gradients are taken once per feature on the half-pixel grid (2 × 2 differences) around the start;
/// each defines a line through its grid point p_k along the gradient g_k, and the centre is the weighted
/// least-squares point nearest to all lines:  c = argmin Σ_k w_k |g_k|² ((c − p_k) · t̂_k)²,  t̂_k ⟂ g_k,  with a
/// window weight w_k = (1 − |p_k − c₀|² / r_w²)₊ about the current estimate c₀ (r_w = radius_px + 0.5),
/// iterated with c₀ ← c. The window is kept inside the particle's own disc, where the pattern is symmetric about
/// the true centre whatever the neighbours do.
class RadialSymmetry {
 public:
  /// Refine (x, y) in place; returns false (leaving x, y unchanged) if the window leaves the image or holds no
  /// usable gradient, or the centre runs off by more than the window radius.
  bool refine(const cv::Mat& img, double radius_px, int max_iterations, double& x, double& y);

 private:
  std::vector<float> px_, py_, wxx_, wxy_, wyy_;  // grid points and |g|² t tᵀ with t ⟂ g
};

}  // namespace grainflow::tracking::detail
