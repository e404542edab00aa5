// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/image_io.hpp"
#include "test_track_support.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {
double max_abs_diff(const Image& a, const Image& b) {
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  double m = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) m = std::max(m, double(std::abs(a.pixels[i] - b.pixels[i])));
  return m;
}
}  // namespace

TEST_CASE("image_io: 8- and 16-bit PNG and TIFF round trips", "[image_io]") {
  test::ScratchDir dir("image-io");
  const Image img = test::pattern_image(37, 23, 0.05f);  // non-square, odd sizes
  for (const char* name : {"a.png", "a.tif"}) {
    write_image(img, dir / name, 8);
    CHECK(max_abs_diff(read_image(dir / name), img) <= 0.5 / 255.0 + 1e-6);
    write_image(img, dir / name, 16);
    CHECK(max_abs_diff(read_image(dir / name), img) <= 0.5 / 65535.0 + 1e-6);
    const cv::Mat raw = cv::imread((dir / name).string(), cv::IMREAD_UNCHANGED);
    CHECK(raw.depth() == CV_16U);
    CHECK(raw.channels() == 1);
  }
  // Out-of-range values are clamped, not wrapped.
  Image hot(4, 3, 1.7f);
  hot.at(0, 0) = -0.5f;
  write_image(hot, dir / "hot.png", 8);
  const Image back = read_image(dir / "hot.png");
  CHECK(back.at(0, 0) == 0.0f);
  CHECK(back.at(3, 2) == 1.0f);
  // No temporary left behind.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  CHECK(files == 3);
}

TEST_CASE("image_io: colour and RGBA images are read as grey in [0, 1]", "[image_io]") {
  test::ScratchDir dir("image-io");
  cv::Mat bgra(5, 6, CV_8UC4, cv::Scalar(200, 100, 50, 128));
  cv::imwrite((dir / "rgba.png").string(), bgra);
  const Image g = read_image(dir / "rgba.png");
  REQUIRE(g.width == 6);
  REQUIRE(g.height == 5);
  // OpenCV's luma weights on (R, G, B) = (50, 100, 200): 0.299·50 + 0.587·100 + 0.114·200 = 96.4
  CHECK(g.at(2, 2) == Approx(96.4 / 255.0).margin(1.0 / 255.0));
  cv::Mat bgr16(4, 4, CV_16UC3, cv::Scalar(65535, 65535, 65535));
  cv::imwrite((dir / "white16.png").string(), bgr16);
  CHECK(read_image(dir / "white16.png").at(1, 1) == Approx(1.0).margin(1e-4));
}

TEST_CASE("image_io: bad files are InputErrors that name the file", "[image_io]") {
  test::ScratchDir dir("image-io");
  write_image(test::pattern_image(64, 48, 0.1f), dir / "good.png", 8);
  // Truncate a valid PNG to half its length.
  const auto size = std::filesystem::file_size(dir / "good.png");
  std::filesystem::copy_file(dir / "good.png", dir / "cut.png");
  std::filesystem::resize_file(dir / "cut.png", size / 2);
  CHECK_THROWS_WITH(read_image(dir / "cut.png"), Catch::Contains("cut.png"));
  test::write_text(dir / "text.png", "not an image");
  CHECK_THROWS_AS(read_image(dir / "text.png"), InputError);
  CHECK_THROWS_WITH(read_image(dir / "missing.png"), Catch::Contains("missing.png"));
  CHECK_THROWS_WITH(write_image(Image(3, 3), dir / "x.gif", 8), Catch::Contains("extension"));
  CHECK_THROWS_WITH(write_image(Image(3, 3), dir / "x.jpg", 16), Catch::Contains("16-bit"));
  CHECK_THROWS_AS(write_image(Image(3, 3), dir / "no_such_dir" / "x.png", 8), InputError);
}
