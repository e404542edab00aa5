// SPDX-License-Identifier: MIT
// The one fork–join helper of grainflow. Three shapes, one join discipline: every thread started here is joined
// before the call returns, on every way out, and the first exception (by worker, part or item order as
// documented) is rethrown on the caller after that join, so a caller's locals outlive the work that uses them.
#pragma once
#include <cstddef>
#include <functional>

namespace grainflow {

/// Upper bound on the threads one call starts; a larger request (a typo, a `threads: 10000`) is cut to this
/// rather than exhausting the process.
inline constexpr int kMaxParallelThreads = 256;

/// Run `fn(worker)` for worker = 0 … workers−1 concurrently; worker 0 runs on the calling thread. `workers` is
/// clamped to [1, kMaxParallelThreads]. All workers are joined, then the exception of the lowest-numbered worker
/// that threw is rethrown. For callers whose workers cooperate (barriers, queues): a worker that throws must
/// release the others itself (arrive_and_drop, stop flags), because this function only joins.
void run_workers(int workers, const std::function<void(int worker)>& fn);

/// Call `fn(begin, end, part)` for `parts` contiguous ranges covering [0, n): part k is
/// [n·k/parts, n·(k+1)/parts), so the partition depends only on n and `parts`, and a caller that keeps one
/// result per part and concatenates them in part order gets the same answer for any thread count that yields
/// the same `parts`. Part 0 runs on the calling thread; `parts` is clamped to [1, kMaxParallelThreads]. After
/// the join, the exception of the lowest-numbered part that threw is rethrown.
void parallel_ranges(std::size_t n, int parts,
                     const std::function<void(std::size_t begin, std::size_t end, int part)>& fn);

/// Number of parts worth using for n items with `threads` available: 1 below `grain` items (a parallel region
/// then costs more than it saves), otherwise at most one part per grain/2 items and never more than `threads`.
int parts_for(std::size_t n, int threads, std::size_t grain = 4096);

/// What `parallel_for` reports while it runs.
struct ParallelHooks {
  /// Called on the calling thread about every 20 ms with the number of items finished so far (and once at the
  /// end). When set, the calling thread only watches and `threads` workers do the items.
  std::function<void(std::size_t done)> progress;
  /// Stop taking items once `interrupt_requested()` is set, and throw `Interrupted` after the join.
  bool stop_on_interrupt = false;
};

/// Call `fn(k)` once for every k in [0, count), items handed out in increasing k to `threads` workers as they
/// become free (for items of uneven cost; the outputs must not depend on which worker ran an item). After the
/// first exception no further item is started; the exception of the first item (in start order) that threw is
/// rethrown after the join. `threads` is clamped to [1, kMaxParallelThreads] and to `count`.
void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t k)>& fn,
                  const ParallelHooks& hooks = {});

}  // namespace grainflow
