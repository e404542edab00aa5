// SPDX-License-Identifier: MIT
// Private: a minimal fork–join helper. Work is cut into contiguous ranges whose boundaries depend only on the
// range and the thread count, and each range writes its own output, so callers can concatenate per-range
// results in range order and get the same answer for any number of threads.
#pragma once
#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace grainflow::nscd::detail {

/// Below this many items a parallel region costs more than it saves.
inline constexpr std::size_t parallel_grain = 4096;

/// Call fn(begin, end, part) for `parts` contiguous ranges covering [0, n); part 0 runs on the calling thread.
/// Exceptions from any part are rethrown here (the first one by part index).
template <class Fn>
void parallel_ranges(std::size_t n, int parts, Fn&& fn) {
  const std::size_t p = static_cast<std::size_t>(std::max(1, parts));
  if (p == 1) {
    fn(std::size_t{0}, n, 0);
    return;
  }
  std::vector<std::exception_ptr> errors(p);
  auto run = [&](std::size_t k) {
    try {
      fn(n * k / p, n * (k + 1) / p, static_cast<int>(k));
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  {
    std::vector<std::jthread> workers;
    workers.reserve(p - 1);
    for (std::size_t k = 1; k < p; ++k) workers.emplace_back(run, k);
    run(0);
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

/// Number of parts worth using for n items with `threads` available.
inline int parts_for(std::size_t n, int threads) {
  if (threads <= 1 || n < parallel_grain) return 1;
  return static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), n / (parallel_grain / 2)));
}

}  // namespace grainflow::nscd::detail
