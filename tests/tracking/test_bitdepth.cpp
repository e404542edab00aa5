// SPDX-License-Identifier: MIT
// Masses in units that survive the camera (issue 11, point 4): a 12-bit camera's frames in 16-bit TIFFs give the
// intensities, masses and features of 8-bit frames of the same scene with the same config; a run without any
// feature exits 2 naming the keys; a minmass that drops most features warns.
#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../support/cli_run.hpp"
#include "grainflow/tracking/frames.hpp"
#include "grainflow/tracking/track.hpp"
#include "test_track_support.hpp"

using namespace grainflow;
using namespace grainflow::tracking;

namespace {
std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// Write `img` (intensities in [0, 1]) as a 16-bit TIFF holding `bits`-bit values (0 … 2^bits − 1).
void write_sixteen(const Image& img, const std::filesystem::path& path, int bits) {
  cv::Mat m(img.height, img.width, CV_16UC1);
  const double full = double((1 << bits) - 1);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      m.at<std::uint16_t>(y, x) = std::uint16_t(std::lround(std::clamp(double(img.at(x, y)), 0.0, 1.0) * full));
  REQUIRE(cv::imwrite(path.string(), m));
}

struct Recording {
  test::ScratchDir png{"bits8"}, tif12{"bits12"}, tif16{"bits16"};
};

// The same 3 frames of touching 15 px balls as 8-bit PNGs, 12-bit values in 16-bit TIFFs and full 16-bit TIFFs.
// Noise-free before quantisation so that the three differ by quantisation only.
Recording& recording() {
  static Recording r;
  static bool written = false;
  if (!written) {
    Packing2DParams pp;
    pp.width_px = 320;
    pp.height_px = 240;
    pp.diameter_px = 15.0;
    pp.seed = 3;
    auto discs = dense_packing(pp);
    FlowField flow;
    flow.u_px = 1.0;
    SensorParams sensor;
    sensor.bit_depth = 0;
    for (int f = 0; f < 3; ++f) {
      const Image img = render_balls(discs, pp.width_px, pp.height_px, BallLook{}, sensor, 10 + std::uint64_t(f));
      const std::string name = "frame" + std::to_string(f);
      write_image(img, r.png / (name + ".png"), 8);
      write_sixteen(img, r.tif12 / (name + ".tif"), 12);
      write_sixteen(img, r.tif16 / (name + ".tif"), 16);
      discs = advect(discs, flow, 1.0);
    }
    written = true;
  }
  return r;
}

TrackTable track(const std::filesystem::path& dir, const std::string& yaml, TrackSummary* summary = nullptr) {
  return track_frames(dir, read_track_config(ConfigDocument::from_string(yaml, "bits.yaml")), RunOptions{true, 1},
                      summary);
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

TEST_CASE("bit depth: 12-bit values in 16-bit TIFFs give the 8-bit masses with one config", "[tracking][bitdepth]") {
  Recording& r = recording();
  {
    FrameSource s12(r.tif12.path()), s16(r.tif16.path()), s8(r.png.path());
    CHECK(s12.bit_depth() == 12);
    CHECK(s12.file_bit_depth() == 16);
    CHECK(s16.bit_depth() == 16);
    CHECK(s8.bit_depth() == 8);
  }
  // minmass 1 on 15 px balls (mass ≈ 12): the case that found nothing before.
  const std::string yaml = "tracking: {diameter_px: 15, minmass: 1}\nvelocity: {frame_span: 2}\n";
  TrackSummary s12;
  const TrackTable t8 = track(r.png.path(), yaml), t12 = track(r.tif12.path(), yaml, &s12),
                   t16 = track(r.tif16.path(), yaml);
  REQUIRE(t8.rows() > 600);
  CHECK(t12.rows() == t8.rows());
  CHECK(t16.rows() == t8.rows());
  const double m8 = median(t8.mass), m12 = median(t12.mass), m16 = median(t16.mass);
  INFO("median mass 8-bit " << m8 << ", 12-bit in 16 " << m12 << ", 16-bit " << m16);
  CHECK(m8 > 5.0);
  CHECK(std::abs(m12 / m8 - 1.0) < 0.01);
  CHECK(std::abs(m16 / m8 - 1.0) < 0.01);
  CHECK(std::abs(median(t12.raw_mass) / median(t8.raw_mass) - 1.0) < 0.01);
  CHECK(std::abs(median(t12.signal) / median(t8.signal) - 1.0) < 0.01);
  REQUIRE(!s12.notes.empty());
  CHECK(s12.notes.front().find("12-bit") != std::string::npos);
  SECTION("read as 16-bit on purpose, the masses are 16x smaller and minmass 1 drops every feature") {
    CHECK_THROWS_WITH(track(r.tif12.path(), yaml + "input: {bit_depth: 16}\n"),
                      Catch::Contains("no feature found") && Catch::Contains("tracking.minmass") &&
                          Catch::Contains("tracking.diameter_px") && Catch::Contains("tracking.invert"));
    const TrackTable raw = track(r.tif12.path(),
                                 "tracking: {diameter_px: 15}\nvelocity: {frame_span: 2}\n"
                                 "input: {bit_depth: 16}\n");
    CHECK(std::abs(median(raw.mass) / m12 - 4095.0 / 65535.0) < 0.001);
  }
}

TEST_CASE("bit depth: auto keeps the depth of the first frame, later brighter frames warn", "[tracking][bitdepth]") {
  test::ScratchDir dir("bits-sat");
  Image dim(64, 48, 1000.0f / 4095.0f), bright(64, 48, 1.0f);
  write_sixteen(dim, dir / "a.tif", 12);     // max 1000: read as 12-bit
  write_sixteen(bright, dir / "b.tif", 14);  // 16383 > 4095: saturates
  FrameSource src(dir.path());
  CHECK(src.bit_depth() == 12);
  Frame f;
  REQUIRE(src.next(f));
  CHECK(f.image.at(5, 5) == Approx(1000.0 / 4095.0).margin(1e-6));
  REQUIRE(src.next(f));
  CHECK(f.image.at(5, 5) == 1.0f);
  CHECK(src.saturated_frames() == 1);
  CHECK(src.first_saturated_frame().find("b.tif") != std::string::npos);
  FrameSourceOptions o;
  o.bit_depth = 16;
  FrameSource fixed(dir.path(), o);
  REQUIRE(fixed.next(f));
  CHECK(f.image.at(5, 5) == Approx(1000.0 / 65535.0).margin(1e-6));
  o.bit_depth = 11;
  CHECK_THROWS_WITH(FrameSource(dir.path(), o), Catch::Contains("bit_depth"));
  CHECK_THROWS_WITH(read_track_config(ConfigDocument::from_string("input: {bit_depth: 11}\n", "b.yaml")),
                    Catch::Contains("bit_depth"));
}

TEST_CASE("bit depth: a minmass that drops most features warns", "[tracking][bitdepth]") {
  Recording& r = recording();
  TrackSummary s;
  // Balls have mass ≈ 12: minmass 12 drops about half of them or more in every frame.
  const TrackTable t = track(r.png.path(), "tracking: {diameter_px: 15, minmass: 13}\nvelocity: {frame_span: 2}\n", &s);
  INFO(t.rows());
  REQUIRE(s.warnings.size() == 1);
  CHECK(s.warnings.front().find("tracking.minmass") != std::string::npos);
  TrackSummary ok;
  (void)track(r.png.path(), "tracking: {diameter_px: 15, minmass: 1}\nvelocity: {frame_span: 2}\n", &ok);
  CHECK(ok.warnings.empty());
}

TEST_CASE("cli track: no feature in any frame exits 2 naming the keys; warnings on stderr", "[cli][bitdepth]") {
  test::ScratchDir frames("blank"), out("blank-out");
  for (int f = 0; f < 3; ++f) write_image(Image(80, 60, 0.3f), frames / ("f" + std::to_string(f) + ".png"), 8);
  test::write_text(out / "cfg.yaml", "tracking: {diameter_px: 11}\n");
  auto res =
      test::run_cli("track " + q(frames.path()) + " -c " + q(out / "cfg.yaml") + " -o " + q(out / "t.h5") + " --quiet");
  INFO(res.output);
  CHECK(res.exit_code == 2);
  CHECK(res.output.find("no feature found in any of the 3 frames") != std::string::npos);
  CHECK(res.output.find("tracking.diameter_px (11") != std::string::npos);
  CHECK(res.output.find("tracking.min_snr") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out / "t.h5"));
  test::write_text(out / "cfg.yaml", "tracking: {diameter_px: 15, minmass: 13}\nvelocity: {frame_span: 2}\n");
  res = test::run_cli("track " + q(recording().png.path()) + " -c " + q(out / "cfg.yaml") + " -o " + q(out / "t.h5") +
                      " --quiet");
  INFO(res.output);
  CHECK(res.exit_code == 0);
  CHECK(res.output.find("warning: tracking.minmass = 13") != std::string::npos);
}
