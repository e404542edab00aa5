// SPDX-License-Identifier: MIT
// Inputs as labs have them (issue 11, point 6): a long multi-page TIFF read in one pass, in about the time of
// the same frames as a folder; hidden and system files in a folder skipped with a note.
#include <algorithm>
#include <chrono>
#include <random>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../support/cli_run.hpp"
#include "grainflow/tracking/frames.hpp"
#include "grainflow/tracking/track.hpp"
#include "test_track_support.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {
double seconds_to_read_all(const std::filesystem::path& p, std::size_t& n, double& checksum) {
  const auto t0 = std::chrono::steady_clock::now();
  FrameSource src(p);
  Frame f;
  n = 0;
  checksum = 0;
  while (src.next(f)) {
    ++n;
    checksum += f.image.at(7, 5);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

TEST_CASE("inputs: a 1,500-page TIFF reads within 1.5x the time of the same frames as a folder", "[tracking][inputs]") {
  test::ScratchDir dir("pages");
  const std::filesystem::path folder = dir / "folder";
  std::filesystem::create_directories(folder);
  const int n_pages = 1500;
  std::vector<cv::Mat> pages;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> u(0, 255);
  for (int i = 0; i < n_pages; ++i) {
    cv::Mat m(96, 128, CV_8UC1);
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) m.at<std::uint8_t>(y, x) = std::uint8_t((x + y + i) % 200 + u(rng) % 50);
    char name[32];
    std::snprintf(name, sizeof name, "f%05d.tif", i);
    REQUIRE(cv::imwrite((folder / name).string(), m));
    pages.push_back(m);
  }
  REQUIRE(cv::imwritemulti((dir / "stack.tif").string(), pages));
  // Same pixels either way; the better of two runs of each, so that a busy neighbour does not decide it.
  std::size_t n_tiff = 0, n_folder = 0;
  double sum_tiff = 0, sum_folder = 0;
  double t_tiff = 1e9, t_folder = 1e9;
  for (int run = 0; run < 2; ++run) {
    t_folder = std::min(t_folder, seconds_to_read_all(folder, n_folder, sum_folder));
    t_tiff = std::min(t_tiff, seconds_to_read_all(dir / "stack.tif", n_tiff, sum_tiff));
  }
  INFO("1500 pages: TIFF " << t_tiff << " s, folder " << t_folder << " s, ratio " << t_tiff / t_folder);
  CHECK(n_tiff == std::size_t(n_pages));
  CHECK(n_folder == std::size_t(n_pages));
  CHECK(sum_tiff == sum_folder);
  CHECK(t_tiff <= 1.5 * t_folder);
  // Pages out of order still work (step and a later first page walk forwards; a restart walks from page 0).
  FrameSourceOptions o;
  o.first = 1200;
  o.step = 100;
  FrameSource src(dir / "stack.tif", o);
  Frame f;
  REQUIRE(src.next(f));
  CHECK(f.index == 1200);
  CHECK(f.image.at(7, 5) == Approx(double(pages[1200].at<std::uint8_t>(5, 7)) / 255.0));
  REQUIRE(src.next(f));
  CHECK(f.image.at(7, 5) == Approx(double(pages[1300].at<std::uint8_t>(5, 7)) / 255.0));
}

TEST_CASE("inputs: colour and 16-bit pages through the one-pass reader", "[tracking][inputs]") {
  test::ScratchDir dir("pages16");
  std::vector<cv::Mat> grey16, colour;
  for (int i = 0; i < 3; ++i) {
    grey16.emplace_back(20, 30, CV_16UC1, cv::Scalar(20000 + 1000 * i));
    colour.emplace_back(20, 30, CV_8UC3, cv::Scalar(10 * i, 100, 200));  // B, G, R
  }
  REQUIRE(cv::imwritemulti((dir / "g16.tif").string(), grey16));
  REQUIRE(cv::imwritemulti((dir / "rgb.tif").string(), colour));
  FrameSource g(dir / "g16.tif");
  Frame f;
  for (int i = 0; i < 3; ++i) {
    REQUIRE(g.next(f));
    CHECK(f.image.at(3, 3) == Approx((20000.0 + 1000 * i) / 65535.0).margin(1e-6));
  }
  FrameSource c(dir / "rgb.tif");
  REQUIRE(c.next(f));
  // OpenCV's luma weights on B = 0, G = 100, R = 200.
  CHECK(f.image.at(3, 3) == Approx((0.114 * 0 + 0.587 * 100 + 0.299 * 200) / 255.0).margin(2.0 / 255.0));
}

TEST_CASE("inputs: hidden and system files in a folder are skipped with a note", "[tracking][inputs]") {
  test::ScratchDir dir("hidden");
  tracking::FlowField flow;
  flow.u_px = 1.0;
  test::write_ball_frames(dir.path(), 3, 160, 120, 15.0, flow, 4);
  test::write_text(dir / "._frame000.png", "\x00\x05\x16\x07 AppleDouble resource fork, not a PNG");
  test::write_text(dir / ".DS_Store", "Bud1");
  test::write_text(dir / "Thumbs.db", "thumbs");
  FrameSource src(dir.path());
  CHECK(src.size() == 3);
  REQUIRE(src.skipped_files().size() == 3);
  CHECK(src.skipped_files() == std::vector<std::string>{".DS_Store", "._frame000.png", "Thumbs.db"});
  TrackSummary s;
  (void)track_frames(dir.path(),
                     read_track_config(ConfigDocument::from_string(
                         "tracking: {diameter_px: 15}\nvelocity: {frame_span: 2}\n", "h.yaml")),
                     RunOptions{true, 1}, &s);
  REQUIRE(s.notes.size() == 1);
  CHECK(s.notes[0].find("skipped 3 hidden or system file(s)") != std::string::npos);
  CHECK(s.notes[0].find("._frame000.png") != std::string::npos);
  test::ScratchDir out("hidden-out");
  test::write_text(out / "c.yaml", "tracking: {diameter_px: 15}\nvelocity: {frame_span: 2}\n");
  const auto r = test::run_cli("track '" + dir.path().string() + "' -c '" + (out / "c.yaml").string() + "' -o '" +
                               (out / "t.h5").string() + "' --quiet");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("note: skipped 3 hidden or system file(s)") != std::string::npos);
}
