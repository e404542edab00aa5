// SPDX-License-Identifier: MIT
// The module libgrainflow_opencv_io.so: the only code linked against OpenCV's imgcodecs and videoio.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "opencv_io.hpp"

namespace {

cv::Mat imread(const std::string& path) { return cv::imread(path, cv::IMREAD_UNCHANGED); }

bool imreadmulti(const std::string& path, std::vector<cv::Mat>& pages, int start, int count) {
  return cv::imreadmulti(path, pages, start, count, cv::IMREAD_UNCHANGED);
}

bool imencode(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>& bytes) {
  return cv::imencode(ext, image, bytes);
}

bool imwrite(const std::string& path, const cv::Mat& image) { return cv::imwrite(path, image); }

void* video_open(const std::string& path) {
  auto video = std::make_unique<cv::VideoCapture>();
  video->open(path);
  return video->isOpened() ? video.release() : nullptr;
}

void video_close(void* v) { delete static_cast<cv::VideoCapture*>(v); }
bool video_grab(void* v) { return static_cast<cv::VideoCapture*>(v)->grab(); }
bool video_read(void* v, cv::Mat& out) { return static_cast<cv::VideoCapture*>(v)->read(out); }
double video_frame_count(void* v) { return static_cast<cv::VideoCapture*>(v)->get(cv::CAP_PROP_FRAME_COUNT); }

const grainflow::opencv_io::Table the_table{imread,      imreadmulti, imencode,   imwrite,          video_open,
                                            video_close, video_grab,  video_read, video_frame_count};

}  // namespace

extern "C" __attribute__((visibility("default"))) const grainflow::opencv_io::Table* grainflow_opencv_io_table() {
  return &the_table;
}
