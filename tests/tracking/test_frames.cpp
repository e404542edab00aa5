// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/frames.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "test_track_support.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {
std::vector<Frame> read_all(FrameSource& src) {
  std::vector<Frame> out;
  Frame f;
  while (src.next(f)) out.push_back(f);
  return out;
}
}  // namespace

TEST_CASE("frames: a folder is read in natural order, other files ignored", "[frames]") {
  test::ScratchDir dir("frames");
  // Frame k has intensity offset 0.05·k; names sort wrongly as plain strings.
  const std::vector<std::string> names = {"f1.png", "f2.png", "f10.png", "f3.PNG"};
  const std::vector<int> k = {1, 2, 10, 3};
  for (std::size_t i = 0; i < names.size(); ++i)
    write_image(test::pattern_image(40, 30, 0.05f * float(k[i])), dir / names[i], 16);
  test::write_text(dir / "notes.txt", "ignored");
  FrameSourceOptions o16;
  o16.bit_depth = 16;  // these dim 16-bit frames would read as 14-bit under auto (tested in test_bitdepth.cpp)
  FrameSource src(dir.path(), o16);
  CHECK(src.size() == 4);
  CHECK(src.width() == 40);
  CHECK(src.height() == 30);
  const auto frames = read_all(src);
  REQUIRE(frames.size() == 4);
  const std::vector<int> expected = {1, 2, 3, 10};
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(frames[i].index == long(i));
    CHECK(frames[i].image.at(0, 0) == Approx(0.05 * expected[i]).margin(1e-4));
  }
  CHECK(frames[3].name.find("f10.png") != std::string::npos);
}

TEST_CASE("frames: range, step, ROI and invert", "[frames]") {
  test::ScratchDir dir("frames");
  for (int i = 0; i < 8; ++i)
    write_image(test::pattern_image(50, 20, 0.1f * float(i)), dir / ("img" + std::to_string(i) + ".tif"), 8);
  FrameSourceOptions o;
  o.first = 1;
  o.last = 5;
  o.step = 2;
  o.roi = {10, 4, 20, 8};
  o.invert = true;
  FrameSource src(dir.path(), o);
  CHECK(src.size() == 3);
  CHECK(src.width() == 20);
  CHECK(src.height() == 8);
  const auto frames = read_all(src);
  REQUIRE(frames.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const int idx = 1 + 2 * int(i);
    CHECK(frames[i].index == idx);
    REQUIRE(frames[i].image.width == 20);
    // Pixel (0,0) of the ROI is pixel (10,4) of the file; inverted.
    const double raw = 0.1 * idx + 0.002 * 10 + 0.001 * 4;
    CHECK(frames[i].image.at(0, 0) == Approx(1.0 - raw).margin(1.0 / 255.0));
  }
  o.roi = {40, 0, 20, 8};  // sticks out of the 50 px wide frames
  CHECK_THROWS_WITH(FrameSource(dir.path(), o), Catch::Contains("roi"));
  o.roi = {};
  o.first = 9;
  CHECK_THROWS_WITH(FrameSource(dir.path(), o), Catch::Contains("beyond"));
}

TEST_CASE("frames: multi-page TIFF, read page by page", "[frames]") {
  test::ScratchDir dir("frames");
  std::vector<cv::Mat> pages;
  for (int i = 0; i < 5; ++i) pages.emplace_back(12, 16, CV_16UC1, cv::Scalar(1000 * (i + 1)));
  REQUIRE(cv::imwritemulti((dir / "stack.tif").string(), pages));
  FrameSourceOptions o;
  o.step = 2;
  o.bit_depth = 16;  // values 1000 … 5000: auto would read them as 12-bit
  FrameSource src(dir / "stack.tif", o);
  CHECK(src.size() == 3);
  const auto frames = read_all(src);
  REQUIRE(frames.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(frames[i].image.at(3, 3) == Approx(1000.0 * double(2 * i + 1) / 65535.0).margin(1e-6));
    CHECK(frames[i].name.find("page " + std::to_string(2 * i)) != std::string::npos);
  }
}

TEST_CASE("frames: a video file", "[frames]") {
  test::ScratchDir dir("frames");
  const auto path = dir / "clip.avi";
  {
    cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48), false);
    REQUIRE(writer.isOpened());
    for (int i = 0; i < 6; ++i) writer.write(cv::Mat(48, 64, CV_8UC1, cv::Scalar(30 * (i + 1))));
  }
  FrameSourceOptions o;
  o.first = 1;
  FrameSource src(path, o);
  CHECK(src.size() == 5);
  const auto frames = read_all(src);
  REQUIRE(frames.size() == 5);
  for (std::size_t i = 0; i < 5; ++i)
    CHECK(frames[i].image.at(10, 10) == Approx(30.0 * double(i + 2) / 255.0).margin(0.03));
}

TEST_CASE("frames: bad input is a clear InputError", "[frames]") {
  test::ScratchDir dir("frames");
  SECTION("empty folder") { CHECK_THROWS_WITH(FrameSource(dir.path()), Catch::Contains("no images")); }
  SECTION("missing path") { CHECK_THROWS_WITH(FrameSource(dir / "nope"), Catch::Contains("nope")); }
  SECTION("unsupported file") {
    test::write_text(dir / "frames.txt", "hello");
    CHECK_THROWS_WITH(FrameSource(dir / "frames.txt"), Catch::Contains("unsupported"));
  }
  SECTION("frames of different sizes name the frame") {
    write_image(Image(20, 10, 0.5f), dir / "a1.png", 8);
    write_image(Image(20, 10, 0.5f), dir / "a2.png", 8);
    write_image(Image(21, 10, 0.5f), dir / "a3.png", 8);
    FrameSource src(dir.path());
    Frame f;
    CHECK(src.next(f));
    CHECK(src.next(f));
    CHECK_THROWS_WITH(src.next(f), Catch::Contains("a3.png") && Catch::Contains("same size"));
  }
  SECTION("a truncated frame names the file") {
    write_image(test::pattern_image(60, 40, 0.2f), dir / "b1.png", 8);
    write_image(test::pattern_image(60, 40, 0.2f), dir / "b2.png", 8);
    std::filesystem::resize_file(dir / "b2.png", std::filesystem::file_size(dir / "b2.png") / 2);
    FrameSource src(dir.path());
    Frame f;
    CHECK(src.next(f));
    CHECK_THROWS_WITH(src.next(f), Catch::Contains("b2.png"));
  }
}

TEST_CASE("frames: streaming a long sequence keeps memory bounded", "[frames]") {
  // 400 frames of 1000×1000 px: 1.6 GB as float if they were kept; the source must hold at most one.
  test::ScratchDir dir("frames-long");
  write_image(test::pattern_image(1000, 1000, 0.1f), dir / "base.png", 8);
  for (int i = 0; i < 400; ++i)
    std::filesystem::create_symlink(dir / "base.png", dir / ("frame" + std::to_string(i) + ".png"));
  FrameSource src(dir.path());
  REQUIRE(src.size() == 401);
  Frame f;
  std::size_t n = 0, max_held = 0;
  long long rss0 = 0, rss_max = 0;
  while (src.next(f)) {
    max_held = std::max(max_held, src.frames_held());
    if (n == 2) rss0 = test::current_rss_bytes();
    rss_max = std::max(rss_max, test::current_rss_bytes());
    ++n;
  }
  CHECK(n == 401);
  CHECK(max_held == 0);  // after `next`, the decoded frame lives only in the caller's Frame
  INFO("RSS growth after the first frames: " << (rss_max - rss0) / 1e6 << " MB");
  CHECK(rss_max - rss0 < 40'000'000);
}
