// SPDX-License-Identifier: MIT
#pragma once
// Private to grainflow's libraries: OpenCV's image codecs and video back-ends, loaded on first use from the
// module libgrainflow_opencv_io.so instead of being linked. Linked, they load GDAL, FFmpeg, GStreamer and about
// 220 other libraries at every start of every program (0.4 s wall, more than tracking 20 frames); loaded, they
// cost that only for what needs them: video input, BMP/JPEG and colour or palette frames, writing images.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace grainflow::opencv_io {

/// The module's entry points (cv::imread & co. with the same meaning; reading always IMREAD_UNCHANGED).
struct Table {
  cv::Mat (*imread)(const std::string& path);
  bool (*imreadmulti)(const std::string& path, std::vector<cv::Mat>& pages, int start, int count);
  bool (*imencode)(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>& bytes);
  bool (*imwrite)(const std::string& path, const cv::Mat& image);
  void* (*video_open)(const std::string& path);  ///< nullptr if no back-end opens `path`
  void (*video_close)(void* video);
  bool (*video_grab)(void* video);
  bool (*video_read)(void* video, cv::Mat& out);
  double (*video_frame_count)(void* video);
};

/// The loaded module's table: loads it on the first call (thread-safe). Throws std::runtime_error naming the
/// places tried if the module is missing (a broken build or installation, not bad input).
const Table& table();

/// A cv::VideoCapture living in the module; empty (`!opened()`) if no back-end opens the file.
class Video {
 public:
  Video() = default;
  explicit Video(const std::string& path);
  bool opened() const { return handle_ != nullptr; }
  bool grab();
  bool read(cv::Mat& out);
  double frame_count();

 private:
  struct Close {
    void operator()(void* v) const;
  };
  std::unique_ptr<void, Close> handle_;
};

}  // namespace grainflow::opencv_io

extern "C" {
/// The module's one exported symbol.
const grainflow::opencv_io::Table* grainflow_opencv_io_table();
}
