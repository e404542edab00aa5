// SPDX-License-Identifier: MIT
#pragma once
// Punch-frame alignment: bring every frame into the frame of reference of the punch, so that the punch is
// stationary and the material streams past it.
//
// Sign convention: in the lab frame the camera sees the punch move DOWN the image, i.e. towards +y (increasing
// row), by s(t) = speed_mm_s · t / pixel_size_mm pixels at time t = (frame − first frame) / fps. Alignment moves
// frame content by −s(t) along y (up the image), so the punch stays where it was in the first frame and
// stationary material appears to stream UPWARDS (−y in image rows, +y in the paper's physical axes) at the punch
// speed — the paper's view (Sec. 2.2).
#include <memory>

#include "grainflow/core/params.hpp"
#include "grainflow/tracking/frames.hpp"
#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

enum class Interpolation { linear, cubic };

/// Move `image` by (dx_px, dy_px): out(x, y) = in(x − dx, y − dy), sub-pixel (cv::warpAffine); pixels brought in
/// from outside the image replicate the border.
Image shift_image(const Image& image, double dx_px, double dy_px, Interpolation interpolation = Interpolation::linear);

/// The punch displacement (px, +y = down the image) at `frames_elapsed` frames after the first frame.
double punch_shift_px(double frames_elapsed, const PunchParams& punch, const CameraParams& camera);

/// Aligns the frames of one sequence (stateful for `template`: the first frame is the reference).
///  - `punch.align: none`: frames unchanged;
///  - `shift`: every frame moved by −punch_shift_px (known punch speed);
///  - `template`: the shift measured by normalised cross-correlation (cv::matchTemplate, parabolic sub-pixel
///    peak) of `template_roi` of the first frame (the punch, or any textured region that moves with it; whole
///    frame's central half if empty) within a search area around the previous frame's shift, so the punch may travel
///    any distance over the sequence but at most half the window per frame. (cv::phaseCorrelate was tried first and
///    gave sub-pixel errors up to 1 px and outliers on test textures.)
class PunchAligner {
 public:
  PunchAligner(const PunchParams& punch, const CameraParams& camera, Roi template_roi = {},
               Interpolation interpolation = Interpolation::linear);
  ~PunchAligner();
  PunchAligner(PunchAligner&&) noexcept;
  PunchAligner& operator=(PunchAligner&&) noexcept;

  /// Align `image` (frame `frames_elapsed` after the first, in frames) in place. For `template`, frames must be
  /// passed in increasing order, starting with the reference (elapsed 0).
  void align(Image& image, double frames_elapsed);
  /// Punch displacement (dx, dy) in px found for the last aligned frame (0 for `none`).
  double last_shift_x_px() const;
  double last_shift_y_px() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grainflow::tracking
