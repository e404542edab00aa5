// SPDX-License-Identifier: MIT
// `grainflow track --annotate DIR` (issue 11, point 5): overlays with a circle at every feature in its track's
// colour and a mass histogram with the threshold marked; the test opens the PNGs and checks what they show.
#include <cmath>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../support/cli_run.hpp"
#include "grainflow/core/tracks.hpp"
#include "test_track_support.hpp"

using namespace grainflow;

namespace {
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

bool coloured(const cv::Vec3b& c) {
  return std::abs(int(c[0]) - int(c[1])) > 30 || std::abs(int(c[1]) - int(c[2])) > 30;
}

// The colour drawn on the circle of radius r about (x, y): the first clearly coloured pixel on the ring.
cv::Vec3b ring_colour(const cv::Mat& img, double x, double y, double r) {
  for (int a = 0; a < 64; ++a) {
    const double t = 2 * M_PI * a / 64;
    const int px = int(std::lround(x + r * std::cos(t))), py = int(std::lround(y + r * std::sin(t)));
    if (px < 0 || py < 0 || px >= img.cols || py >= img.rows) continue;
    const cv::Vec3b c = img.at<cv::Vec3b>(py, px);
    if (coloured(c)) return c;
  }
  return {0, 0, 0};
}
}  // namespace

TEST_CASE("cli track --annotate: overlays in track colours and a mass histogram", "[cli][annotate]") {
  test::ScratchDir frames("annot-frames"), out("annot-out");
  tracking::FlowField flow;
  flow.u_px = 1.0;
  test::write_ball_frames(frames.path(), 4, 200, 150, 15.0, flow, 6);
  test::write_text(out / "c.yaml", "tracking: {diameter_px: 15}\nvelocity: {frame_span: 2}\n");
  const auto r = test::run_cli("track " + q(frames.path()) + " -c " + q(out / "c.yaml") + " -o " + q(out / "t.h5") +
                               " --quiet --annotate " + q(out / "annot") + " --annotate-frames 3");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const TrackTable t = read_tracks_h5(out / "t.h5");
  REQUIRE(t.rows() > 300);
  // Three overlays (--annotate-frames 3), the size of the frames, colour.
  for (int f = 0; f < 4; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", f);
    CHECK(std::filesystem::exists(out / "annot" / name) == (f < 3));
  }
  const cv::Mat f0 = cv::imread((out / "annot" / "frame_000000.png").string(), cv::IMREAD_COLOR);
  const cv::Mat f1 = cv::imread((out / "annot" / "frame_000001.png").string(), cv::IMREAD_COLOR);
  REQUIRE(f0.cols == 200);
  REQUIRE(f0.rows == 150);
  REQUIRE(f1.cols == 200);
  // Every feature of frame 0 has a coloured circle of radius diameter_px / 2; a linked particle has the same
  // colour in frames 0 and 1; different tracks mostly differ.
  std::size_t circles = 0, same = 0, linked = 0;
  std::vector<cv::Vec3b> colours;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.frame[i] != 0) continue;
    const cv::Vec3b c0 = ring_colour(f0, t.x[i], t.y[i], 7.5);
    circles += coloured(c0);
    colours.push_back(c0);
    for (std::size_t j = 0; j < t.rows(); ++j)
      if (t.frame[j] == 1 && t.particle[j] == t.particle[i] && t.particle[i] >= 0) {
        ++linked;
        const cv::Vec3b c1 = ring_colour(f1, t.x[j], t.y[j], 7.5);
        same += cv::norm(cv::Vec3i(c0) - cv::Vec3i(c1)) < 60;
      }
  }
  const std::size_t n0 = colours.size();
  INFO("frame 0: " << n0 << " features, " << circles << " circles, " << linked << " linked, " << same
                   << " same colour");
  CHECK(circles >= n0 * 95 / 100);
  REQUIRE(linked > n0 / 2);
  CHECK(same >= linked * 9 / 10);
  // The histogram: a red threshold line, blue bars of the features, grey bars of the dropped maxima.
  const cv::Mat h = cv::imread((out / "annot" / "mass_histogram.png").string(), cv::IMREAD_COLOR);
  REQUIRE(h.cols == 640);
  REQUIRE(h.rows == 400);
  int red_columns = 0, blue = 0, grey = 0;
  for (int x = 0; x < h.cols; ++x) {
    int red_in_column = 0;
    for (int y = 0; y < h.rows; ++y) {
      const cv::Vec3b c = h.at<cv::Vec3b>(y, x);
      red_in_column += c[2] > 200 && c[1] < 60 && c[0] < 60;
      blue += c == cv::Vec3b(200, 90, 30);
      grey += c == cv::Vec3b(170, 170, 170);
    }
    red_columns += red_in_column > 200;
  }
  CHECK(red_columns >= 1);
  CHECK(blue > 500);
  CHECK(grey > 100);
}

TEST_CASE("cli track --annotate: an unwritable folder exits 2 naming it", "[cli][annotate]") {
  test::ScratchDir frames("annot-frames2"), out("annot-out2");
  tracking::FlowField flow;
  test::write_ball_frames(frames.path(), 2, 120, 100, 15.0, flow, 7);
  test::write_text(out / "c.yaml", "tracking: {diameter_px: 15}\nvelocity: {frame_span: 1}\n");
  test::write_text(out / "file", "not a folder");
  const auto r = test::run_cli("track " + q(frames.path()) + " -c " + q(out / "c.yaml") + " -o " + q(out / "t.h5") +
                               " --quiet --annotate " + q(out / "file" / "sub"));
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--annotate") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out / "t.h5"));
}
