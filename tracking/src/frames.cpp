// SPDX-License-Identifier: MIT
#include "grainflow/tracking/frames.hpp"

#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <mutex>
#include <vector>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/text.hpp"
#include "image_io_cv.hpp"
#include "opencv_io.hpp"
#include "tiff_pages.hpp"

namespace grainflow::tracking {
namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

namespace {
/// Pages of a classic (not Big) TIFF whose directories lie inside the file, and whether the chain of
/// directories ends properly (next offset 0). libtiff stops quietly at a directory beyond the end of a
/// truncated file, so that OpenCV's page count alone would silently drop the rest of the stack.
struct TiffChain {
  std::size_t pages = 0;
  bool complete = true;
};

TiffChain walk_tiff(const fs::path& path) {
  TiffChain c;
  std::ifstream f(path, std::ios::binary);
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  unsigned char h[8];
  if (ec || !f.read(reinterpret_cast<char*>(h), 8)) return c;
  const bool le = h[0] == 'I' && h[1] == 'I';
  if (!le && !(h[0] == 'M' && h[1] == 'M')) return c;
  auto u16 = [le](const unsigned char* p) { return le ? unsigned(p[0] | p[1] << 8) : unsigned(p[1] | p[0] << 8); };
  auto u32 = [le](const unsigned char* p) {
    return le ? std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24
              : std::uint32_t(p[3]) | std::uint32_t(p[2]) << 8 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[0]) << 24;
  };
  if (u16(h + 2) != 42) return c;  // BigTIFF (43) or not a TIFF: not checked here
  std::uint64_t offset = u32(h + 4);
  while (offset != 0 && c.pages < 1000000) {
    unsigned char n2[2];
    if (offset + 2 > size || !f.seekg(std::streamoff(offset)) || !f.read(reinterpret_cast<char*>(n2), 2)) {
      c.complete = false;
      return c;
    }
    const std::uint64_t next_at = offset + 2 + 12ull * u16(n2);
    unsigned char n4[4];
    if (next_at + 4 > size || !f.seekg(std::streamoff(next_at)) || !f.read(reinterpret_cast<char*>(n4), 4)) {
      c.complete = false;
      return c;
    }
    ++c.pages;
    offset = u32(n4);
  }
  return c;
}
}  // namespace

bool is_image_extension(const std::string& ext) {
  const std::string e = lower(ext);
  return e == ".png" || e == ".tif" || e == ".tiff" || e == ".bmp" || e == ".jpg" || e == ".jpeg";
}

bool is_tiff(const fs::path& p) {
  const std::string e = lower(p.extension().string());
  return e == ".tif" || e == ".tiff";
}

}  // namespace

struct FrameSource::Impl {
  enum class Kind { folder, multipage, video };
  Kind kind = Kind::folder;
  fs::path path;
  FrameSourceOptions options;
  std::vector<fs::path> files;  // folder
  std::size_t total = 0;        // frames in the whole sequence (before range and step)
  long last = 0;                // effective last index, inclusive
  long next_index = 0;          // next index to deliver
  opencv_io::Video video;
  std::unique_ptr<detail::TiffPages> tiff;  // multi-page TIFF, open for the whole sequence
  long video_position = 0;                  // index of the next frame the capture will decode
  int raw_width = 0, raw_height = 0;        // size of the first frame, before the ROI
  std::mutex mutex;                         // guards what follows, and the multi-page and video decoders
  std::size_t held = 0;
  cv::Mat mat;                       // the first frame, decoded by the constructor until next() takes it
  std::vector<unsigned char> bytes;  // the first frame's file
  int file_bits = 8, bits = 8;       // of the first frame; significant bits used to scale 16-bit values
  std::vector<std::string> skipped;  // hidden files of a folder
  std::size_t saturated = 0;         // frames with values above the significant bits
  long first_saturated_index = -1;   // the lowest such index: the same whichever thread read it first

  std::string frame_name(long index) const {
    switch (kind) {
      case Kind::folder:
        return files[std::size_t(index)].string();
      case Kind::multipage:
        return path.string() + " page " + std::to_string(index);
      case Kind::video:
        return path.string() + " frame " + std::to_string(index);
    }
    return path.string();
  }

  // Decode frame `index` into `mat` (`bytes`: the file's, reused); throws InputError naming the frame if it
  // cannot. Folder frames may be decoded on several threads at once; the multi-page and video decoders are
  // sequential (the caller holds `mutex`).
  void decode(long index, cv::Mat& mat, std::vector<unsigned char>& bytes) {
    const std::string name = frame_name(index);
    try {
      switch (kind) {
        case Kind::folder: {
          std::error_code ec;
          if (!fs::is_regular_file(files[std::size_t(index)], ec))
            throw InputError(name + ": the image disappeared while reading the sequence");
          detail::decode_file(files[std::size_t(index)].string(), mat, bytes);
          break;
        }
        case Kind::multipage: {
          if (tiff && tiff->read(std::size_t(index), mat)) break;
          // Layouts the strip reader does not take (tiled, palette, …): OpenCV, which re-opens the file.
          std::vector<cv::Mat> pages;
          if (!opencv_io::table().imreadmulti(path.string(), pages, int(index), 1) || pages.empty())
            mat.release();
          else
            mat = pages.front();
          break;
        }
        case Kind::video: {
          while (video_position < index) {
            if (!video.grab())
              throw InputError(name + ": the video ended early (at frame " + std::to_string(video_position) + ")");
            ++video_position;
          }
          if (!video.read(mat)) mat.release();
          ++video_position;
          break;
        }
      }
    } catch (const cv::Exception& e) {
      throw InputError(name + ": cannot decode the frame (" + e.msg + ")");
    }
    if (mat.empty()) throw InputError(name + ": cannot read the frame (truncated, corrupt or not an image)");
  }

  // The constructor's steps: open the sequence by kind (sets `total`), select first..last, read the first frame.
  void open_folder();
  void open_multipage();
  void open_video();
  void select_range();
  void read_first_frame();

  void check_size(long index, const cv::Mat& mat) const {
    if (mat.cols != raw_width || mat.rows != raw_height)
      throw InputError(frame_name(index) + ": frame is " + std::to_string(mat.cols) + "x" + std::to_string(mat.rows) +
                       " px but the first frame (" + frame_name(options.first) + ") is " + std::to_string(raw_width) +
                       "x" + std::to_string(raw_height) + " px; all frames of a sequence must have the same size");
  }
};

namespace {

/// Refuses options no sequence can satisfy, before the path is opened.
void check_options(const fs::path& path, const FrameSourceOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string() + ": no such file or folder of frames");
  if (options.step < 1) throw InputError("frame step must be >= 1, not " + std::to_string(options.step));
  if (options.first < 0) throw InputError("first frame must be >= 0, not " + std::to_string(options.first));
  if (options.roi.x < 0 || options.roi.y < 0 || options.roi.width < 0 || options.roi.height < 0)
    throw InputError("roi must have x, y >= 0 and width, height >= 0 (px)");
  if (options.bit_depth != 0 && options.bit_depth != 10 && options.bit_depth != 12 && options.bit_depth != 14 &&
      options.bit_depth != 16)
    throw InputError("input.bit_depth " + std::to_string(options.bit_depth) +
                     " is not one of auto (0), 10, 12, 14, 16 (significant bits of 16-bit files)");
}

}  // namespace

void FrameSource::Impl::open_folder() {
  kind = Kind::folder;
  std::error_code ec;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(path)) {
    if (!entry.is_regular_file(ec)) continue;
    const std::string name = entry.path().filename().string();
    // macOS resource forks (._frame.png), .DS_Store, Windows' Thumbs.db: never frames, often unreadable.
    if (name.starts_with(".") || lower(name) == "thumbs.db" || lower(name) == "desktop.ini") {
      skipped.push_back(name);
      continue;
    }
    if (is_image_extension(entry.path().extension().string())) names.push_back(name);
  }
  std::sort(skipped.begin(), skipped.end());
  if (names.empty())
    throw InputError(path.string() + ": folder contains no images (.png, .tif, .tiff, .bmp, .jpg, .jpeg)");
  std::sort(names.begin(), names.end(), natural_less);
  for (const auto& n : names) files.push_back(path / n);
  total = files.size();
}

void FrameSource::Impl::open_multipage() {
  kind = Kind::multipage;
  tiff = std::make_unique<detail::TiffPages>(path.string());
  total = tiff->pages();
  if (total == 0) throw InputError(path.string() + ": cannot read the TIFF (no readable page)");
  const TiffChain chain = walk_tiff(path);
  const bool wants_all = options.last < 0 || std::size_t(options.last) >= total;
  if (!chain.complete && wants_all)
    throw InputError(path.string() + ": the multi-page TIFF is truncated: only " + std::to_string(total) +
                     " page(s) are complete, the directory of the next lies beyond the end of the file. Copy "
                     "the file again, or pass --last " +
                     std::to_string(long(total) - 1) + " to track the complete pages only");
}

void FrameSource::Impl::open_video() {
  kind = Kind::video;
  // OpenCV's backends log their failed attempts loudly; the InputError below says what matters.
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  try {
    video = opencv_io::Video(path.string());  // loads the video back-ends: only video input pays for them
  } catch (const cv::Exception&) {
  }
  cv::utils::logging::setLogLevel(level);
  if (!video.opened())
    throw InputError(path.string() +
                     ": unsupported file: not a folder of images, a multi-page TIFF or a video "
                     "OpenCV can open");
  const double n = video.frame_count();
  total = n > 0 ? std::size_t(n) : 0;
  if (total == 0) throw InputError(path.string() + ": the video has no frames");
}

void FrameSource::Impl::select_range() {
  if (std::size_t(options.first) >= total)
    throw InputError("first frame " + std::to_string(options.first) + " is beyond the sequence " + path.string() +
                     " (" + std::to_string(total) + " frames)");
  last = options.last < 0 ? long(total) - 1 : std::min(options.last, long(total) - 1);
  if (last < options.first)
    throw InputError("last frame " + std::to_string(options.last) + " is before the first frame " +
                     std::to_string(options.first));
  next_index = options.first;
}

void FrameSource::Impl::read_first_frame() {
  // Read now: it fixes the size every other frame must have, and reports a bad first file early.
  decode(options.first, mat, bytes);
  raw_width = mat.cols;
  raw_height = mat.rows;
  file_bits = mat.depth() == CV_16U ? 16 : (mat.depth() == CV_8U ? 8 : 32);
  bits = file_bits == 16 ? (options.bit_depth ? options.bit_depth : detail::sixteen_bit_depth_of(mat)) : file_bits;
  held = 1;
  const Roi& r = options.roi;
  // In 64 bits: x + width of two ints can overflow.
  if (!r.whole() && (std::int64_t{r.x} + r.width > raw_width || std::int64_t{r.y} + r.height > raw_height))
    throw InputError("roi [" + std::to_string(r.x) + ", " + std::to_string(r.y) + ", " + std::to_string(r.width) +
                     ", " + std::to_string(r.height) + "] does not fit in the " + std::to_string(raw_width) + "x" +
                     std::to_string(raw_height) + " px frames of " + path.string());
}

FrameSource::FrameSource(const fs::path& path, FrameSourceOptions options) : impl_(std::make_unique<Impl>()) {
  check_options(path, options);
  Impl& s = *impl_;
  s.path = path;
  s.options = options;
  std::error_code ec;
  if (fs::is_directory(path, ec))
    s.open_folder();
  else if (is_tiff(path))
    s.open_multipage();
  else if (is_image_extension(path.extension().string()))
    throw InputError(path.string() + ": a single image is not a sequence; pass the folder that holds the frames");
  else
    s.open_video();
  s.select_range();
  s.read_first_frame();
}

FrameSource::~FrameSource() = default;
FrameSource::FrameSource(FrameSource&&) noexcept = default;
FrameSource& FrameSource::operator=(FrameSource&&) noexcept = default;

std::size_t FrameSource::size() const {
  const auto& s = *impl_;
  return std::size_t((s.last - s.options.first) / s.options.step + 1);
}

int FrameSource::width() const { return impl_->options.roi.whole() ? impl_->raw_width : impl_->options.roi.width; }
int FrameSource::height() const { return impl_->options.roi.whole() ? impl_->raw_height : impl_->options.roi.height; }

std::size_t FrameSource::frames_held() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->held;
}
int FrameSource::file_bit_depth() const { return impl_->file_bits; }
int FrameSource::bit_depth() const { return impl_->bits; }
const std::vector<std::string>& FrameSource::skipped_files() const { return impl_->skipped; }
std::size_t FrameSource::saturated_frames() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->saturated;
}
std::string FrameSource::first_saturated_frame() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->first_saturated_index < 0 ? std::string() : impl_->frame_name(impl_->first_saturated_index);
}

bool FrameSource::next(Frame& frame) {
  Impl& s = *impl_;
  long index = 0;
  // Per thread and reused: a fresh 2000 × 830 frame's buffers cost page faults and zero-filling worth a
  // tenth of its decoding.
  thread_local cv::Mat mat;
  thread_local std::vector<unsigned char> bytes;
  bool decoded = false;
  {
    // Claim the next index (and decode it here if the decoder is sequential); a folder's file is decoded
    // below, outside the lock, so that threads decode frames side by side.
    std::lock_guard lock(s.mutex);
    if (s.next_index > s.last) return false;
    index = s.next_index;
    s.next_index += s.options.step;
    if (s.held) {
      mat = std::move(s.mat);
      s.mat.release();
      s.held = 0;
      decoded = true;
    } else if (s.kind != Impl::Kind::folder) {
      try {
        s.decode(index, mat, bytes);
        decoded = true;
      } catch (const InputError&) {
        // A video whose container overstated its frame count simply ends here.
        if (s.kind == Impl::Kind::video && index > s.options.first) {
          s.last = index - 1;
          return false;
        }
        throw;
      }
    }
  }
  if (!decoded) s.decode(index, mat, bytes);
  s.check_size(index, mat);
  frame.index = index;
  frame.position = std::size_t((index - s.options.first) / s.options.step);
  frame.name = s.frame_name(index);
  const Roi& r = s.options.roi;
  const cv::Mat view = r.whole() ? mat : mat(cv::Rect(r.x, r.y, r.width, r.height));
  if (s.file_bits == 16 && s.bits < 16 && detail::sixteen_bit_depth_of(mat) > s.bits) {
    std::lock_guard lock(s.mutex);
    ++s.saturated;
    if (s.first_saturated_index < 0 || index < s.first_saturated_index) s.first_saturated_index = index;
  }
  detail::mat_to_image(view, frame.image, frame.name, s.file_bits == 16 ? s.bits : 16);
  if (s.options.invert)
    for (float& p : frame.image.pixels) p = 1.0f - p;
  return true;
}

}  // namespace grainflow::tracking
