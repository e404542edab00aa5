// SPDX-License-Identifier: MIT
#include "frame_pipeline.hpp"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <vector>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/parallel.hpp"

namespace grainflow::tracking::detail {

namespace {

// A frame read and located, waiting for its turn.
struct Slot {
  Frame frame;
  FeatureTable features;
  bool ready = false;
};

class Pipeline {
 public:
  Pipeline(FrameSource& source, int threads, const PipelineHooks& hooks)
      : source_(source),
        hooks_(hooks),
        threads_(std::clamp(threads, 1, kMaxParallelThreads)),
        slots_(std::size_t(2 * threads_)) {}

  std::size_t run() {
    // Worker 0 (this thread) consumes in order; the others read and locate ahead. run_workers joins them all
    // on every way out; the consumer stops them first, since they would otherwise wait for free slots.
    run_workers(threads_, [this](int worker) {
      if (worker > 0) return work_loop();
      try {
        consume_loop();
      } catch (...) {
        fail(std::current_exception());
      }
      stop();
    });
    if (error_) std::rethrow_exception(error_);
    return most_ahead_;
  }

 private:
  // Reserve room for one more frame ahead of the consumer; false once there is nothing more to read.
  bool reserve(std::unique_lock<std::mutex>& lock, bool wait) {
    while (true) {
      if (stopped_ || exhausted_) return false;
      if (ahead_ < slots_.size()) {
        most_ahead_ = std::max(most_ahead_, ++ahead_);
        return true;
      }
      if (!wait) return false;
      changed_.wait(lock);
    }
  }

  // Read, align and locate one frame into its slot; `spare` is this thread's buffer, swapped with the slot's.
  void process_one(Frame& spare) {
    bool got = false;
    try {
      if (interrupt_requested()) throw Interrupted();
      {
        std::unique_lock order(read_order_, std::defer_lock);
        if (hooks_.in_order) order.lock();
        got = source_.next(spare);
        if (got && hooks_.in_order) hooks_.in_order(spare);
      }
      FeatureTable features;
      if (got) features = hooks_.locate(spare);
      std::lock_guard lock(mutex_);
      if (!got) {
        --ahead_;
        exhausted_ = true;
      } else {
        Slot& slot = slots_[spare.position % slots_.size()];
        GF_ASSERT(!slot.ready);
        std::swap(slot.frame, spare);
        slot.features = std::move(features);
        slot.ready = true;
      }
    } catch (...) {
      fail(std::current_exception());
    }
    changed_.notify_all();
  }

  void work_loop() {
    Frame spare;
    while (true) {
      {
        std::unique_lock lock(mutex_);
        if (!reserve(lock, true)) return;
      }
      process_one(spare);
    }
  }

  // The caller's thread: consume frames in order, and read and locate one itself whenever the next is not ready.
  void consume_loop() {
    Frame spare;
    std::unique_lock lock(mutex_);
    while (true) {
      if (stopped_) return;
      Slot& slot = slots_[consumed_ % slots_.size()];
      if (slot.ready) {
        lock.unlock();
        check_interrupted();
        hooks_.consume(slot.frame, slot.features);
        lock.lock();
        slot.ready = false;
        ++consumed_;
        --ahead_;
        changed_.notify_all();
      } else if (exhausted_ && ahead_ == 0) {
        return;
      } else if (reserve(lock, false)) {
        lock.unlock();
        process_one(spare);
        lock.lock();
      } else {
        changed_.wait(lock);
      }
    }
  }

  void fail(std::exception_ptr e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = e;
    stopped_ = true;
    changed_.notify_all();
  }

  void stop() {
    std::lock_guard lock(mutex_);
    stopped_ = true;
    changed_.notify_all();
  }

  FrameSource& source_;
  const PipelineHooks& hooks_;
  const int threads_;
  std::vector<Slot> slots_;
  std::mutex mutex_;  // guards everything below
  std::condition_variable changed_;
  std::size_t ahead_ = 0;  // frames reserved or ready but not yet consumed (≤ slots_.size())
  std::size_t most_ahead_ = 0;
  std::size_t consumed_ = 0;  // frames consumed, = sequence position of the next to consume
  bool exhausted_ = false, stopped_ = false;
  std::exception_ptr error_;
  std::mutex read_order_;  // held across next() and the in-order hook, when there is one
};

}  // namespace

std::size_t run_frame_pipeline(FrameSource& source, int threads, const PipelineHooks& hooks) {
  return Pipeline(source, threads, hooks).run();
}

}  // namespace grainflow::tracking::detail
