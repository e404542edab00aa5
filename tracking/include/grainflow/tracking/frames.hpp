// SPDX-License-Identifier: MIT
#pragma once
// Streaming input of an image sequence: a folder of images, a multi-page TIFF or a video file. Only the frame
// being read is held in memory, however long the sequence.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "grainflow/tracking/image.hpp"

namespace grainflow::tracking {

/// A rectangle in image coordinates (px); width or height 0 means "the whole frame".
struct Roi {
  int x = 0, y = 0, width = 0, height = 0;
  bool whole() const { return width == 0 || height == 0; }
};

/// Which frames to read and how.
struct FrameSourceOptions {
  long first = 0;       ///< index of the first frame to read (0-based, in file order)
  long last = -1;       ///< index of the last frame to read, inclusive; −1 = to the end
  long step = 1;        ///< read every step-th frame (≥ 1)
  Roi roi;              ///< crop every frame to this rectangle (must lie inside the frame)
  bool invert = false;  ///< replace every intensity I by 1 − I (dark particles become bright)
  /// Significant bits of 16-bit files (YAML input.bit_depth: auto | 10 | 12 | 14 | 16): intensities are
  /// value / (2^bits − 1), so that a 12-bit camera's frames in 16-bit TIFFs give the same intensities, masses
  /// and thresholds as 8-bit frames of the same scene. 0 = auto: the smallest of 12, 14, 16 that holds the
  /// first frame's largest value (a 10-bit camera reads as 12-bit: set 10). Values above the depth saturate
  /// at 1 (counted by saturated_frames()). 8-bit files are always value / 255.
  int bit_depth = 0;
};

/// One frame as read: its index in the sequence (0-based, before `step`), its position among the frames
/// delivered, a name for messages, the pixels.
struct Frame {
  long index = 0;
  std::size_t position = 0;  ///< place among the frames delivered: 0, 1, 2, … (after range and step)
  std::string name;          ///< the file name, or "file.tif page 3", or "video.avi frame 12"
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
  /// Read the next frame into `frame`; false at the end. `frame`'s buffers are reused. Thread-safe: threads
  /// calling next() at once get successive frames (each its own), and the files of a folder are decoded side by
  /// side; a multi-page TIFF's pages and a video's frames are decoded one at a time, in order.
  bool next(Frame& frame);
  /// Frames decoded and kept by the source at this moment (for tests of bounded memory): 0 or 1 (the first,
  /// decoded by the constructor to fix the size, until next() delivers it).
  std::size_t frames_held() const;
  /// Bits per value of the files (8 or 16) and the significant bits used to scale them (8, 10, 12, 14, 16).
  int file_bit_depth() const;
  int bit_depth() const;
  /// Files of a folder left out because they are hidden or system files (`._*`, `.DS_Store`, `Thumbs.db`,
  /// any name starting with a dot), by name.
  const std::vector<std::string>& skipped_files() const;
  /// Frames delivered so far with 16-bit values above 2^bit_depth() − 1 (clamped to 1), and the name of the one
  /// with the lowest index ("" if none).
  std::size_t saturated_frames() const;
  std::string first_saturated_frame() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace grainflow::tracking
