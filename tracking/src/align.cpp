// SPDX-License-Identifier: MIT
#include "grainflow/tracking/align.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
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
  double sx = 0, sy = 0;
};

PunchAligner::PunchAligner(const PunchParams& punch, const CameraParams& camera, Roi template_roi,
                           Interpolation interpolation)
    : impl_(std::make_unique<Impl>()) {
  impl_->punch = punch;
  impl_->camera = camera;
  impl_->roi = template_roi;
  impl_->interpolation = interpolation;
}
PunchAligner::~PunchAligner() = default;
PunchAligner::PunchAligner(PunchAligner&&) noexcept = default;
PunchAligner& PunchAligner::operator=(PunchAligner&&) noexcept = default;

double PunchAligner::last_shift_x_px() const { return impl_->sx; }
double PunchAligner::last_shift_y_px() const { return impl_->sy; }

void PunchAligner::align(Image& image, double frames_elapsed) {
  Impl& s = *impl_;
  if (s.punch.align == PunchAlign::none) return;
  if (s.punch.align == PunchAlign::shift) {
    s.sx = 0;
    s.sy = punch_shift_px(frames_elapsed, s.punch, s.camera);
  } else {
    Roi r = s.roi;
    if (r.whole()) r = Roi{image.width / 4, image.height / 4, image.width / 2, image.height / 2};
    if (r.x + r.width > image.width || r.y + r.height > image.height)
      throw InputError("input.template_roi does not fit in the " + std::to_string(image.width) + "x" +
                       std::to_string(image.height) + " px frames");
    const cv::Mat frame = detail::as_mat(image);
    if (s.reference.empty()) {
      s.reference = frame(cv::Rect(r.x, r.y, r.width, r.height)).clone();
      s.sx = s.sy = 0;
    } else {
      // Look where the punch should be now (the last shift, rounded), then measure the remaining sub-pixel shift.
      const int ox = int(std::lround(s.sx)), oy = int(std::lround(s.sy));
      // Normalised cross-correlation of the reference window over a search area around the predicted place
      // (cv::matchTemplate), peak refined to sub-pixel by a parabola through the neighbours along each axis.
      // cv::phaseCorrelate was tried first: on smooth or band-limited test textures its sub-pixel peak was off by
      // up to a pixel and it produced outliers, so it is not used.
      const int margin = std::max(8, std::max(r.width, r.height) / 2);
      const int x0 = std::max(0, r.x + ox - margin), y0 = std::max(0, r.y + oy - margin);
      const int x1 = std::min(image.width, r.x + ox + r.width + margin);
      const int y1 = std::min(image.height, r.y + oy + r.height + margin);
      if (x1 - x0 < r.width || y1 - y0 < r.height)
        throw InputError("punch.align: template: the punch window left the frame (shift " + std::to_string(s.sy) +
                         " px); choose a smaller input.template_roi higher up on the punch");
      cv::Mat score;
      cv::matchTemplate(frame(cv::Rect(x0, y0, x1 - x0, y1 - y0)), s.reference, score, cv::TM_CCOEFF_NORMED);
      cv::Point best;
      cv::minMaxLoc(score, nullptr, nullptr, nullptr, &best);
      auto parabola = [](double m, double c, double p) {
        const double den = m - 2 * c + p;
        return den < 0 ? 0.5 * (m - p) / den : 0.0;
      };
      double fx = 0, fy = 0;
      if (best.x > 0 && best.x < score.cols - 1)
        fx = parabola(score.at<float>(best.y, best.x - 1), score.at<float>(best.y, best.x),
                      score.at<float>(best.y, best.x + 1));
      if (best.y > 0 && best.y < score.rows - 1)
        fy = parabola(score.at<float>(best.y - 1, best.x), score.at<float>(best.y, best.x),
                      score.at<float>(best.y + 1, best.x));
      const double ex = x0 + best.x + fx - r.x, ey = y0 + best.y + fy - r.y;
      s.sx = ex;
      s.sy = ey;
    }
  }
  if (s.sx == 0 && s.sy == 0) return;
  image = shift_image(image, -s.sx, -s.sy, s.interpolation);
}

}  // namespace grainflow::tracking
