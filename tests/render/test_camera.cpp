// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include "grainflow/core/errors.hpp"
#include "grainflow/render/camera.hpp"

using namespace grainflow;
using namespace grainflow::render;

namespace {
// A 10 × 5 mm field of view at 0.1 mm/px: 100 × 50 px, centred on (0, −2) mm.
CameraModel test_camera() {
  CameraSpec spec;
  spec.pixel_size_mm = 0.1;
  spec.field_of_view_mm = {10, 5};
  spec.center_mm = {0, -2};
  return camera_model(spec, 1.0);
}

// One sim.h5 frame: its step, y_p and centres.
struct TestFrame {
  long long step = 7;
  double punch_bottom_y_mm = -1.0;
  std::vector<double> position_mm;
};

TestFrame test_frame() {
  TestFrame f;
  f.position_mm = {1.0,  -1.0, 0.5,   // 0: visible, hand-computed below
                   0.0,  -2.0, 1.5,   // 1: second layer, hidden behind the first
                   -4.9, -4.4, 0.4,   // 2: near the lower-left corner
                   20.0, 0.0,  0.5,   // 3: far right of the image
                   5.2,  -2.0, 0.5};  // 4: centre beyond the right edge, disc still overlapping it
  return f;
}
const std::vector<double> kRadii(5, 0.5);

std::vector<VisibleSphere> project(const CameraModel& cam, const TestFrame& f, const std::vector<double>& radii) {
  return project_visible(cam, f.position_mm, f.punch_bottom_y_mm, radii, f.step);
}
}  // namespace

TEST_CASE("camera image size follows the field of view", "[camera]") {
  const CameraModel cam = test_camera();
  CHECK(cam.width_px == 100);
  CHECK(cam.height_px == 50);
  CHECK(cam.glass_depth_mm == 1.0);
  CameraSpec paper;  // defaults: 60 µm/px over 120 × 50 mm
  const CameraModel p = camera_model(paper, 1.0);
  CHECK(p.width_px == 2000);
  CHECK(p.height_px == 833);
}

TEST_CASE("spheres at the glass project to hand-computed pixels", "[camera]") {
  const auto seen = project(test_camera(), test_frame(), kRadii);
  REQUIRE(seen.size() == 3);
  // Farthest first; equal depths by id.
  CHECK(seen[0].id == 0);
  CHECK(seen[1].id == 4);
  CHECK(seen[2].id == 2);
  // Sphere 0: x_px = 49.5 + (1 − 0)/0.1 = 59.5, y_px = 24.5 − (−1 + 2)/0.1 = 14.5, r = 5 px.
  CHECK(seen[0].x_px == Approx(59.5));
  CHECK(seen[0].y_px == Approx(14.5));
  CHECK(seen[0].radius_px == Approx(5.0));
  CHECK(seen[0].depth_mm == 0.5);
  // Sphere 2: x_px = 49.5 − 49 = 0.5, y_px = 24.5 + 24 = 48.5.
  CHECK(seen[2].x_px == Approx(0.5));
  CHECK(seen[2].y_px == Approx(48.5));
  // Sphere 4: x_px = 49.5 + 52 = 101.5, its disc reaches column 96.5.
  CHECK(seen[1].x_px == Approx(101.5));
}

TEST_CASE("the punch frame moves the image with the punch", "[camera]") {
  CameraModel cam = test_camera();
  cam.punch_frame = true;
  const auto seen = project(cam, test_frame(), kRadii);
  // y' = y − y_p = −1 − (−1) = 0 → y_px = 24.5 − (0 + 2)/0.1 = 4.5; x unchanged.
  REQUIRE(!seen.empty());
  CHECK(seen[0].id == 0);
  CHECK(seen[0].x_px == Approx(59.5));
  CHECK(seen[0].y_px == Approx(4.5));
}

TEST_CASE("a slab view sees the layer at its depth only", "[camera]") {
  CameraModel cam = test_camera();
  cam.view = CameraView::slab;
  cam.slab_centre_mm = 1.5;
  cam.slab_thickness_mm = 1.0;
  const auto seen = project(cam, test_frame(), kRadii);
  REQUIRE(seen.size() == 1);
  CHECK(seen[0].id == 1);
  CHECK(seen[0].x_px == Approx(49.5));
  CHECK(seen[0].y_px == Approx(24.5));
  CHECK(seen[0].depth_mm == 1.5);
}

TEST_CASE("camera model rejects mismatched input", "[camera]") {
  REQUIRE_THROWS_AS(project(test_camera(), test_frame(), std::vector<double>(4, 0.5)), InputError);
}
