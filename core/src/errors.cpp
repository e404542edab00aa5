// SPDX-License-Identifier: MIT
#include "grainflow/core/errors.hpp"

#include <atomic>
#include <csignal>

namespace grainflow {
namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted.store(true); }
}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
bool interrupt_requested() { return g_interrupted.load(std::memory_order_relaxed); }
void check_interrupted() {
  if (interrupt_requested()) throw Interrupted();
}
void set_interrupt_requested(bool value) { g_interrupted.store(value); }

void assertion_failed(const char* expr, const char* file, int line) {
  throw std::logic_error(std::string("internal error: assertion '") + expr + "' failed at " + file + ":" +
                         std::to_string(line));
}
}  // namespace grainflow
