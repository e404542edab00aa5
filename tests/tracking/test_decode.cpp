// SPDX-License-Identifier: MIT
// Decoding (libspng for grey PNGs, libtiff for TIFFs, OpenCV for the rest) gives the pixels OpenCV's imread
// gave before, bit for bit; and the decode-ahead pipeline gives the same tracks.h5 whatever the thread count.
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include "grainflow/core/config.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/params.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/tracking/frames.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "grainflow/tracking/track.hpp"
#include "test_track_support.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {

// What the pipeline read before libspng: imread(IMREAD_UNCHANGED), colour to grey by OpenCV, then / full scale.
std::vector<float> opencv_pixels(const std::filesystem::path& path) {
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  REQUIRE(!m.empty());
  if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
  cv::Mat f;
  m.convertTo(f, CV_32F, m.depth() == CV_16U ? 1.0 / 65535.0 : 1.0 / 255.0);
  return std::vector<float>(f.ptr<float>(), f.ptr<float>() + f.total());
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Noise over a ramp: every byte value occurs, neighbours differ (all PNG filters get used).
cv::Mat noisy(int depth, std::uint64_t seed) {
  cv::Mat m(117, 203, depth);  // non-square, odd sizes
  std::mt19937_64 rng(seed);
  const int full = depth == CV_16U ? 65535 : 255;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const int v = std::clamp(int(full * (x + y) / (m.cols + m.rows)) + int(rng() % 41) - 20, 0, full);
      if (depth == CV_16U)
        m.at<std::uint16_t>(y, x) = std::uint16_t(v);
      else
        m.at<std::uint8_t>(y, x) = std::uint8_t(v);
    }
  return m;
}

std::vector<unsigned char> file_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

}  // namespace

TEST_CASE("decode: grey PNGs (libspng) and TIFFs (libtiff) read bit for bit as OpenCV read them", "[decode]") {
  test::ScratchDir dir("decode");
  std::vector<std::string> names;
  for (int depth : {CV_8U, CV_16U}) {
    const cv::Mat m = noisy(depth, 7 + std::uint64_t(depth));
    const std::string bits = depth == CV_16U ? "16" : "8";
    // zlib levels and strategies change the deflate stream; OpenCV picks the row filters.
    for (auto [level, strategy] : {std::pair{0, 0}, {1, 0}, {9, 0}, {6, 1}, {6, 2}, {6, 3}}) {
      const std::string name = "g" + bits + "_l" + std::to_string(level) + "_s" + std::to_string(strategy) + ".png";
      REQUIRE(cv::imwrite((dir / name).string(), m,
                          {cv::IMWRITE_PNG_COMPRESSION, level, cv::IMWRITE_PNG_STRATEGY, strategy}));
      names.push_back(name);
    }
    for (int compression : {1, 5, 8}) {  // none, LZW, Adobe deflate
      const std::string name = "g" + bits + "_c" + std::to_string(compression) + ".tif";
      REQUIRE(cv::imwrite((dir / name).string(), m, {cv::IMWRITE_TIFF_COMPRESSION, compression}));
      names.push_back(name);
    }
  }
  // Layouts left to OpenCV: colour, colour + alpha, 1-bit grey, 16-bit colour.
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{noisy(CV_8U, 1), noisy(CV_8U, 2), noisy(CV_8U, 3)}, bgr);
  REQUIRE(cv::imwrite((dir / "bgr.png").string(), bgr));
  cv::Mat bgra;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  REQUIRE(cv::imwrite((dir / "bgra.png").string(), bgra));
  REQUIRE(cv::imwrite((dir / "bilevel.png").string(), noisy(CV_8U, 4) > 128, {cv::IMWRITE_PNG_BILEVEL, 1}));
  cv::Mat bgr16;
  bgr.convertTo(bgr16, CV_16U, 257.0);
  REQUIRE(cv::imwrite((dir / "bgr16.png").string(), bgr16));
  // A JPEG named .png: decoded by its content, as OpenCV does.
  std::vector<unsigned char> jpeg;
  REQUIRE(cv::imencode(".jpg", noisy(CV_8U, 5), jpeg));
  std::ofstream(dir / "jpeg_named.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(jpeg.data()), std::streamsize(jpeg.size()));
  for (const char* n : {"bgr.png", "bgra.png", "bilevel.png", "bgr16.png", "jpeg_named.png"}) names.push_back(n);

  for (const auto& name : names) {
    INFO(name);
    const Image got = read_image(dir / name);
    CHECK(got.width == 203);
    CHECK(got.height == 117);
    CHECK(same_bits(got.pixels, opencv_pixels(dir / name)));
  }
  // The 16-bit files hold values up to 65535, so the folder reader's automatic bit depth is 16 as well.
  test::ScratchDir seq("decode-seq");
  std::filesystem::copy_file(dir / "g16_l6_s1.png", seq / "a.png");
  std::filesystem::copy_file(dir / "g16_c8.tif", seq / "b.tif");
  FrameSource src(seq.path());
  Frame f;
  for (const char* name : {"g16_l6_s1.png", "g16_c8.tif"}) {
    REQUIRE(src.next(f));
    CHECK(same_bits(f.image.pixels, opencv_pixels(dir / name)));
  }
}

TEST_CASE("decode: a damaged PNG is an InputError naming the file", "[decode]") {
  test::ScratchDir dir("decode");
  REQUIRE(cv::imwrite((dir / "good.png").string(), noisy(CV_8U, 9)));
  std::vector<unsigned char> bytes = file_bytes(dir / "good.png");
  // Flip a byte inside the image data: the chunk's CRC no longer matches.
  bytes[bytes.size() / 2] ^= 0x5a;
  std::ofstream(dir / "flipped.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  CHECK_THROWS_WITH(read_image(dir / "flipped.png"), Catch::Contains("flipped.png") && Catch::Contains("PNG"));
  bytes.resize(40);  // the header and part of the first chunk
  std::ofstream(dir / "stub.png", std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), 40);
  CHECK_THROWS_WITH(read_image(dir / "stub.png"), Catch::Contains("stub.png"));
  CHECK_THROWS_AS(FrameSource{dir.path()}, InputError);  // the folder's first frame (flipped.png) is damaged
}

namespace {
// tracks.h5 of `frames` on `threads` threads, as bytes; `ahead` gets the most frames decoded ahead of linking.
std::vector<unsigned char> tracks_file(const std::filesystem::path& frames, int threads, const std::string& yaml,
                                       const std::filesystem::path& out, std::size_t& ahead) {
  TrackSummary summary;
  const TrackTable t = track_frames(frames, read_track_config(ConfigDocument::from_string(yaml, "t.yaml")),
                                    RunOptions{true, threads}, &summary);
  REQUIRE(t.rows() > 1000);
  write_tracks_h5(t, out);
  ahead = summary.most_frames_ahead;
  return file_bytes(out);
}
}  // namespace

TEST_CASE(
    "track_frames decodes ahead on the worker threads: the same tracks.h5 bit for bit on 1, 2 and 3 "
    "threads, for a folder, a multi-page TIFF and a video; frames ahead bounded by 2 per thread",
    "[decode][track]") {
  test::ScratchDir dir("decode-track");
  const auto folder = dir / "png";
  std::filesystem::create_directories(folder);
  const FlowField flow{1.0, 0.5, 0.005, 80.0, 0.5, 200.0};
  test::write_ball_frames(folder, 9, 240, 160, 15.0, flow, 5);
  std::vector<cv::Mat> pages;
  {
    cv::VideoWriter video((dir / "clip.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                          cv::Size(240, 160), false);
    REQUIRE(video.isOpened());
    FrameSource src(folder);
    Frame f;
    while (src.next(f)) {
      cv::Mat m8, m16;
      cv::Mat(f.image.height, f.image.width, CV_32F, f.image.pixels.data()).convertTo(m8, CV_8U, 255.0);
      m8.convertTo(m16, CV_16U, 257.0);
      pages.push_back(m16);
      video.write(m8);
    }
  }
  REQUIRE(cv::imwritemulti((dir / "stack16.tif").string(), pages));
  const std::string plain = "tracking: {diameter_px: 15}\nvelocity: {frame_span: 2}\n";
  for (const auto& input : {folder, dir / "stack16.tif", dir / "clip.avi"}) {
    INFO(input.string());
    std::size_t ahead1 = 0, ahead2 = 0, ahead3 = 0;
    const auto one = tracks_file(input, 1, plain, dir / "t1.h5", ahead1);
    const auto two = tracks_file(input, 2, plain, dir / "t2.h5", ahead2);
    const auto three = tracks_file(input, 3, plain, dir / "t3.h5", ahead3);
    CHECK(one == two);
    CHECK(one == three);
    CHECK(ahead1 >= 1);
    CHECK(ahead1 <= 2);
    CHECK(ahead2 <= 4);
    CHECK(ahead3 <= 6);
  }
}
