// SPDX-License-Identifier: MIT
#include "grainflow/tracking/annotate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "grainflow/core/errors.hpp"
#include "image_io_cv.hpp"
#include "opencv_io.hpp"

namespace grainflow::tracking {
namespace {

// A bright, well-separated colour per track id (golden-ratio hues), BGR.
cv::Scalar track_colour(long long id) {
  if (id < 0) return {255, 255, 255};
  const double h = std::fmod(double(id) * 0.618033988749895, 1.0) * 180.0;
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h, 230, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

void write_png(const cv::Mat& m, const std::filesystem::path& path) {
  bool ok = false;
  try {
    ok = opencv_io::table().imwrite(path.string(), m);
  } catch (const cv::Exception&) {
  }
  if (!ok) throw InputError(path.string() + ": cannot write the annotation (folder not writable?)");
}

}  // namespace

void write_overlay(const Image& image, const FeatureTable& features, const std::vector<long long>& ids, int diameter_px,
                   const std::filesystem::path& path) {
  cv::Mat grey;
  detail::as_mat(image).convertTo(grey, CV_8U, 255.0);
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  constexpr int shift = 4;  // sub-pixel centres: cv::circle takes fixed-point coordinates
  const double scale = double(1 << shift);
  for (std::size_t k = 0; k < features.size_rows(); ++k) {
    const cv::Point c(int(std::lround(features.x[k] * scale)), int(std::lround(features.y[k] * scale)));
    const long long id = k < ids.size() ? ids[k] : -1;
    cv::circle(out, c, int(std::lround(0.5 * diameter_px * scale)), track_colour(id), 1, cv::LINE_AA, shift);
  }
  write_png(out, path);
}

void write_mass_histogram(const std::vector<double>& accepted, const std::vector<double>& rejected, double threshold,
                          const std::filesystem::path& path) {
  const int w = 640, h = 400, left = 60, right = 20, top = 30, bottom = 50, bins = 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double lo = 1e300, hi = 0;
  for (const auto* v : {&accepted, &rejected})
    for (double m : *v)
      if (m > 0) lo = std::min(lo, m), hi = std::max(hi, m);
  if (threshold > 0) lo = std::min(lo, threshold), hi = std::max(hi, threshold);
  if (!(hi > 0)) lo = 0.01, hi = 1.0;
  lo = std::pow(10.0, std::floor(std::log10(lo)));
  hi = std::pow(10.0, std::ceil(std::log10(hi)));
  if (hi <= lo) hi = lo * 10;
  lo = std::max(lo, hi * 1e-6);  // six decades at most: smaller masses (noise maxima) go to the first bin
  const double l0 = std::log10(lo), l1 = std::log10(hi);
  auto bin_of = [&](double m) { return std::clamp(int((std::log10(m) - l0) / (l1 - l0) * bins), 0, bins - 1); };
  std::vector<double> ca(bins, 0), cr(bins, 0);
  for (double m : accepted)
    if (m > 0) ++ca[std::size_t(bin_of(m))];
  for (double m : rejected)
    if (m > 0) ++cr[std::size_t(bin_of(m))];
  double cmax = 1;
  for (int b = 0; b < bins; ++b) cmax = std::max({cmax, ca[std::size_t(b)], cr[std::size_t(b)]});
  const int pw = w - left - right, ph = h - top - bottom;
  auto x_of = [&](double logm) { return left + int((logm - l0) / (l1 - l0) * pw); };
  // Counts on a square-root axis, so that the few balls beside thousands of noise maxima stay visible.
  auto y_of = [&](double c) { return top + ph - int(std::sqrt(c / cmax) * ph); };
  for (int b = 0; b < bins; ++b) {
    const int x0 = left + b * pw / bins, x1 = left + (b + 1) * pw / bins - 1;
    if (cr[std::size_t(b)] > 0)
      cv::rectangle(img, cv::Point(x0, y_of(cr[std::size_t(b)])), cv::Point(x1, top + ph), cv::Scalar(170, 170, 170),
                    cv::FILLED);
    if (ca[std::size_t(b)] > 0)
      cv::rectangle(img, cv::Point(x0, y_of(ca[std::size_t(b)])), cv::Point(x1, top + ph), cv::Scalar(200, 90, 30),
                    cv::FILLED);
  }
  cv::rectangle(img, cv::Point(left, top), cv::Point(left + pw, top + ph), cv::Scalar(0, 0, 0), 1);
  for (int e = int(std::round(l0)); e <= int(std::round(l1)); ++e) {
    const int x = x_of(e);
    cv::line(img, cv::Point(x, top + ph), cv::Point(x, top + ph + 5), cv::Scalar(0, 0, 0), 1);
    char t[16];
    std::snprintf(t, sizeof t, "%g", std::pow(10.0, e));
    cv::putText(img, t, cv::Point(x - 12, top + ph + 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  cv::putText(img, "mass (band-passed, intensities in [0,1]); blue: features, grey: dropped maxima",
              cv::Point(left, h - 10), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (threshold > 0) {
    const int x = x_of(std::log10(threshold));
    cv::line(img, cv::Point(x, top), cv::Point(x, top + ph), cv::Scalar(0, 0, 255), 2);
    char t[64];
    std::snprintf(t, sizeof t, "threshold %.3g", threshold);
    cv::putText(img, t, cv::Point(std::min(x + 4, w - 150), top + 15), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  write_png(img, path);
}

}  // namespace grainflow::tracking
