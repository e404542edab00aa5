// SPDX-License-Identifier: MIT
// Same input → same state, bit for bit, whatever the thread count (box2d's determinism test, for NSCD).
#include <cstdint>
#include <cstdio>
#include <cstring>

#include <catch2/catch.hpp>

#include "grainflow/nscd/stepper.hpp"
#include "test_stepper_bed.hpp"

using namespace grainflow::nscd;

namespace {

std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

template <class T>
std::uint64_t hash_vector(std::uint64_t h, const std::vector<T>& v) {
  return fnv1a(h, v.data(), v.size() * sizeof(T));
}

struct RunResult {
  std::uint64_t hash;
  long long iterations;
  std::size_t contacts;
};

RunResult run_bed(int threads, int variant, int steps) {
  testing::BedSpec spec;
  spec.count = 4800;  // above the parallel grain, so both detection and the solver split work
  spec.box_x = 20;
  spec.box_z = 12;
  spec.seed = 7;
  World w = testing::make_loose_bed(spec);
  Stepper stepper;
  StepParams params;
  params.dt = 5e-3;
  params.parallel_solver = variant >= 1;
  if (variant == 2) {
    // The tuned sweeps: top-down order, symmetric, over-relaxed.
    params.sweep_order = SweepOrder::height;
    params.symmetric_sweeps = true;
    params.relaxation = 1.2;
  }
  RunResult r{0xcbf29ce484222325ull, 0, 0};
  for (int k = 0; k < steps; ++k) {
    const StepStats st = stepper.step(w, params, {true, threads});
    r.iterations += st.iterations;
    r.contacts = st.contacts;
  }
  r.hash = hash_vector(r.hash, w.position);
  r.hash = hash_vector(r.hash, w.velocity);
  r.hash = hash_vector(r.hash, w.angular_velocity);
  r.hash = hash_vector(r.hash, w.orientation);
  r.hash = hash_vector(r.hash, stepper.cache().impulse);
  return r;
}

}  // namespace

TEST_CASE("The state after N steps is identical for 1 and 2 threads", "[determinism][slow_under_asan]") {
  // 0: plain; 1: partitioned solver; 2: partitioned with height order, symmetric sweeps and ω = 1.2.
  const int variant = GENERATE(0, 1, 2);
  INFO("variant: " << variant);
  const RunResult one = run_bed(1, variant, 120);
  const RunResult two = run_bed(2, variant, 120);
  REQUIRE(one.contacts > 3000);  // the bed is in contact, the solver has work to do
  REQUIRE(one.iterations > 40);
  CHECK(one.hash == two.hash);
  CHECK(one.iterations == two.iterations);
  // Pinned over time, like box2d's determinism test: the state hash of this exact run, built with
  // -ffp-contract=off (CMakeLists.txt). A change of it is a change of results: explain it in the commit and
  // update the value.
  const std::uint64_t expected[] = {0x37570f8bc64ca143ull, 0xafae8ce7e24b57b6ull, 0x248de8615d93a8a5ull};
  std::printf("determinism variant %d: hash 0x%016llx, %lld iterations\n", variant,
              static_cast<unsigned long long>(one.hash), one.iterations);
  CHECK(one.hash == expected[variant]);
}
