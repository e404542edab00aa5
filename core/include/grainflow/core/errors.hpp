// SPDX-License-Identifier: MIT
#pragma once
#include <stdexcept>
#include <string>

namespace grainflow {

/// Bad input or bad usage: a file, frame, key or option the user can fix. The CLI maps it to exit code 2.
/// The message names what was wrong and says how to fix it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A config file problem; the message carries the file, the line and, for unknown keys, the valid ones.
class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

/// The user interrupted a long run (SIGINT/SIGTERM). Outputs are left untouched (temporary files removed).
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

/// Installs SIGINT/SIGTERM handlers that set a flag which long loops poll through `check_interrupted()`.
void install_interrupt_handlers();
/// True once SIGINT/SIGTERM arrived.
bool interrupt_requested();
/// Throws `Interrupted` if an interrupt arrived; call at frame or step boundaries.
void check_interrupted();
/// For tests: raise or clear the flag without a signal.
void set_interrupt_requested(bool value);

/// Internal invariant; a failure is a bug (exit code 1), not bad input.
[[noreturn]] void assertion_failed(const char* expr, const char* file, int line);

}  // namespace grainflow

#define GF_ASSERT(expr) ((expr) ? (void)0 : ::grainflow::assertion_failed(#expr, __FILE__, __LINE__))
