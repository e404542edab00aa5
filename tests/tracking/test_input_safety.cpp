// SPDX-License-Identifier: MIT
// A truncated multi-page TIFF is an error (issue 12: it was tracked as 1 of 30 pages with exit 0).
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/frames.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "test_track_support.hpp"

using namespace grainflow;
using namespace grainflow::tracking;
namespace fs = std::filesystem;

TEST_CASE("frames: a truncated multi-page TIFF fails naming the complete pages, unless --last stays inside them",
          "[frames][safety]") {
  test::ScratchDir dir("frames_truncated");
  std::vector<cv::Mat> pages;
  for (int i = 0; i < 30; ++i) pages.emplace_back(40, 50, CV_16UC1, cv::Scalar(1000 * (i + 1)));
  const fs::path stack = dir / "stack.tif";
  REQUIRE(cv::imwritemulti(stack.string(), pages));
  {
    FrameSource whole(stack, FrameSourceOptions{});
    CHECK(whole.size() == 30);
  }
  fs::resize_file(stack, fs::file_size(stack) / 2);
  std::size_t complete = 0;
  try {
    FrameSource cut(stack, FrameSourceOptions{});
    FAIL("a truncated TIFF was accepted with " << cut.size() << " frames");
  } catch (const InputError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("truncated") != std::string::npos);
    const auto at = msg.find("only ");
    REQUIRE(at != std::string::npos);
    complete = std::stoul(msg.substr(at + 5));
  }
  REQUIRE(complete >= 1);
  REQUIRE(complete < 30);
  FrameSourceOptions o;
  o.last = long(complete) - 1;
  FrameSource inside(stack, o);
  CHECK(inside.size() == complete);
}

TEST_CASE("frames: a float TIFF outside [0, 1] is refused before it reaches the band-pass", "[frames][safety]") {
  test::ScratchDir dir("frames_float");
  cv::Mat huge(40, 50, CV_32FC1, cv::Scalar(0.5));
  huge.at<float>(7, 9) = 6e37f;
  REQUIRE(cv::imwrite((dir / "f0.tif").string(), huge));
  REQUIRE(cv::imwrite((dir / "f1.tif").string(), huge));
  CHECK_THROWS_WITH(read_image(dir / "f0.tif"), Catch::Contains("pixel (9, 7)") && Catch::Contains("[0, 1]"));
}
