// SPDX-License-Identifier: MIT
// `grainflow track` through the real binary: a good run, and every kind of bad input exits 2 with a clear message
// and leaves no output file.
#include <catch2/catch.hpp>

#include <opencv2/videoio.hpp>

#include "../support/cli_run.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/tracking/frames.hpp"
#include "test_track_support.hpp"

using namespace grainflow;

namespace {
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// A small folder of rendered frames, written once for the whole file.
const std::filesystem::path& good_frames() {
  static test::ScratchDir dir("cli-frames");
  static bool written = false;
  if (!written) {
    tracking::FlowField flow;
    flow.u_px = 1.5;
    test::write_ball_frames(dir.path(), 5, 160, 120, 15.0, flow, 5);
    written = true;
  }
  return dir.path();
}

const char* kGoodConfig =
    "tracking: {diameter_px: 17, separation_px: 11}\nlinking: {search_range_px: 6}\nvelocity: {frame_span: 2}\n";

// Run `grainflow track` on `frames` with config text `yaml`; expect exit 2, a message containing every one of
// `needles`, and no output file.
void expect_bad(const std::filesystem::path& frames, const std::string& yaml, const std::vector<std::string>& needles,
                const std::string& extra = "") {
  test::ScratchDir out("cli-out");
  test::write_text(out / "cfg.yaml", yaml);
  const auto result = test::run_cli("track " + q(frames) + " -c " + q(out / "cfg.yaml") + " -o " +
                                    q(out / "tracks.h5") + " --csv " + q(out / "tracks.csv") + " --quiet " + extra);
  INFO(result.output);
  CHECK(result.exit_code == 2);
  for (const auto& n : needles) CHECK(result.output.find(n) != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out / "tracks.h5"));
  CHECK_FALSE(std::filesystem::exists(out / "tracks.csv"));
  std::size_t leftovers = 0;
  for (const auto& e : std::filesystem::directory_iterator(out.path())) leftovers += e.path().filename() != "cfg.yaml";
  CHECK(leftovers == 0);
}
}  // namespace

TEST_CASE("cli track: a good run writes tracks.h5 and the CSV and prints a summary", "[cli]") {
  test::ScratchDir out("cli-out");
  test::write_text(out / "cfg.yaml", kGoodConfig);
  const auto r = test::run_cli("track " + q(good_frames()) + " -c " + q(out / "cfg.yaml") + " -o " +
                               q(out / "tracks.h5") + " --csv " + q(out / "tracks.csv") + " --quiet --first 1");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("4 frames") != std::string::npos);
  CHECK(r.output.find("features/frame") != std::string::npos);
  CHECK(r.output.find("mean length") != std::string::npos);
  const TrackTable t = read_tracks_h5(out / "tracks.h5");
  CHECK(t.rows() > 200);
  CHECK(t.frame.front() == 1);
  CHECK(t.config.find("diameter_px: 17") != std::string::npos);
  CHECK(t.config.find("input.first=1") != std::string::npos);
  const TrackTable c = read_tracks_csv(out / "tracks.csv");
  CHECK(c.rows() == t.rows());
}

TEST_CASE("cli track: bad input exits 2 with a clear message and no output", "[cli]") {
  test::ScratchDir frames("cli-bad");
  SECTION("truncated image names the file") {
    for (const auto& e : std::filesystem::directory_iterator(good_frames()))
      std::filesystem::copy_file(e.path(), frames / e.path().filename().string());
    std::filesystem::resize_file(frames / "frame003.png", 300);
    expect_bad(frames.path(), kGoodConfig, {"frame003.png"});
  }
  SECTION("frames of different sizes name the frame") {
    for (const auto& e : std::filesystem::directory_iterator(good_frames()))
      std::filesystem::copy_file(e.path(), frames / e.path().filename().string());
    tracking::write_image(tracking::Image(100, 80, 0.3f), frames / "frame002.png", 8);
    expect_bad(frames.path(), kGoodConfig, {"frame002.png", "same size"});
  }
  SECTION("empty folder") { expect_bad(frames.path(), kGoodConfig, {"no images"}); }
  SECTION("unknown config key") {
    expect_bad(good_frames(), "linking: {search_range_px: 6, serch: 3}\n", {"serch", "search_range_px"});
  }
  SECTION("unknown config block") { expect_bad(good_frames(), "trackin: {diameter_px: 15}\n", {"trackin"}); }
  SECTION("wrong type") { expect_bad(good_frames(), "linking: {memory: lots}\n", {"memory"}); }
  SECTION("even diameter") { expect_bad(good_frames(), "tracking: {diameter_px: 16}\n", {"diameter_px", "even"}); }
  SECTION("too small diameter") { expect_bad(good_frames(), "tracking: {diameter_px: 1}\n", {"diameter_px", "small"}); }
  SECTION("unwritable output path") {
    test::ScratchDir out("cli-out");
    test::write_text(out / "cfg.yaml", kGoodConfig);
    const auto r = test::run_cli("track " + q(good_frames()) + " -c " + q(out / "cfg.yaml") + " -o " +
                                 q(out / "no_such_dir" / "tracks.h5") + " --quiet");
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("no_such_dir") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out / "no_such_dir"));
  }
  SECTION("missing frames path") { expect_bad(frames / "nothing_here", kGoodConfig, {"nothing_here"}); }
  SECTION("bad --roi") { expect_bad(good_frames(), kGoodConfig, {"roi"}, "--roi 100,100,200,200"); }
}

TEST_CASE("cli track: OpenCV's codecs and video back-ends are loaded for video input only", "[cli][decode]") {
  // LD_DEBUG=files makes the dynamic loader list every library it loads, at start-up and by dlopen.
  auto loaded = [](const std::string& args) { return test::run_cli(args, "LD_DEBUG=files"); };
  test::ScratchDir out("cli-out");
  test::write_text(out / "cfg.yaml", kGoodConfig);
  const auto png =
      loaded("track " + q(good_frames()) + " -c " + q(out / "cfg.yaml") + " -o " + q(out / "a.h5") + " --quiet");
  REQUIRE(png.exit_code == 0);
  CHECK(png.output.find("libspng") != std::string::npos);  // the listing works
  CHECK(png.output.find("libopencv_imgcodecs") == std::string::npos);
  CHECK(png.output.find("libopencv_videoio") == std::string::npos);
  {
    cv::VideoWriter video((out / "clip.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                          cv::Size(160, 120), false);
    REQUIRE(video.isOpened());
    tracking::FrameSource src(good_frames());
    tracking::Frame f;
    while (src.next(f)) {
      cv::Mat m8;
      cv::Mat(f.image.height, f.image.width, CV_32F, f.image.pixels.data()).convertTo(m8, CV_8U, 255.0);
      video.write(m8);
    }
  }
  const auto avi =
      loaded("track " + q(out / "clip.avi") + " -c " + q(out / "cfg.yaml") + " -o " + q(out / "b.h5") + " --quiet");
  INFO(avi.output.substr(avi.output.size() > 2000 ? avi.output.size() - 2000 : 0));
  CHECK(avi.exit_code == 0);
  CHECK(avi.output.find("libgrainflow_opencv_io.so") != std::string::npos);
  CHECK(avi.output.find("libopencv_videoio") != std::string::npos);
  CHECK(read_tracks_h5(out / "b.h5").rows() > 100);
}
