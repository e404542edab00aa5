// SPDX-License-Identifier: MIT
#include "grainflow/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "grainflow/core/errors.hpp"

namespace grainflow {

namespace {
int clamp_threads(int n) { return std::clamp(n, 1, kMaxParallelThreads); }
}  // namespace

void run_workers(int workers, const std::function<void(int)>& fn) {
  const int p = clamp_threads(workers);
  if (p == 1) {
    fn(0);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(p));
  auto run = [&](int w) {
    try {
      fn(w);
    } catch (...) {
      errors[static_cast<std::size_t>(w)] = std::current_exception();
    }
  };
  {
    // jthreads join in their destructor, so the join also happens if starting a thread throws.
    std::vector<std::jthread> pool;
    pool.reserve(static_cast<std::size_t>(p - 1));
    try {
      for (int w = 1; w < p; ++w) pool.emplace_back(run, w);
    } catch (...) {
      errors[0] = std::current_exception();  // could not start a thread: worker 0 reports it, after the join
    }
    if (!errors[0]) run(0);
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

void parallel_ranges(std::size_t n, int parts, const std::function<void(std::size_t, std::size_t, int)>& fn) {
  const auto p = static_cast<std::size_t>(clamp_threads(parts));
  run_workers(static_cast<int>(p), [&](int part) {
    const auto k = static_cast<std::size_t>(part);
    fn(n * k / p, n * (k + 1) / p, part);
  });
}

int parts_for(std::size_t n, int threads, std::size_t grain) {
  if (threads <= 1 || n < grain) return 1;
  const std::size_t half = std::max<std::size_t>(1, grain / 2);
  return clamp_threads(static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), n / half)));
}

void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& fn,
                  const ParallelHooks& hooks) {
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::size_t error_item = count;
  std::mutex error_mutex;
  auto take_items = [&] {
    for (;;) {
      if (stop.load(std::memory_order_relaxed)) return;
      if (hooks.stop_on_interrupt && interrupt_requested()) {
        stop = true;
        return;
      }
      const std::size_t k = next.fetch_add(1);
      if (k >= count) return;
      try {
        fn(k);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (k < error_item) error = std::current_exception(), error_item = k;
        stop = true;
      }
      done.fetch_add(1);
    }
  };
  const int workers =
      clamp_threads(static_cast<int>(std::min<std::size_t>(std::max(1, threads), std::max<std::size_t>(count, 1))));
  if (hooks.progress) {
    // The calling thread only watches: worker 0 of the group is the monitor.
    run_workers(workers + 1, [&](int w) {
      if (w > 0) return take_items();
      try {
        while (done.load() < count && !stop.load()) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          hooks.progress(done.load());
          if (hooks.stop_on_interrupt && interrupt_requested()) stop = true;
        }
      } catch (...) {
        stop = true;  // a failing hook stops the items too; run_workers rethrows it after the join
        throw;
      }
    });
  } else {
    run_workers(workers, [&](int) { take_items(); });
  }
  if (error) std::rethrow_exception(error);
  if (hooks.stop_on_interrupt) check_interrupted();
  if (hooks.progress) hooks.progress(done.load());
}

}  // namespace grainflow
