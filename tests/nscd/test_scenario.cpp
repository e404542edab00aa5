// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>

#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/scenario.hpp"

using namespace grainflow;
using namespace grainflow::nscd;
using Catch::Matchers::Contains;

namespace {
const std::string kSamples = std::string(GRAINFLOW_SOURCE_DIR) + "/data_samples/scenarios/";
}

TEST_CASE("the bundled paper scenario reads the paper's numbers", "[scenario]") {
  const Scenario s = load_scenario(kSamples + "paper_full.yaml");
  CHECK(s.sphere_count() == 233069);
  CHECK(s.box.length_mm == 140);
  CHECK(s.box.height_mm == 65);
  CHECK(s.box.thickness_mm == 25);
  CHECK(s.punch.width_mm == 35);
  CHECK(s.punch.height_mm == 53);
  CHECK(s.punch.thickness_mm == 25);
  CHECK(s.punch.speed_mm_s == 0.2);
  CHECK(s.punch.travel_mm == 15);
  CHECK(s.materials.ball_ball == 0.4);
  CHECK(s.materials.ball_punch == 0.4);
  CHECK(s.materials.ball_wall == 0.4);
  CHECK(s.materials.ball_glass < 0);     // = ball_wall
  CHECK(s.materials.rolling == 0);       // free rolling
  CHECK(s.materials.punch_rolling < 0);  // = rolling
  CHECK_FALSE(s.box.periodic_z);
  CHECK(s.camera.pixel_size_mm == 0.06);
  CHECK(s.camera.field_of_view_mm == std::vector<double>{120, 50});
  // The bed at 0.61 fits in the 65 mm box: 233069·π/6 / (0.61·140·25) = 57.2 mm.
  CHECK(s.bed_height_mm(0.61) == Approx(233069 * M_PI / 6 / (0.61 * 140 * 25)));
  CHECK(s.packing.target_fraction == 0.575);
  CHECK(s.bed_height_mm(0.61) < 65);
  CHECK_THAT(s.yaml, Contains("count: 233069"));
}

TEST_CASE("the small slice scenario is small", "[scenario]") {
  const Scenario s = load_scenario(kSamples + "small_slice.yaml");
  CHECK(s.sphere_count() < 6000);
  CHECK(s.box.thickness_mm <= 3);
}

TEST_CASE("the quick and standard scenarios hold the face: it neither slides nor rolls", "[scenario]") {
  const std::string name = GENERATE("quick.yaml", "standard.yaml");
  const Scenario s = load_scenario(kSamples + name);
  CHECK(s.sphere_count() <= 5200);
  CHECK(s.materials.ball_ball == 0.4);
  CHECK(s.materials.ball_punch >= 2.0);
  CHECK(s.materials.punch_rolling >= 1.0);
  CHECK(s.materials.rolling == 0);
}

TEST_CASE("the paper's rescaling maps physical numbers to g = 10 units", "[scenario]") {
  Scenario s = scenario_from_string("units: {rescale: paper}\nparticles: {count: 100}\n", "s.yaml");
  const UnitSystem u = s.unit_system();
  // Lengths ×10³ from metres: 1 mm = 1e-3 m → 1.
  CHECK(u.length(1.0) == Approx(1.0).epsilon(1e-15));
  // Time ×31.645: 1 s → 31.645.
  CHECK(u.time(1.0) == Approx(31.645).epsilon(1e-15));
  // Punch speed: 0.2 mm/s = 2e-4 m/s, ×31.62 (the paper's rounding of 10³/31.645 = 31.600) → 6.32e-3.
  CHECK(u.speed(0.2) == Approx(2e-4 * 31.62).epsilon(1e-3));
  CHECK(u.speed(0.2) == Approx(2e-4 * 1e3 / 31.645).epsilon(1e-14));
  CHECK(u.gravity == 10.0);
  // Froude similarity: 9.81 m/s² with these factors is 9.80 in rescaled units; the paper takes 10.
  CHECK(9.81 * 1e3 / (31.645 * 31.645) == Approx(10.0).epsilon(0.03));
  // Round trips back to physical units.
  CHECK(u.length_mm(u.length(12.5)) == Approx(12.5));
  CHECK(u.time_s(u.time(3.0)) == Approx(3.0));
  CHECK(u.speed_mm_s(u.speed(0.2)) == Approx(0.2));
  // 15 mm at 0.2 mm/s = 75 s = 2373.4 rescaled time units = 2,373,375 steps of 1e-3.
  s.punch.speed_mm_s = 0.2;
  s.punch.travel_mm = 15;
  s.time.step = 1e-3;
  CHECK(s.indentation_steps() == 2373375);

  Scenario none =
      scenario_from_string("units: {rescale: none}\ngravity: {g_m_s2: 9.81}\nparticles: {count: 100}\n", "n.yaml");
  // Parsed once into the enum; sim.h5 gets the name back.
  CHECK(none.units.rescale == UnitRescale::none);
  CHECK(std::string(unit_rescale_name(none.units.rescale)) == "none");
  CHECK(s.units.rescale == UnitRescale::paper);
  CHECK(std::string(unit_rescale_name(s.units.rescale)) == "paper");
  const UnitSystem v = none.unit_system();
  CHECK(v.length(2.0) == 2.0);
  CHECK(v.time(2.0) == 2.0);
  CHECK(v.gravity == Approx(9810.0));
  CHECK(v.speed(0.2) == Approx(0.2));
}

TEST_CASE("unknown blocks and keys are rejected naming file and line", "[scenario]") {
  REQUIRE_THROWS_WITH(scenario_from_string("box: {length_mm: 10}\nboks: {}\n", "s.yaml"),
                      Contains("s.yaml:2: unknown block 'boks'"));
  REQUIRE_THROWS_WITH(scenario_from_string("box:\n  length_mm: 100\n  lenght_mm: 3\n", "s.yaml"),
                      Contains("s.yaml:3: unknown key 'box.lenght_mm'; valid keys in 'box': "));
  REQUIRE_THROWS_WITH(scenario_from_string("particles: {count: 9}\nunits: {rescale: si}\n", "u.yaml"),
                      Contains("'si' is not one of: paper, none"));
}

TEST_CASE("bad scenario values are rejected with advice", "[scenario]") {
  const std::string ok = "particles: {count: 100}\n";
  REQUIRE_THROWS_AS(scenario_from_string("box: {length_mm: -1}\n" + ok, "b.yaml"), ConfigError);
  REQUIRE_THROWS_WITH(scenario_from_string("box: {length_mm: 0}\n" + ok, "b.yaml"),
                      Contains("box.length_mm: must be > 0"));
  REQUIRE_THROWS_WITH(scenario_from_string("particles: {diameter_mm: -1, count: 10}\n", "b.yaml"),
                      Contains("particles.diameter_mm: must be > 0"));
  REQUIRE_THROWS_WITH(scenario_from_string("materials: {ball_wall: -0.1}\n" + ok, "m.yaml"),
                      Contains("materials.ball_wall: friction coefficient μ must be >= 0"));
  REQUIRE_THROWS_WITH(scenario_from_string("materials: {rolling: -0.1}\n" + ok, "m.yaml"),
                      Contains("materials.rolling: rolling-resistance coefficient must be >= 0"));
  REQUIRE_THROWS_WITH(
      scenario_from_string("box: {thickness_mm: 5, periodic_z: true}\npunch: {thickness_mm: 3}\n" + ok, "p.yaml"),
      Contains("punch.thickness_mm: with box.periodic_z the punch must span the whole period"));
  REQUIRE_THROWS_WITH(scenario_from_string("box: {length_mm: 30}\npunch: {width_mm: 35}\n" + ok, "p.yaml"),
                      Contains("punch.width_mm: the punch (35"));
  REQUIRE_THROWS_WITH(scenario_from_string("box: {thickness_mm: 10}\npunch: {thickness_mm: 25}\n" + ok, "p.yaml"),
                      Contains("punch.thickness_mm: the punch is thicker than the box"));
  // More spheres than fit: 10⁶ spheres of 1 mm in 140×65×25 mm is a solid fraction of 2.3.
  REQUIRE_THROWS_WITH(scenario_from_string("particles: {count: 1000000}\n", "c.yaml"),
                      Contains("above random close packing (0.64)"));
  // Fits below 0.64 but not at the packing's 0.61.
  REQUIRE_THROWS_WITH(scenario_from_string("particles: {count: 270000}\n", "c.yaml"),
                      Contains("higher than box.height_mm"));
  REQUIRE_THROWS_WITH(scenario_from_string("particles: {count: 10, packing_fraction: 0.5}\n", "c.yaml"),
                      Contains("give exactly one of 'count' and 'packing_fraction'"));
  REQUIRE_THROWS_WITH(scenario_from_string("time: {step: 0}\n" + ok, "t.yaml"), Contains("time.step: must be > 0"));
  REQUIRE_THROWS_WITH(scenario_from_string("solver: {overlap_recovery: 1.5}\n" + ok, "r.yaml"),
                      Contains("solver.overlap_recovery: must be in [0, 1)"));
  CHECK(scenario_from_string("solver: {overlap_recovery: 0.1}\n" + ok, "r.yaml").solver.overlap_recovery == 0.1);
  REQUIRE_THROWS_WITH(scenario_from_string("solver: {relaxation: 2}\n" + ok, "r.yaml"),
                      Contains("solver.relaxation: must be in (0, 2)"));
  REQUIRE_THROWS_WITH(scenario_from_string("solver: {sweep_order: random}\n" + ok, "r.yaml"), Contains("sweep_order"));
  const Scenario tuned =
      scenario_from_string("solver: {sweep_order: height, symmetric: true, relaxation: 1.3}\n" + ok, "r.yaml");
  CHECK(tuned.solver.sweep_order == SweepOrder::height);
  CHECK(tuned.solver.symmetric);
  CHECK(tuned.solver.relaxation == 1.3);
  REQUIRE_THROWS_WITH(scenario_from_string("output: {every_steps: 0}\n" + ok, "o.yaml"),
                      Contains("output.every_steps: must be >= 1"));
}

TEST_CASE("packing_fraction derives the count that fills the box", "[scenario]") {
  const Scenario s = scenario_from_string(
      "box: {length_mm: 20, height_mm: 10, thickness_mm: 5}\npunch: {width_mm: 5, travel_mm: 2, thickness_mm: 5}\n"
      "particles: {packing_fraction: 0.55}\n",
      "f.yaml");
  CHECK(s.sphere_count() == std::lround(0.55 * 20 * 10 * 5 / (M_PI / 6)));
  CHECK(s.bed_height_mm(0.55) == Approx(10.0).epsilon(2e-3));
}
