// SPDX-License-Identifier: MIT
#pragma once
// Streaming input of an image sequence: a folder of images, a multi-page TIFF or a video file. Only the frame
// being read is held in memory, however long the sequence.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

/// A rectangle in image coordinates (px); width or height 0 means "the whole frame".
struct Roi {
  int x = 0, y = 0, width = 0, height = 0;
  bool whole() const { return width == 0 || height == 0; }
};

/// Which frames to read and how.
struct FrameSourceOptions {
  long first = 0;     ///< index of the first frame to read (0-based, in file order)
  long last = -1;     ///< index of the last frame to read, inclusive; −1 = to the end
  long step = 1;      ///< read every step-th frame (≥ 1)
  Roi roi;            ///< crop every frame to this rectangle (must lie inside the frame)
  bool invert = false;///< replace every intensity I by 1 − I (dark particles become bright)
};

/// One frame as read: its index in the sequence (0-based, before `step`), a name for messages, the pixels.
struct Frame {
  long index = 0;
  std::string name;  ///< the file name, or "file.tif page 3", or "video.avi frame 12"
  Image image;
};

/// Streams frames from `path`:
///  - a folder: every *.png, *.tif, *.tiff, *.bmp, *.jpg, *.jpeg in it (case-insensitive), natural sort order
///    ("frame2" before "frame10"); other files are ignored;
///  - a multi-page TIFF (one frame per page, read one page at a time);
///  - any other file OpenCV's VideoCapture opens (e.g. .avi, .mp4).
/// 8- and 16-bit, grey, colour or RGBA; intensities float32 in [0, 1] (see read_image).
/// Errors (InputError): missing path, a folder without images, an unsupported file, an unreadable or truncated
/// frame (names the file or page), a frame whose size differs from the first one (names the frame), a range or
/// ROI outside the sequence.
class FrameSource {
 public:
  explicit FrameSource(const std::filesystem::path& path, FrameSourceOptions options = {});
  ~FrameSource();
  FrameSource(FrameSource&&) noexcept;
  FrameSource& operator=(FrameSource&&) noexcept;

  /// Number of frames this source will deliver (after range and step). For a video it is the container's
  /// frame count, which some codecs only estimate; `next` then stops early at the real end.
  std::size_t size() const;
  /// Frame size after the ROI (px).
  int width() const;
  int height() const;
  /// Read the next frame into `frame`; false at the end. `frame`'s buffers are reused.
  bool next(Frame& frame);
  /// Frames decoded and kept by the source at this moment (for tests of bounded memory): 0 or 1.
  std::size_t frames_held() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grainflow::tracking
