// SPDX-License-Identifier: MIT
#pragma once
#include <chrono>
#include <cstddef>
#include <string>

namespace grainflow {

/// Options every long-running library entry point takes.
struct RunOptions {
  bool quiet = false;  ///< no progress bar
  int threads = 0;     ///< worker threads; 0 = all hardware threads
};

/// Number of worker threads `options.threads` means on this machine (≥ 1).
int resolve_threads(const RunOptions& options);

/// A progress bar on stderr, drawn only when stderr is a terminal and `enabled` is true.
/// Redraws at most ~10 times a second so that it costs nothing in tight loops.
class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total, bool enabled);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Advance by `n` units of work.
  void tick(std::size_t n = 1);
  /// Set the absolute amount done.
  void set(std::size_t done);
  /// Draw the final state and end the line.
  void finish();

 private:
  void draw(bool force);
  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace grainflow
