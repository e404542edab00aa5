// SPDX-License-Identifier: MIT
#include "grainflow/core/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <thread>

namespace grainflow {

int resolve_threads(const RunOptions& options) {
  // Bounded: a thread per requested worker, and 100,000 of them would exhaust the process (the CLI refuses > 1024).
  if (options.threads > 0) return std::min(options.threads, 1024);
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

ProgressBar::ProgressBar(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

ProgressBar::~ProgressBar() {
  if (enabled_ && !finished_) std::fputc('\n', stderr);
}

void ProgressBar::tick(std::size_t n) { set(done_ + n); }

void ProgressBar::set(std::size_t done) {
  done_ = done;
  draw(false);
}

void ProgressBar::finish() {
  if (finished_) return;
  draw(true);
  if (enabled_) std::fputc('\n', stderr);
  finished_ = true;
}

void ProgressBar::draw(bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fraction = total_ ? std::min(1.0, double(done_) / double(total_)) : 0.0;
  constexpr int width = 30;
  const int filled = static_cast<int>(fraction * width);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  double eta = (fraction > 0 && fraction < 1) ? elapsed * (1 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "\r%s [%s] %zu/%zu  %.0fs elapsed, %.0fs left ", label_.c_str(), bar.c_str(), done_, total_,
               elapsed, eta);
  std::fflush(stderr);
}

}  // namespace grainflow
