// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/parallel.hpp"

using namespace grainflow;

namespace {
// A sum whose rounding depends on the order of the additions: 1/(i+1) in double, large terms first.
double ordered_sum(std::size_t begin, std::size_t end) {
  double s = 0;
  for (std::size_t i = begin; i < end; ++i) s += 1.0 / double(i + 1) * (i % 3 == 0 ? 1e8 : 1.0);
  return s;
}
}  // namespace

TEST_CASE("run_workers: every worker runs once, worker 0 on the caller, threads bounded", "[parallel]") {
  for (const int w : {1, 2, 5}) {
    std::vector<std::atomic<int>> calls(static_cast<std::size_t>(w));
    std::thread::id caller = std::this_thread::get_id(), zero;
    run_workers(w, [&](int k) {
      ++calls[static_cast<std::size_t>(k)];
      if (k == 0) zero = std::this_thread::get_id();
    });
    for (auto& c : calls) CHECK(c.load() == 1);
    CHECK(zero == caller);
  }
  std::atomic<int> n{0};
  run_workers(0, [&](int) { ++n; });  // < 1 means one worker
  CHECK(n.load() == 1);
  n = 0;
  run_workers(100000, [&](int) { ++n; });
  CHECK(n.load() == kMaxParallelThreads);
}

TEST_CASE("run_workers: the lowest worker's exception, rethrown after every worker finished", "[parallel]") {
  std::atomic<int> finished{0};
  auto slow_ok = [&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ++finished;
  };
  REQUIRE_THROWS_WITH(run_workers(4,
                                  [&](int w) {
                                    if (w == 3) throw std::runtime_error("worker 3");
                                    if (w == 1) throw std::runtime_error("worker 1");
                                    slow_ok();
                                  }),
                      "worker 1");
  // Workers 0 and 2 slept 50 ms after the others threw; the call returned only once they were done.
  CHECK(finished.load() == 2);
  // One worker: the same exception, thrown straight through.
  REQUIRE_THROWS_WITH(run_workers(1, [](int) { throw InputError("alone"); }), "alone");
  REQUIRE_THROWS_AS(run_workers(1, [](int) { throw InputError("alone"); }), InputError);
}

TEST_CASE("parallel_ranges: the static partition n*k/p, each index once, results bit-identical", "[parallel]") {
  const std::size_t n = 10007;  // prime: uneven parts
  for (const int parts : {1, 2, 3, 7}) {
    INFO("parts " << parts);
    std::vector<int> visits(n, 0);
    std::vector<std::pair<std::size_t, std::size_t>> ranges(static_cast<std::size_t>(parts));
    parallel_ranges(n, parts, [&](std::size_t b, std::size_t e, int part) {
      ranges[static_cast<std::size_t>(part)] = {b, e};
      for (std::size_t i = b; i < e; ++i) ++visits[i];
    });
    for (std::size_t i = 0; i < n; ++i) REQUIRE(visits[i] == 1);
    const auto p = static_cast<std::size_t>(parts);
    for (std::size_t k = 0; k < p; ++k) {
      CHECK(ranges[k].first == n * k / p);
      CHECK(ranges[k].second == n * (k + 1) / p);
    }
    // A per-part reduction, combined in part order, equals the same reduction done part by part on one thread.
    std::vector<double> partial(p, 0);
    parallel_ranges(n, parts, [&](std::size_t b, std::size_t e, int part) {
      partial[static_cast<std::size_t>(part)] = ordered_sum(b, e);
    });
    double serial = 0, combined = 0;
    for (std::size_t k = 0; k < p; ++k) serial += ordered_sum(n * k / p, n * (k + 1) / p);
    for (const double v : partial) combined += v;
    CHECK(combined == serial);  // exact, not approximate
  }
  // Empty range: every part is called with an empty range and nothing is visited.
  int calls = 0;
  parallel_ranges(0, 1, [&](std::size_t b, std::size_t e, int) {
    ++calls;
    CHECK(b == e);
  });
  CHECK(calls == 1);
  REQUIRE_THROWS_WITH(
      parallel_ranges(100, 3,
                      [](std::size_t b, std::size_t, int part) {
                        if (part >= 1)
                          throw std::runtime_error("part " + std::to_string(part) + " at " + std::to_string(b));
                      }),
      "part 1 at 33");
}

TEST_CASE("parts_for: one part below the grain, at most threads, one per half grain", "[parallel]") {
  CHECK(parts_for(4095, 8) == 1);
  CHECK(parts_for(1 << 20, 1) == 1);
  CHECK(parts_for(4096, 8) == 2);     // 4096 / 2048
  CHECK(parts_for(6143, 8) == 2);     // floor(6143 / 2048)
  CHECK(parts_for(1 << 20, 8) == 8);  // capped by threads
  CHECK(parts_for(100, 4, 10) == 4);
  CHECK(parts_for(1 << 20, 100000) == kMaxParallelThreads);
}

TEST_CASE("parallel_for: every item once at 1 and N threads, with and without progress", "[parallel]") {
  const std::size_t count = 5000;
  for (const int threads : {1, 2, 4}) {
    for (const bool with_progress : {false, true}) {
      INFO("threads " << threads << " progress " << with_progress);
      std::vector<std::atomic<int>> visits(count);
      std::vector<std::size_t> seen;
      ParallelHooks hooks;
      if (with_progress) hooks.progress = [&](std::size_t done) { seen.push_back(done); };
      parallel_for(
          count, threads, [&](std::size_t k) { ++visits[k]; }, hooks);
      for (std::size_t k = 0; k < count; ++k) REQUIRE(visits[k].load() == 1);
      if (with_progress) {
        REQUIRE(!seen.empty());
        CHECK(seen.back() == count);  // the last report is the total
        CHECK(std::is_sorted(seen.begin(), seen.end()));
      }
    }
  }
  int none = 0;
  parallel_for(0, 4, [&](std::size_t) { ++none; });
  CHECK(none == 0);
}

TEST_CASE("parallel_for: an exception stops further items and is rethrown after the join", "[parallel]") {
  for (const int threads : {1, 3}) {
    INFO("threads " << threads);
    std::atomic<int> started{0}, running{0};
    REQUIRE_THROWS_WITH(parallel_for(100000, threads,
                                     [&](std::size_t k) {
                                       ++started;
                                       ++running;
                                       if (k == 10) {
                                         --running;
                                         throw std::runtime_error("item 10");
                                       }
                                       std::this_thread::sleep_for(std::chrono::microseconds(200));
                                       --running;
                                     }),
                        "item 10");
    CHECK(running.load() == 0);                // nothing still in flight when the caller sees the exception
    CHECK(started.load() < 10 + 2 * threads);  // stopped right after the failure, not after 100000 items
  }
}

TEST_CASE("parallel_for: stop_on_interrupt throws Interrupted and starts nothing more", "[parallel]") {
  std::atomic<int> started{0};
  ParallelHooks hooks;
  hooks.stop_on_interrupt = true;
  hooks.progress = [](std::size_t) {};
  set_interrupt_requested(false);
  REQUIRE_THROWS_AS(parallel_for(
                        100000, 2,
                        [&](std::size_t k) {
                          ++started;
                          if (k == 5) set_interrupt_requested(true);
                        },
                        hooks),
                    Interrupted);
  set_interrupt_requested(false);
  CHECK(started.load() < 100);
  // Without the flag the same interrupt is ignored and every item runs.
  std::atomic<int> all{0};
  parallel_for(1000, 2, [&](std::size_t k) {
    ++all;
    if (k == 5) set_interrupt_requested(true);
  });
  set_interrupt_requested(false);
  CHECK(all.load() == 1000);
}
