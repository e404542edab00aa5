// SPDX-License-Identifier: MIT
#pragma once
// Private: per-feature refinements used by locate().
#include <opencv2/core.hpp>

namespace grainflow::tracking::detail {

/// Radial-symmetry centre (Parthasarathy, Nature Methods 9, 724 (2012)) of the intensity pattern in `img`
/// (CV_32F) within `radius_px` of the estimate (x, y), which is updated in place. Gradients are taken on the
/// half-pixel grid (2 × 2 differences); each defines a line through its grid point along the gradient, and the
/// centre is the weighted least-squares point nearest to all lines, with weight |∇I|² / (distance to the
/// estimate + 1) and a 1-px soft edge on the window so that the result varies smoothly with the estimate.
/// Returns false if the window is degenerate (no gradient) or leaves the image.
bool radial_symmetry_centre(const cv::Mat& img, double radius_px, double& x, double& y);

}  // namespace grainflow::tracking::detail
