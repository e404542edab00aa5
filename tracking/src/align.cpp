// SPDX-License-Identifier: MIT
#include "grainflow/tracking/align.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "grainflow/core/errors.hpp"
#include "image_io_cv.hpp"

namespace grainflow::tracking {

Image shift_image(const Image& image, double dx_px, double dy_px, Interpolation interpolation) {
  Image out(image.width, image.height);
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx_px, 0, 1, dy_px);
  cv::Mat dst = detail::as_mat(out);
  cv::warpAffine(detail::as_mat(image), dst, m, dst.size(),
                 interpolation == Interpolation::cubic ? cv::INTER_CUBIC : cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

double punch_shift_px(double frames_elapsed, const PunchParams& punch, const CameraParams& camera) {
  return punch.speed_mm_s * (frames_elapsed / camera.fps) / camera.pixel_size_mm;
}

struct PunchAligner::Impl {
  PunchParams punch;
  CameraParams camera;
  Roi roi;
  Interpolation interpolation;
  cv::Mat reference;  // template window of the first frame (CV_32F), for `template`
  cv::Mat window;     // Hanning window for phaseCorrelate
  double sx = 0, sy = 0;
};

PunchAligner::PunchAligner(const PunchParams& punch, const CameraParams& camera, Roi template_roi,
                           Interpolation interpolation)
    : impl_(std::make_unique<Impl>()) {
  impl_->punch = punch;
  impl_->camera = camera;
  impl_->roi = template_roi;
  impl_->interpolation = interpolation;
  if (punch.align != "none" && punch.align != "shift" && punch.align != "template")
    throw InputError("punch.align must be none, shift or template, not '" + punch.align + "'");
}
PunchAligner::~PunchAligner() = default;
PunchAligner::PunchAligner(PunchAligner&&) noexcept = default;
PunchAligner& PunchAligner::operator=(PunchAligner&&) noexcept = default;

double PunchAligner::last_shift_x_px() const { return impl_->sx; }
double PunchAligner::last_shift_y_px() const { return impl_->sy; }

void PunchAligner::align(Image& image, double frames_elapsed) {
  Impl& s = *impl_;
  if (s.punch.align == "none") return;
  if (s.punch.align == "shift") {
    s.sx = 0;
    s.sy = punch_shift_px(frames_elapsed, s.punch, s.camera);
  } else {
    Roi r = s.roi;
    if (r.whole()) r = Roi{0, 0, image.width, image.height};
    if (r.x + r.width > image.width || r.y + r.height > image.height)
      throw InputError("input.template_roi does not fit in the " + std::to_string(image.width) + "x" +
                       std::to_string(image.height) + " px frames");
    const cv::Mat frame = detail::as_mat(image);
    if (s.reference.empty()) {
      s.reference = frame(cv::Rect(r.x, r.y, r.width, r.height)).clone();
      cv::createHanningWindow(s.window, s.reference.size(), CV_32F);
      s.sx = s.sy = 0;
    } else {
      // Look where the punch should be now (the last shift, rounded), then measure the remaining sub-pixel shift.
      int ox = int(std::lround(s.sx)), oy = int(std::lround(s.sy));
      ox = std::clamp(ox, -r.x, image.width - r.x - r.width);
      oy = std::clamp(oy, -r.y, image.height - r.y - r.height);
      const cv::Mat current = frame(cv::Rect(r.x + ox, r.y + oy, r.width, r.height)).clone();
      const cv::Point2d d = cv::phaseCorrelate(s.reference, current, s.window);
      s.sx = ox + d.x;
      s.sy = oy + d.y;
    }
  }
  if (s.sx == 0 && s.sy == 0) return;
  image = shift_image(image, -s.sx, -s.sy, s.interpolation);
}

}  // namespace grainflow::tracking
