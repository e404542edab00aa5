// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include "grainflow/core/config.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/params.hpp"

using namespace grainflow;
using Catch::Matchers::Contains;

TEST_CASE("absent blocks and keys take the struct defaults", "[config]") {
  auto doc = ConfigDocument::from_string("camera: { fps: 25 }\n", "cfg.yaml");
  auto cam = read_camera(doc);
  CHECK(cam.fps == 25.0);
  CHECK(cam.pixel_size_mm == 0.06);
  auto punch = read_punch(doc);
  CHECK(punch.align == PunchAlign::none);
  // The effective YAML records every key actually used, defaults included.
  const auto eff = doc.effective_yaml();
  CHECK_THAT(eff, Contains("pixel_size_mm: 0.06"));
  CHECK_THAT(eff, Contains("fps: 25"));
  CHECK_THAT(eff, Contains("align: none"));
}

TEST_CASE("an unknown key names file, line and the valid keys", "[config]") {
  auto doc = ConfigDocument::from_string("camera:\n  fps: 25\n  pixelsize: 3\n", "cfg.yaml");
  REQUIRE_THROWS_WITH(read_camera(doc),
                      "cfg.yaml:3: unknown key 'camera.pixelsize'; valid keys in 'camera': fps, pixel_size_mm");
}

TEST_CASE("a wrong type names file, line and the expected type", "[config]") {
  auto doc = ConfigDocument::from_string("camera:\n  fps: fast\n", "cfg.yaml");
  REQUIRE_THROWS_WITH(read_camera(doc), "cfg.yaml:2: camera.fps: expected a number, got 'fast'");
  auto doc2 = ConfigDocument::from_string("punch:\n  align: rotate\n", "p.yaml");
  REQUIRE_THROWS_WITH(read_punch(doc2), "p.yaml:2: punch.align: 'rotate' is not one of: none, shift, template");
}

TEST_CASE("out-of-range values are rejected with advice", "[config]") {
  auto doc = ConfigDocument::from_string("camera: {pixel_size_mm: -1}\n", "c.yaml");
  REQUIRE_THROWS_AS(read_camera(doc), ConfigError);
  REQUIRE_THROWS_WITH(read_camera(doc), Contains("must be > 0"));
}

TEST_CASE("unknown blocks and syntax errors are reported", "[config]") {
  auto doc = ConfigDocument::from_string("camera: {}\ntraking: {}\n", "c.yaml");
  REQUIRE_THROWS_WITH(doc.allow_blocks({"camera", "tracking"}),
                      "c.yaml:2: unknown block 'traking'; valid blocks: camera, tracking");
  REQUIRE_THROWS_WITH(ConfigDocument::from_string("camera: [1, 2\n", "bad.yaml"), Contains("bad.yaml:"));
  REQUIRE_THROWS_WITH(ConfigDocument::load_file("/nonexistent/x.yaml"), Contains("/nonexistent/x.yaml"));
}

TEST_CASE("nested blocks and lists", "[config]") {
  auto doc = ConfigDocument::from_string("box:\n  size_mm: [140, 65, 25]\n  wall: {mu: 0.4}\n", "s.yaml");
  auto box = doc.block("box");
  std::vector<double> size;
  box.get("size_mm", size);
  REQUIRE(size == std::vector<double>{140, 65, 25});
  auto wall = box.sub("wall");
  double mu = 0;
  wall.get("mu", mu);
  wall.finish();
  box.finish();
  CHECK(mu == 0.4);
}
